#pragma once
// VO relative motion between consecutive nodes i -> j of one agent.
//
//   r[0:2] = weight * (R(-yaw_i) (p_j - p_i) - (dx, dy)) / sigma_xy_m
//   r[2]   = weight * NormalizeAngle(yaw_j - yaw_i - dyaw) / sigma_yaw_rad     (3 residuals)
//
// Blocks: pose_i [3: x, y, yaw], pose_j [3: x, y, yaw] (world frame, m, rad) -> <3, 3, 3>.
// The measurement (dx, dy, dyaw) is the body-frame motion from i to j expressed in the
// body frame at i (x forward, y left; rovar/vo/camera.hpp), as vo::VoFeatures gives it.
// No manifold: the yaw residual is wrapped to (-pi, pi]. Whitened by 1/sigma; weight
// (>= 0, default 1) is the learned per-epoch factor weight a_vo. No robust loss inside.
//
// VoMotionFromFeatures turns vo::VoFeatures into a measurement with the information
// scaled by the matched-keypoint count M (the same inflation as the simulator's
// src/sim/vo_model.cpp):
//   k(M)      = min(max_inflation, 1 + (ref_keypoints / max(M, 1))^keypoint_power)
//   sigma_xy  = (sigma_xy_min_m + sigma_xy_per_m * r) * k(M)
//   sigma_yaw = (sigma_yaw_min_rad + sigma_yaw_per_rad * |dyaw| + sigma_yaw_per_m * r) * k(M)
// with r = |(dx, dy)| (m) and M = keypoints_min. No measurement (nullopt) when the
// interval is not covered (!valid) or holds a VO reset / lost tracking (reset): a factor
// is never built across a VO reset.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>
#include <string>

#include "factors/pose2.hpp"
#include "rovar/vo/vo_features.hpp"

namespace rovar::factors {

struct VoMotionMeasurement {
  double dx = 0.0, dy = 0.0;    // translation i -> j in the body frame at i, m
  double dyaw = 0.0;            // yaw change i -> j, rad
  double sigma_xy_m = 0.05;     // std of dx and dy, m
  double sigma_yaw_rad = 0.01;  // std of dyaw, rad
  double weight = 1.0;          // factor weight a_vo, >= 0
};

struct VoNoiseModel {
  double sigma_xy_min_m = 0.01;      // translation std floor, m
  double sigma_xy_per_m = 0.05;      // translation std per metre travelled
  double sigma_yaw_min_rad = 0.005;  // yaw std floor, rad
  double sigma_yaw_per_rad = 0.05;   // yaw std per radian turned
  double sigma_yaw_per_m = 0.01;     // yaw std per metre travelled, rad/m
  double ref_keypoints = 300.0;      // M at which the noise doubles (k = 2)
  double keypoint_power = 2.0;       // steepness of k(M)
  double max_inflation = 10.0;       // cap on k(M), >= 1

  // Finite, the two floors > 0, the per-unit terms >= 0, ref_keypoints > 0,
  // keypoint_power >= 0, max_inflation >= 1.
  bool IsValid(std::string* error) const {
    const char* problem = nullptr;
    const double all[] = {sigma_xy_min_m,  sigma_xy_per_m, sigma_yaw_min_rad, sigma_yaw_per_rad,
                          sigma_yaw_per_m, ref_keypoints,  keypoint_power,    max_inflation};
    if (!std::all_of(std::begin(all), std::end(all), [](double v) { return std::isfinite(v); })) {
      problem = "VoNoiseModel: every field must be finite";
    } else if (!(sigma_xy_min_m > 0.0) || !(sigma_yaw_min_rad > 0.0)) {
      problem = "VoNoiseModel: sigma_xy_min_m and sigma_yaw_min_rad must be > 0";
    } else if (sigma_xy_per_m < 0.0 || sigma_yaw_per_rad < 0.0 || sigma_yaw_per_m < 0.0) {
      problem = "VoNoiseModel: the per-unit sigmas must be >= 0";
    } else if (!(ref_keypoints > 0.0)) {
      problem = "VoNoiseModel: ref_keypoints must be > 0";
    } else if (keypoint_power < 0.0) {
      problem = "VoNoiseModel: keypoint_power must be >= 0";
    } else if (!(max_inflation >= 1.0)) {
      problem = "VoNoiseModel: max_inflation must be >= 1";
    }
    if (problem != nullptr && error != nullptr) *error = problem;
    return problem == nullptr;
  }

  // k(M) of the file comment.
  // 1 for odometry that is not visual (keypoints < 0: VoSample::kNotVisual).
  double Inflation(int keypoints) const {
    if (keypoints < 0) return 1.0;
    const double m = std::max(static_cast<double>(keypoints), 1.0);
    return std::min(max_inflation, 1.0 + std::pow(ref_keypoints / m, keypoint_power));
  }
};

class VoMotionFactor {
 public:
  explicit VoMotionFactor(const VoMotionMeasurement& z)
      : dx_(z.dx),
        dy_(z.dy),
        dyaw_(z.dyaw),
        scale_xy_(z.weight / z.sigma_xy_m),
        scale_yaw_(z.weight / z.sigma_yaw_rad) {}

  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, T* residual) const {
    const T dp_w[2] = {pose_j[0] - pose_i[0], pose_j[1] - pose_i[1]};
    T dp_i[2];
    RotateYaw(T(-pose_i[2]), dp_w, dp_i);
    residual[0] = scale_xy_ * (dp_i[0] - dx_);
    residual[1] = scale_xy_ * (dp_i[1] - dy_);
    residual[2] = scale_yaw_ * NormalizeAngle(T(pose_j[2] - pose_i[2] - dyaw_));
    return true;
  }

  // Finite numbers, both sigmas > 0, weight >= 0.
  static bool IsValid(const VoMotionMeasurement& z, std::string* error) {
    const char* problem = nullptr;
    if (!std::isfinite(z.dx) || !std::isfinite(z.dy) || !std::isfinite(z.dyaw) ||
        !std::isfinite(z.sigma_xy_m) || !std::isfinite(z.sigma_yaw_rad) ||
        !std::isfinite(z.weight)) {
      problem = "VoMotionMeasurement: every field must be finite";
    } else if (!(z.sigma_xy_m > 0.0) || !(z.sigma_yaw_rad > 0.0)) {
      problem = "VoMotionMeasurement: sigma_xy_m and sigma_yaw_rad must be > 0";
    } else if (!(z.weight >= 0.0)) {
      problem = "VoMotionMeasurement: weight must be >= 0";
    }
    if (problem != nullptr && error != nullptr) *error = problem;
    return problem == nullptr;
  }

  // Owned by the caller; CHECK-fails on an invalid measurement.
  static ceres::CostFunction* Create(const VoMotionMeasurement& z) {
    std::string error;
    CHECK(IsValid(z, &error)) << error;
    return new ceres::AutoDiffCostFunction<VoMotionFactor, 3, kPoseSize, kPoseSize>(
        new VoMotionFactor(z));
  }

 private:
  double dx_, dy_, dyaw_;
  double scale_xy_;   // weight / sigma_xy_m
  double scale_yaw_;  // weight / sigma_yaw_rad
};

// The measurement of one VO interval, or nullopt when it must not give a factor (not
// covered, or a reset inside). CHECK-fails on an invalid model or weight (< 0, not finite).
inline std::optional<VoMotionMeasurement> VoMotionFromFeatures(const vo::VoFeatures& f,
                                                               const VoNoiseModel& model,
                                                               double weight = 1.0) {
  std::string error;
  CHECK(model.IsValid(&error)) << error;
  CHECK(std::isfinite(weight) && weight >= 0.0) << "VoMotionFromFeatures: weight " << weight;
  if (!f.valid || f.reset) return std::nullopt;
  const double r = std::hypot(f.dx, f.dy);
  const double k = model.Inflation(f.keypoints_min);
  VoMotionMeasurement z;
  z.dx = f.dx;
  z.dy = f.dy;
  z.dyaw = f.dyaw;
  z.sigma_xy_m = (model.sigma_xy_min_m + model.sigma_xy_per_m * r) * k;
  z.sigma_yaw_rad = (model.sigma_yaw_min_rad + model.sigma_yaw_per_rad * std::abs(f.dyaw) +
                     model.sigma_yaw_per_m * r) *
                    k;
  z.weight = weight;
  return z;
}

}  // namespace rovar::factors
