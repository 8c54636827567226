#include "rovar/eval/metrics.hpp"

#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <utility>

#include "rovar/error.hpp"

namespace rovar::eval {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Finds the samples around t_ns: samples[*k0].t_ns <= t_ns <= samples[*k1].t_ns with
// *alpha the interpolation weight of *k1. False when t_ns is outside the span or further
// than max_gap_s from the nearest sample. `samples` must be time-ordered.
template <typename Sample>
bool Bracket(const std::vector<Sample>& samples,
             int64_t t_ns,
             double max_gap_s,
             size_t* k0,
             size_t* k1,
             double* alpha) {
  if (samples.empty()) return false;
  if (t_ns < samples.front().t_ns || t_ns > samples.back().t_ns) return false;
  const auto it = std::upper_bound(samples.begin(), samples.end(), t_ns,
                                   [](int64_t t, const Sample& sample) { return t < sample.t_ns; });
  const size_t hi = static_cast<size_t>(it - samples.begin());  // >= 1 here
  if (hi == samples.size()) {  // t_ns equals the last sample's time
    *k0 = *k1 = samples.size() - 1;
    *alpha = 0.0;
    return true;
  }
  const size_t lo = hi - 1;
  const int64_t t_lo = samples[lo].t_ns;
  const int64_t t_hi = samples[hi].t_ns;
  const int64_t gap_ns = std::min(t_ns - t_lo, t_hi - t_ns);
  if (static_cast<double>(gap_ns) > max_gap_s * 1e9) return false;
  *k0 = lo;
  *k1 = hi;
  *alpha = static_cast<double>(t_ns - t_lo) / static_cast<double>(t_hi - t_lo);
  return true;
}

double Lerp(double a, double b, double alpha) { return a + alpha * (b - a); }

template <typename Sample>
bool IsTimeOrdered(const std::vector<Sample>& samples) {
  return std::is_sorted(samples.begin(), samples.end(),
                        [](const Sample& a, const Sample& b) { return a.t_ns < b.t_ns; });
}

// Estimate poses paired with the GT interpolated at their times.
struct Association {
  std::vector<int64_t> times_ns;
  std::vector<Eigen::Vector3d> est;
  std::vector<Eigen::Vector2d> gt_xy;
  std::vector<std::optional<double>> gt_z;

  size_t size() const { return times_ns.size(); }
};

Association Associate(const Trajectory& estimate,
                      const std::vector<GtSample>& gt,
                      const AteOptions& options) {
  std::string error;
  CHECK(options.IsValid(&error)) << error;
  CHECK(IsTimeOrdered(gt)) << "GT of agent '" << estimate.agent << "' is not time-ordered";
  for (const GtSample& sample : gt) {
    CHECK(sample.agent == gt.front().agent)
        << "GT mixes agents '" << gt.front().agent << "' and '" << sample.agent << "'";
  }
  Association association;
  for (const TrajectoryPoint& point : estimate.points) {
    Eigen::Vector2d p_xy;
    std::optional<double> z;
    if (!InterpolateGt(gt, point.t_ns, options.max_gap_s, &p_xy, &z)) continue;
    association.times_ns.push_back(point.t_ns);
    association.est.push_back(point.p_w_b);
    association.gt_xy.push_back(p_xy);
    association.gt_z.push_back(z);
  }
  return association;
}

Eigen::Isometry3d AlignmentOf(const Association& association, Alignment alignment) {
  Eigen::Isometry3d T_gt_est = Eigen::Isometry3d::Identity();
  const size_t n = association.size();
  if (alignment == Alignment::kNone || n == 0) return T_gt_est;
  if (alignment == Alignment::kSe2) {
    // Umeyama's closed form in 2-D (no scale): with centred points a_k (estimate) and
    // b_k (GT), the rotation maximising sum b_k . R(theta) a_k has
    // theta = atan2(sum a_k x b_k, sum a_k . b_k); t = mean_b - R mean_a.
    Eigen::Vector2d mean_src = Eigen::Vector2d::Zero(), mean_dst = Eigen::Vector2d::Zero();
    for (size_t k = 0; k < n; ++k) {
      mean_src += association.est[k].head<2>();
      mean_dst += association.gt_xy[k];
    }
    mean_src /= static_cast<double>(n);
    mean_dst /= static_cast<double>(n);
    double sum_dot = 0.0, sum_cross = 0.0;
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d a = association.est[k].head<2>() - mean_src;
      const Eigen::Vector2d b = association.gt_xy[k] - mean_dst;
      sum_dot += a.dot(b);
      sum_cross += a.x() * b.y() - a.y() * b.x();
    }
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(std::atan2(sum_cross, sum_dot)).toRotationMatrix();
    T_gt_est.linear().topLeftCorner<2, 2>() = R;
    T_gt_est.translation().head<2>() = mean_dst - R * mean_src;
    return T_gt_est;
  }
  CHECK(alignment == Alignment::kSe3);
  const bool all_z = std::all_of(association.gt_z.begin(), association.gt_z.end(),
                                 [](const std::optional<double>& z) { return z.has_value(); });
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (size_t k = 0; k < n; ++k) {
    src.col(k) = association.est[k];
    dst.col(k) << association.gt_xy[k], (all_z ? *association.gt_z[k] : 0.0);
    if (!all_z) src(2, k) = 0.0;
  }
  if (n == 1) {
    T_gt_est.translation() = dst.col(0) - src.col(0);
    return T_gt_est;
  }
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, /*with_scaling=*/false);
  T_gt_est.linear() = T.topLeftCorner<3, 3>();
  T_gt_est.translation() = T.topRightCorner<3, 1>();
  return T_gt_est;
}

}  // namespace

Alignment ParseAlignment(const std::string& text) {
  if (text == "none") return Alignment::kNone;
  if (text == "se2") return Alignment::kSe2;
  if (text == "se3") return Alignment::kSe3;
  throw DataError("unknown alignment '" + text + "' (valid: none, se2, se3)");
}

std::string AlignmentName(Alignment alignment) {
  switch (alignment) {
    case Alignment::kNone:
      return "none";
    case Alignment::kSe2:
      return "se2";
    case Alignment::kSe3:
      return "se3";
  }
  LOG(FATAL) << "unknown Alignment value " << static_cast<int>(alignment);
  return "";
}

bool AteOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (!std::isfinite(max_gap_s) || max_gap_s < 0.0) {
    return fail("max_gap_s must be finite and >= 0");
  }
  if (!std::isfinite(min_pair_distance_m) || min_pair_distance_m < 0.0) {
    return fail("min_pair_distance_m must be finite and >= 0");
  }
  return true;
}

double Percentile(const std::vector<double>& sorted, double q) {
  CHECK(!sorted.empty());
  CHECK(q >= 0.0 && q <= 100.0) << "percentile " << q << " outside [0, 100]";
  const double position = q / 100.0 * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(position));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return Lerp(sorted[lo], sorted[hi], position - static_cast<double>(lo));
}

ErrorStats ComputeStats(std::vector<double> errors) {
  ErrorStats stats;
  if (errors.empty()) return stats;
  double sum = 0.0, sum_sq = 0.0;
  for (const double e : errors) {
    CHECK(std::isfinite(e)) << "non-finite error value";
    sum += e;
    sum_sq += e * e;
  }
  std::sort(errors.begin(), errors.end());
  const double n = static_cast<double>(errors.size());
  stats.count = static_cast<int>(errors.size());
  stats.mean = sum / n;
  stats.rmse = std::sqrt(sum_sq / n);
  stats.median = Percentile(errors, 50.0);
  stats.p90 = Percentile(errors, 90.0);
  stats.max = errors.back();
  return stats;
}

std::vector<GtSample> GtOfAgent(const Recording& recording, const std::string& agent) {
  std::vector<GtSample> gt;
  for (const GtSample& sample : recording.gt) {
    if (sample.agent == agent) gt.push_back(sample);
  }
  std::stable_sort(gt.begin(), gt.end(),
                   [](const GtSample& a, const GtSample& b) { return a.t_ns < b.t_ns; });
  return gt;
}

bool InterpolateGt(const std::vector<GtSample>& gt,
                   int64_t t_ns,
                   double max_gap_s,
                   Eigen::Vector2d* p_xy,
                   std::optional<double>* z) {
  CHECK(p_xy != nullptr && z != nullptr);
  size_t k0 = 0, k1 = 0;
  double alpha = 0.0;
  if (!Bracket(gt, t_ns, max_gap_s, &k0, &k1, &alpha)) return false;
  const GtSample& a = gt[k0];
  const GtSample& b = gt[k1];
  *p_xy << Lerp(a.x, b.x, alpha), Lerp(a.y, b.y, alpha);
  if (a.z.has_value() && b.z.has_value()) {
    *z = Lerp(*a.z, *b.z, alpha);
  } else {
    z->reset();
  }
  return true;
}

bool InterpolateTrajectory(const Trajectory& trajectory,
                           int64_t t_ns,
                           double max_gap_s,
                           Eigen::Vector3d* p_w_b) {
  CHECK(p_w_b != nullptr);
  size_t k0 = 0, k1 = 0;
  double alpha = 0.0;
  if (!Bracket(trajectory.points, t_ns, max_gap_s, &k0, &k1, &alpha)) return false;
  const Eigen::Vector3d& a = trajectory.points[k0].p_w_b;
  const Eigen::Vector3d& b = trajectory.points[k1].p_w_b;
  *p_w_b = a + alpha * (b - a);
  return true;
}

Eigen::Isometry3d EstimateAlignment(const Trajectory& estimate,
                                    const std::vector<GtSample>& gt,
                                    const AteOptions& options) {
  return AlignmentOf(Associate(estimate, gt, options), options.alignment);
}

Trajectory ApplyAlignment(const Trajectory& estimate, const Eigen::Isometry3d& T_gt_est) {
  Trajectory aligned = estimate;
  const Eigen::Quaterniond q_gt_est(T_gt_est.rotation());
  const Eigen::Matrix2d R_xy = T_gt_est.linear().topLeftCorner<2, 2>();
  for (TrajectoryPoint& point : aligned.points) {
    point.p_w_b = T_gt_est * point.p_w_b;
    point.q_w_b = (q_gt_est * point.q_w_b).normalized();
    // Exact for rotations about z (SE(2)); the (x, y) block otherwise.
    if (point.cov_xy.has_value()) point.cov_xy = R_xy * *point.cov_xy * R_xy.transpose();
  }
  return aligned;
}

AteResult ComputeAte(const Trajectory& estimate,
                     const std::vector<GtSample>& gt,
                     const AteOptions& options) {
  const Association association = Associate(estimate, gt, options);
  AteResult result;
  result.agent = estimate.agent;
  result.n_estimates = static_cast<int>(estimate.points.size());
  result.n_associated = static_cast<int>(association.size());
  result.T_gt_est = AlignmentOf(association, options.alignment);
  result.errors.reserve(association.size());
  result.times_ns = association.times_ns;
  for (size_t k = 0; k < association.size(); ++k) {
    const Eigen::Vector3d p = result.T_gt_est * association.est[k];
    const Eigen::Vector2d d_xy = p.head<2>() - association.gt_xy[k];
    double error = d_xy.norm();
    if (association.gt_z[k].has_value()) {
      const double error_3d = std::hypot(error, p.z() - *association.gt_z[k]);
      result.errors_3d.push_back(error_3d);
      if (options.use_z) error = error_3d;
    }
    result.errors.push_back(error);
  }
  result.stats = ComputeStats(result.errors);
  result.stats_3d = ComputeStats(result.errors_3d);
  return result;
}

std::vector<PairResult> ComputeRelativeErrors(const Trajectories& estimates,
                                              const Recording& recording,
                                              const AteOptions& options) {
  std::string error;
  CHECK(options.IsValid(&error)) << error;
  std::vector<std::string> ids;  // sorted: Trajectories is a std::map
  std::map<std::string, std::vector<GtSample>> gts;
  std::map<std::string, Trajectory> trajectories;
  for (const auto& [id, trajectory] : estimates) {
    if (trajectory.points.empty()) continue;
    CHECK(IsTimeOrdered(trajectory.points)) << "estimate of '" << id << "' not time-ordered";
    ids.push_back(id);
    gts[id] = GtOfAgent(recording, id);
    trajectories[id] =
        options.alignment == Alignment::kNone
            ? trajectory
            : ApplyAlignment(trajectory, EstimateAlignment(trajectory, gts[id], options));
  }

  std::vector<PairResult> results;
  for (size_t i = 0; i < ids.size(); ++i) {
    for (size_t j = i + 1; j < ids.size(); ++j) {
      PairResult result;
      result.agent_a = ids[i];
      result.agent_b = ids[j];
      const Trajectory& est_a = trajectories[ids[i]];
      const Trajectory& est_b = trajectories[ids[j]];
      for (const TrajectoryPoint& point_a : est_a.points) {
        ++result.n_epochs;
        const int64_t t_ns = point_a.t_ns;
        Eigen::Vector3d p_b = Eigen::Vector3d::Zero();
        Eigen::Vector2d gt_a = Eigen::Vector2d::Zero(), gt_b = Eigen::Vector2d::Zero();
        std::optional<double> z_a, z_b;
        if (!InterpolateTrajectory(est_b, t_ns, options.max_gap_s, &p_b) ||
            !InterpolateGt(gts[ids[i]], t_ns, options.max_gap_s, &gt_a, &z_a) ||
            !InterpolateGt(gts[ids[j]], t_ns, options.max_gap_s, &gt_b, &z_b)) {
          continue;
        }
        const Eigen::Vector2d d_gt = gt_b - gt_a;
        const Eigen::Vector2d d_est = p_b.head<2>() - point_a.p_w_b.head<2>();
        if (d_gt.norm() < options.min_pair_distance_m) {
          ++result.n_too_close;
          continue;
        }
        double dist_gt = d_gt.norm();
        double dist_est = d_est.norm();
        if (options.use_z && z_a.has_value() && z_b.has_value()) {
          dist_gt = std::hypot(dist_gt, *z_b - *z_a);
          dist_est = std::hypot(dist_est, p_b.z() - point_a.p_w_b.z());
        }
        const double bearing_est = std::atan2(d_est.y(), d_est.x());
        const double bearing_gt = std::atan2(d_gt.y(), d_gt.x());
        const double angle = std::abs(std::remainder(bearing_est - bearing_gt, 2.0 * M_PI));
        ++result.n_associated;
        result.times_ns.push_back(t_ns);
        result.distance_errors_m.push_back(std::abs(dist_est - dist_gt));
        result.angle_errors_deg.push_back(angle * kRadToDeg);
      }
      result.distance_m = ComputeStats(result.distance_errors_m);
      result.angle_deg = ComputeStats(result.angle_errors_deg);
      results.push_back(std::move(result));
    }
  }
  return results;
}

std::vector<double> PooledAteErrors(const Trajectories& estimates,
                                    const Recording& recording,
                                    const AteOptions& options) {
  std::vector<double> errors;
  for (const auto& [agent, trajectory] : estimates) {
    if (trajectory.points.empty()) continue;
    const AteResult ate = ComputeAte(trajectory, GtOfAgent(recording, agent), options);
    errors.insert(errors.end(), ate.errors.begin(), ate.errors.end());
  }
  return errors;
}

NeesResult PositionNees(const Trajectories& estimates,
                        const Recording& recording,
                        double max_gap_s) {
  NeesResult out;
  double sum = 0.0;
  int inside = 0;
  for (const auto& [agent, trajectory] : estimates) {
    const std::vector<GtSample> gt = GtOfAgent(recording, agent);
    for (const TrajectoryPoint& p : trajectory.points) {
      if (!p.cov_xy) continue;
      Eigen::Vector2d p_gt;
      std::optional<double> z;
      if (!InterpolateGt(gt, p.t_ns, max_gap_s, &p_gt, &z)) continue;
      const Eigen::LDLT<Eigen::Matrix2d> ldlt(*p.cov_xy);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) continue;
      const Eigen::Vector2d e = p.p_w_b.head<2>() - p_gt;
      const double nees = e.dot(ldlt.solve(e));
      if (!std::isfinite(nees)) continue;
      sum += nees;
      inside += nees <= 5.991;
      ++out.n;
    }
  }
  if (out.n > 0) {
    out.mean = sum / out.n;
    out.inside_95 = static_cast<double>(inside) / out.n;
  }
  return out;
}

}  // namespace rovar::eval
