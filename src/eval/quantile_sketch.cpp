#include "rovar/eval/quantile_sketch.hpp"

#include <algorithm>
#include <cmath>

namespace rovar::eval {
namespace {

constexpr double kMin = 1e-6;
constexpr double kMax = 1e6;
const double kLogStep = std::log(1.01);
const int kBins = static_cast<int>(std::ceil(std::log(kMax / kMin) / kLogStep)) + 1;

int BinOf(double value) {
  if (!(value > kMin)) return 0;
  const int bin = static_cast<int>(std::log(value / kMin) / kLogStep);
  return std::min(bin, kBins - 1);
}

}  // namespace

QuantileSketch::QuantileSketch() : bins_(static_cast<size_t>(kBins), 0) {}

void QuantileSketch::Add(double value) {
  ++bins_[static_cast<size_t>(BinOf(value))];
  ++count_;
  if (std::isfinite(value) && value > 0.0) {
    sum_ += value;
    max_ = std::max(max_, value);
  }
}

double QuantileSketch::Quantile(double q) const {
  if (count_ == 0) return 0.0;
  if (q >= 100.0) return max_;
  // The nearest-rank sample: rank ceil(q / 100 * n), at least 1.
  const auto rank = std::max<int64_t>(
      1, static_cast<int64_t>(std::ceil(std::clamp(q, 0.0, 100.0) / 100.0 * count_)));
  int64_t seen = 0;
  for (int bin = 0; bin < kBins; ++bin) {
    seen += bins_[static_cast<size_t>(bin)];
    if (seen >= rank) {
      const double centre = kMin * std::exp((bin + 0.5) * kLogStep);
      return std::min(centre, max_);
    }
  }
  return max_;
}

}  // namespace rovar::eval
