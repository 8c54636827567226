#pragma once
// Quantiles of a long stream of positive values (latencies) in constant memory: a
// histogram over logarithmic bins, each 1 % wide, from 1e-6 to 1e6 (2,800 bins, 22 KiB),
// values outside clamped into the end bins. A quantile is the geometric centre of its
// bin, within 0.5 % of the exact sample quantile (nearest rank); the maximum and the
// mean are exact. For `rovar stream`'s summary over runs of any length.

#include <cstdint>
#include <vector>

namespace rovar::eval {

class QuantileSketch {
 public:
  QuantileSketch();

  void Add(double value);  // non-finite or negative values count as the smallest bin
  int64_t count() const { return count_; }
  double max() const { return max_; }
  double mean() const { return count_ == 0 ? 0.0 : sum_ / static_cast<double>(count_); }
  // q in [0, 100]; 0 when empty.
  double Quantile(double q) const;

 private:
  std::vector<int64_t> bins_;
  int64_t count_ = 0;
  double sum_ = 0.0, max_ = 0.0;
};

}  // namespace rovar::eval
