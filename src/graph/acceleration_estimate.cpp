#include "rovar/graph/acceleration_estimate.hpp"

#include <algorithm>
#include <cmath>

#include "rovar/error.hpp"

namespace rovar::graph {
namespace {

// Median of chi-square with one degree of freedom: a variance from a median of squares.
constexpr double kChi2MedianOneDof = 0.454936423119572;

double Median(std::vector<double> values) {
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  return values[mid];
}

// One spacing's robust E[dv^2] with the medians of tau and c (file comment of the header).
struct SpacingMoments {
  double variance = 0.0, tau = 0.0, c = 0.0;
};

std::optional<SpacingMoments> Moments(const std::deque<std::pair<int64_t, Eigen::Vector2d>>& fixes,
                                      int s,
                                      const AccelerationEstimateOptions& options) {
  std::vector<double> squares, taus, cs;
  for (size_t i = static_cast<size_t>(s); i + static_cast<size_t>(s) < fixes.size(); ++i) {
    const auto& [t0, p0] = fixes[i - static_cast<size_t>(s)];
    const auto& [t1, p1] = fixes[i];
    const auto& [t2, p2] = fixes[i + static_cast<size_t>(s)];
    const double dt1 = static_cast<double>(t1 - t0) * 1e-9;
    const double dt2 = static_cast<double>(t2 - t1) * 1e-9;
    if (dt1 > options.max_interval_s || dt2 > options.max_interval_s) continue;
    const Eigen::Vector2d dv = (p2 - p1) / dt2 - (p1 - p0) / dt1;
    squares.push_back(dv.x() * dv.x());
    squares.push_back(dv.y() * dv.y());
    taus.push_back(0.5 * (dt1 + dt2));
    cs.push_back(1.0 / (dt1 * dt1) + std::pow(1.0 / dt1 + 1.0 / dt2, 2) + 1.0 / (dt2 * dt2));
  }
  if (static_cast<int>(taus.size()) < options.min_triplets) return std::nullopt;
  return SpacingMoments{Median(squares) / kChi2MedianOneDof, Median(taus), Median(cs)};
}

}  // namespace

bool AccelerationEstimateOptions::IsValid(std::string* error) const {
  const char* why = nullptr;
  if (history < 8 || min_triplets < 1 || refresh < 1) {
    why = "history must be >= 8, min_triplets and refresh >= 1";
  } else if (spacings.size() < 2) {
    why = "at least two spacings";
  } else if (!(max_interval_s > 0.0) || !(min_q > 0.0) || !(max_q >= min_q) ||
             !std::isfinite(max_q)) {
    why = "max_interval_s and min_q must be > 0, max_q finite and >= min_q";
  }
  for (const int s : spacings) {
    if (s < 1) why = "spacings must be >= 1";
  }
  if (why != nullptr && error != nullptr) *error = std::string("AccelerationEstimate: ") + why;
  return why == nullptr;
}

AccelerationEstimator::AccelerationEstimator(AccelerationEstimateOptions options)
    : options_(std::move(options)) {
  std::string error;
  if (!options_.IsValid(&error)) throw DataError(error);
}

void AccelerationEstimator::Add(int64_t t_ns, const Eigen::Vector2d& p_xy) {
  if (!p_xy.allFinite() || (!fixes_.empty() && t_ns <= fixes_.back().first)) return;
  fixes_.emplace_back(t_ns, p_xy);
  if (static_cast<int>(fixes_.size()) > options_.history) fixes_.pop_front();
  if (++since_refresh_ < options_.refresh) return;
  since_refresh_ = 0;
  if (const std::optional<double> q = Fit()) q_ = q;
}

std::optional<double> AccelerationEstimator::Fit() const {
  // Weighted (1 / variance^2: relative residuals) least squares of
  // variance = a * tau + b * c over the spacings, a, b >= 0.
  double s_tt = 0.0, s_tc = 0.0, s_cc = 0.0, s_tv = 0.0, s_cv = 0.0;
  int counted = 0;
  for (const int s : options_.spacings) {
    const std::optional<SpacingMoments> m = Moments(fixes_, s, options_);
    if (!m || !(m->variance > 0.0)) continue;
    const double w = 1.0 / (m->variance * m->variance);
    s_tt += w * m->tau * m->tau;
    s_tc += w * m->tau * m->c;
    s_cc += w * m->c * m->c;
    s_tv += w * m->tau * m->variance;
    s_cv += w * m->c * m->variance;
    ++counted;
  }
  if (counted < 2) return std::nullopt;
  // The unconstrained solution, else the better boundary: b = 0 (no fix noise seen: all
  // motion) or a = 0 (all fix noise: the motion too smooth to see, q at its bound).
  const double det = s_tt * s_cc - s_tc * s_tc;
  double a = det > 0.0 ? (s_cc * s_tv - s_tc * s_cv) / det : -1.0;
  const double b = det > 0.0 ? (s_tt * s_cv - s_tc * s_tv) / det : -1.0;
  if (a < 0.0 || b < 0.0) {
    const double a_only = s_tv / s_tt, b_only = s_cv / s_cc;
    // Weighted squared residuals of each boundary fit (sum w v^2 = counted).
    const double r_a = counted - a_only * s_tv, r_b = counted - b_only * s_cv;
    a = r_a <= r_b ? a_only : 0.0;
  }
  if (!std::isfinite(a)) return std::nullopt;
  return std::clamp(std::sqrt(std::max(a, 0.0)), options_.min_q, options_.max_q);
}

}  // namespace rovar::graph
