#pragma once
// Order statistics shared by calibration.cpp and calibration_fit.cpp (internal).

#include <algorithm>
#include <cmath>
#include <vector>

namespace rovar::sim::internal {

// Quantile with linear interpolation between order statistics (numpy's default); 0 for
// an empty sample.
inline double Quantile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  const double pos = p * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  std::nth_element(values.begin(), values.begin() + lo, values.end());
  const double v_lo = values[lo];
  if (lo + 1 >= values.size()) return v_lo;
  const double v_hi = *std::min_element(values.begin() + lo + 1, values.end());
  return v_lo + (pos - static_cast<double>(lo)) * (v_hi - v_lo);
}

inline double Iqr(const std::vector<double>& v) { return Quantile(v, 0.75) - Quantile(v, 0.25); }

}  // namespace rovar::sim::internal
