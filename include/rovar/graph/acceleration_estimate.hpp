#pragma once
// The white-noise acceleration density q of one agent (m/s^2 per sqrt(Hz): the velocity
// changes by q * sqrt(tau) std over tau seconds, as factors/constant_velocity_factor.hpp
// models it), estimated from its multilateration fixes as they arrive, so that the
// constant-velocity prior is as strong as the agent's own motion (a robot, a walker, a
// drone) and never a constant tuned to one recording.
//
// Model: over three fixes p0, p1, p2 at t0 < t1 < t2 (dt1 = t1 - t0, dt2 = t2 - t1), the
// velocity change dv = (p2 - p1) / dt2 - (p1 - p0) / dt1 has, per axis,
//   E[dv^2] = q^2 tau + sigma^2 c,   tau = (dt1 + dt2) / 2,
//   c = 1 / dt1^2 + (1 / dt1 + 1 / dt2)^2 + 1 / dt2^2,
// with sigma the fixes' own noise. The triplets of the newest `history` fixes at several
// spacings (every s-th fix, s in `spacings`) give one robust variance each (the median of
// dv^2 over the median of chi-square(1), so NLoS jumps do not count); a non-negative
// least-squares fit of (q^2, sigma^2) over the spacings (relative residuals) gives q.

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rovar::graph {

struct AccelerationEstimateOptions {
  int history = 400;      // newest fixes kept
  int min_triplets = 40;  // per spacing, before a spacing counts (and two must count)
  std::vector<int> spacings = {1, 2, 4, 8};
  double max_interval_s = 3.0;        // triplets with a longer interval (a gap) are skipped
  int refresh = 16;                   // fixes between re-estimates
  double min_q = 0.05, max_q = 30.0;  // the estimate's bounds

  bool IsValid(std::string* error) const;
};

class AccelerationEstimator {
 public:
  explicit AccelerationEstimator(AccelerationEstimateOptions options = {});

  // A fix at t_ns (after the previous one; others are ignored).
  void Add(int64_t t_ns, const Eigen::Vector2d& p_xy);
  // q, once two spacings have min_triplets triplets; nullopt before.
  std::optional<double> q() const { return q_; }
  // The fit of the newest `history` fixes now (what q() holds after a refresh).
  std::optional<double> Fit() const;

 private:
  AccelerationEstimateOptions options_;
  std::deque<std::pair<int64_t, Eigen::Vector2d>> fixes_;
  int since_refresh_ = 0;
  std::optional<double> q_;
};

}  // namespace rovar::graph
