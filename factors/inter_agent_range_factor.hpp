#pragma once
// UWB range between the tags of two agents a and b (beyond the paper).
//
//   r = weight * (|p_w_tag(pose_a; mount_a) - p_w_tag(pose_b; mount_b)| - range_m) / sigma_m
//                                                                            (1 residual)
//
// p_w_tag as in factors/pose2.hpp (each agent's own tag height and lever arm). Blocks:
// pose_a [3: x, y, yaw], pose_b [3: x, y, yaw] (world frame, m, rad) -> <1, 3, 3>.
// Whitened by 1/sigma_m; weight >= 0 (default 1). No robust loss inside. The evaluation
// fails (returns false) when the two tags coincide, |d|^2 < 1e-12 m^2, where the range
// has no derivative.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <cmath>
#include <string>

#include "factors/pose2.hpp"

namespace rovar::factors {

struct InterAgentRangeMeasurement {
  double range_m = 0.0;  // measured tag-to-tag range, m
  double sigma_m = 0.1;  // range noise std, m
  double weight = 1.0;   // >= 0
};

class InterAgentRangeFactor {
 public:
  static constexpr double kMinDistanceSq = 1e-12;  // m^2

  InterAgentRangeFactor(const InterAgentRangeMeasurement& z,
                        const TagMount& mount_a,
                        const TagMount& mount_b)
      : mount_a_(mount_a), mount_b_(mount_b), range_m_(z.range_m), scale_(z.weight / z.sigma_m) {}

  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, T* residual) const {
    using std::sqrt;
    T p_w_a[3], p_w_b[3];
    TagPosition(pose_a, mount_a_, p_w_a);
    TagPosition(pose_b, mount_b_, p_w_b);
    const T d[3] = {p_w_a[0] - p_w_b[0], p_w_a[1] - p_w_b[1], p_w_a[2] - p_w_b[2]};
    const T d_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (d_sq < kMinDistanceSq) return false;
    residual[0] = scale_ * (sqrt(d_sq) - range_m_);
    return true;
  }

  // Finite numbers, sigma_m > 0, weight >= 0, range_m >= 0.
  static bool IsValid(const InterAgentRangeMeasurement& z, std::string* error) {
    const char* problem = nullptr;
    if (!std::isfinite(z.range_m) || !std::isfinite(z.sigma_m) || !std::isfinite(z.weight)) {
      problem = "InterAgentRangeMeasurement: every field must be finite";
    } else if (!(z.sigma_m > 0.0)) {
      problem = "InterAgentRangeMeasurement: sigma_m must be > 0";
    } else if (!(z.weight >= 0.0)) {
      problem = "InterAgentRangeMeasurement: weight must be >= 0";
    } else if (!(z.range_m >= 0.0)) {
      problem = "InterAgentRangeMeasurement: range_m must be >= 0";
    }
    if (problem != nullptr && error != nullptr) *error = problem;
    return problem == nullptr;
  }

  // Owned by the caller; CHECK-fails on an invalid measurement or mount.
  static ceres::CostFunction* Create(const InterAgentRangeMeasurement& z,
                                     const TagMount& mount_a,
                                     const TagMount& mount_b) {
    std::string error;
    CHECK(IsValid(z, &error)) << error;
    CHECK(mount_a.IsValid(&error)) << error;
    CHECK(mount_b.IsValid(&error)) << error;
    return new ceres::AutoDiffCostFunction<InterAgentRangeFactor, 1, kPoseSize, kPoseSize>(
        new InterAgentRangeFactor(z, mount_a, mount_b));
  }

 private:
  TagMount mount_a_, mount_b_;
  double range_m_;
  double scale_;  // weight / sigma_m
};

}  // namespace rovar::factors
