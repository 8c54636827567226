#pragma once
// Constant-velocity (white-acceleration) prior over three consecutive nodes of one agent:
// the motion model where there is no odometry, and the README's worked example of a
// factor type (this functor, its builder src/graph/builders/constant_velocity_builder.hpp,
// their tests, one line of src/graph/factor_registry.cpp).
//
//   v1 = (p1 - p0) / dt1,   v2 = (p2 - p1) / dt2
//   r  = weight * (v2 - v1) / (sigma_acc_mps2 * sqrt((dt1 + dt2) / 2))        (2 residuals)
//
// p_k = (pose_k[0], pose_k[1]) at times t0 < t1 < t2, dt1 = t1 - t0, dt2 = t2 - t1 (s).
// Blocks: pose_0, pose_1, pose_2 [3: x, y, yaw each] (world frame, m, rad; yaw does not
// enter) -> <2, 3, 3, 3>. sigma_acc_mps2 is the white-noise acceleration density
// (m/s^2 per sqrt(Hz)): the velocity change over the mean interval (dt1 + dt2) / 2 has
// std sigma_acc_mps2 * sqrt((dt1 + dt2) / 2) (m/s). No robust loss inside.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <cmath>
#include <string>

#include "factors/pose2.hpp"

namespace rovar::factors {

struct ConstantVelocityPrior {
  double dt1_s = 0.0;           // t1 - t0, s, > 0
  double dt2_s = 0.0;           // t2 - t1, s, > 0
  double sigma_acc_mps2 = 1.0;  // white-acceleration density, > 0
  double weight = 1.0;          // >= 0
};

class ConstantVelocityFactor {
 public:
  explicit ConstantVelocityFactor(const ConstantVelocityPrior& prior)
      : inv_dt1_(1.0 / prior.dt1_s),
        inv_dt2_(1.0 / prior.dt2_s),
        scale_(prior.weight /
               (prior.sigma_acc_mps2 * std::sqrt(0.5 * (prior.dt1_s + prior.dt2_s)))) {}

  template <typename T>
  bool operator()(const T* pose_0, const T* pose_1, const T* pose_2, T* residual) const {
    for (int k = 0; k < 2; ++k) {
      const T v1 = (pose_1[k] - pose_0[k]) * inv_dt1_;
      const T v2 = (pose_2[k] - pose_1[k]) * inv_dt2_;
      residual[k] = scale_ * (v2 - v1);
    }
    return true;
  }

  // Owned by the caller; CHECK-fails unless dt1, dt2, sigma_acc > 0 and weight >= 0
  // (all finite).
  static ceres::CostFunction* Create(const ConstantVelocityPrior& prior) {
    CHECK(std::isfinite(prior.dt1_s) && prior.dt1_s > 0.0) << "dt1_s must be > 0";
    CHECK(std::isfinite(prior.dt2_s) && prior.dt2_s > 0.0) << "dt2_s must be > 0";
    CHECK(std::isfinite(prior.sigma_acc_mps2) && prior.sigma_acc_mps2 > 0.0)
        << "sigma_acc_mps2 must be > 0";
    CHECK(std::isfinite(prior.weight) && prior.weight >= 0.0) << "weight must be >= 0";
    return new ceres::AutoDiffCostFunction<ConstantVelocityFactor, 2, kPoseSize, kPoseSize,
                                           kPoseSize>(new ConstantVelocityFactor(prior));
  }

 private:
  double inv_dt1_, inv_dt2_;
  double scale_;  // weight / (sigma_acc * sqrt((dt1 + dt2) / 2))
};

}  // namespace rovar::factors
