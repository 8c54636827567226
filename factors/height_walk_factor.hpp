#pragma once
// Random walk of the tag height between two consecutive nodes of one agent:
//
//   r = (z_1 - z_0) / (sigma_m * sqrt(dt_s))                              (1 residual)
//
// z_k is the node's tag height state (graph::StateKind::kHeight; world z, metres) at
// times t0 < t1, dt_s = t1 - t0 (s). sigma_m is the height's random-walk density: the
// std of its change over one second (m / sqrt(s)). Blocks: z_0 [1], z_1 [1] -> <1, 1, 1>.
// No robust loss inside. The smoothers add it themselves for every agent whose height is
// a state (factors::TagMount::height_state); it is not a configurable factor type.
//
// HeightChangeFactor: the change measured by odometry that gives heights (a drone's
// lidar- or visual-inertial odometry; vo::VoFeatures::dz):
//
//   r = weight * (z_1 - z_0 - dz_m) / sigma_m                              (1 residual)
//
// same blocks, sigma_m the measured change's std (m), weight >= 0.
//
// HeightFloorFactor: the tag is not below the floor z_floor_m (one-sided):
//
//   r = max(0, z_floor_m - z) / sigma_m                                    (1 residual)
//
// block z [1] -> <1, 1>; zero (and flat) at or above the floor.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <cmath>

namespace rovar::factors {

class HeightWalkFactor {
 public:
  HeightWalkFactor(double dt_s, double sigma_m) : scale_(1.0 / (sigma_m * std::sqrt(dt_s))) {}

  template <typename T>
  bool operator()(const T* z_0, const T* z_1, T* residual) const {
    residual[0] = scale_ * (z_1[0] - z_0[0]);
    return true;
  }

  // Owned by the caller; CHECK-fails unless dt_s > 0 and sigma_m > 0 (finite).
  static ceres::CostFunction* Create(double dt_s, double sigma_m) {
    CHECK(std::isfinite(dt_s) && dt_s > 0.0) << "dt_s must be > 0";
    CHECK(std::isfinite(sigma_m) && sigma_m > 0.0) << "sigma_m must be > 0";
    return new ceres::AutoDiffCostFunction<HeightWalkFactor, 1, 1, 1>(
        new HeightWalkFactor(dt_s, sigma_m));
  }

 private:
  double scale_;  // 1 / (sigma_m * sqrt(dt_s))
};

class HeightChangeFactor {
 public:
  HeightChangeFactor(double dz_m, double sigma_m, double weight)
      : dz_m_(dz_m), scale_(weight / sigma_m) {}

  template <typename T>
  bool operator()(const T* z_0, const T* z_1, T* residual) const {
    residual[0] = scale_ * (z_1[0] - z_0[0] - dz_m_);
    return true;
  }

  // Owned by the caller; CHECK-fails unless dz_m is finite, sigma_m > 0 and weight >= 0.
  static ceres::CostFunction* Create(double dz_m, double sigma_m, double weight = 1.0) {
    CHECK(std::isfinite(dz_m)) << "dz_m must be finite";
    CHECK(std::isfinite(sigma_m) && sigma_m > 0.0) << "sigma_m must be > 0";
    CHECK(std::isfinite(weight) && weight >= 0.0) << "weight must be >= 0";
    return new ceres::AutoDiffCostFunction<HeightChangeFactor, 1, 1, 1>(
        new HeightChangeFactor(dz_m, sigma_m, weight));
  }

 private:
  double dz_m_;
  double scale_;  // weight / sigma_m
};

class HeightFloorFactor {
 public:
  HeightFloorFactor(double z_floor_m, double sigma_m)
      : z_floor_m_(z_floor_m), scale_(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* z, T* residual) const {
    const T below = T(z_floor_m_) - z[0];
    residual[0] = below > T(0.0) ? scale_ * below : T(0.0);
    return true;
  }

  // Owned by the caller; CHECK-fails unless z_floor_m is finite and sigma_m > 0.
  static ceres::CostFunction* Create(double z_floor_m, double sigma_m) {
    CHECK(std::isfinite(z_floor_m)) << "z_floor_m must be finite";
    CHECK(std::isfinite(sigma_m) && sigma_m > 0.0) << "sigma_m must be > 0";
    return new ceres::AutoDiffCostFunction<HeightFloorFactor, 1, 1>(
        new HeightFloorFactor(z_floor_m, sigma_m));
  }

 private:
  double z_floor_m_;
  double scale_;  // 1 / sigma_m
};

}  // namespace rovar::factors
