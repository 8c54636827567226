#pragma once
// IMU preintegration factor between consecutive nodes i -> j of one inertial agent
// (Forster et al., T-RO 2017, eq. 45; the preintegration and its Jacobians are in
// factors/imu_preintegration.hpp), and the random walk of the IMU biases.
//
// States at a node (typed keys, graph/state_key.hpp): the planar pose {x, y, yaw}, the
// tilt {roll, pitch}, the velocity v_w_b, the biases b_g, b_a, and the height z (the
// tag's height state, or the mount's fixed height). The IMU is taken at the body origin
// at the tag's height (the lever arm is not modelled). Orientation and position:
//
//   R_w_b = Rz(yaw) Ry(pitch) Rx(roll),   p_w_b = (x, y, z)
//
// (roll and pitch are wrapped in differences; the chart is singular only at pitch = +-pi/2,
// which no walker, robot or drone in level flight reaches). The residual lives on SO(3):
//
//   db_g = b_g,i - b_g0,  db_a = b_a,i - b_a0  (b_0: the preintegration's linearisation bias)
//   r_R = Log( (dR Exp(J_R_g db_g))^T R_i^T R_j )
//   r_v = R_i^T (v_j - v_i - g_w T) - (dv + J_v_g db_g + J_v_a db_a)
//   r_p = R_i^T (p_j - p_i - v_i T - 1/2 g_w T^2) - (dp + J_p_g db_g + J_p_a db_a)
//   r   = U (r_R, r_v, r_p),  U^T U = Sigma^-1 (the preintegration's covariance)   (9)
//
// g_w: gravity in the world frame (m/s^2; (0, 0, -9.81) where z is up). Blocks: pose_i [3], tilt_i
// [2], v_i [3], b_g,i [3], b_a,i [3], pose_j [3], tilt_j [2], v_j [3], and with a height state z_i
// [1], z_j [1] -> <9, 3,2,3,3,3, 3,2,3
// (,1,1)>. Units m, s, rad. The bias Jacobians enter through the first-order correction
// above (Forster Sec. VI-A), so a solve that moves b_i away from b_0 needs no
// re-integration; AutoDiff differentiates through it. No robust loss inside.
//
// ImuBiasWalkFactor: r = (b_j - b_i) / (sigma_walk sqrt(T)) for b_g or b_a (3 residuals,
// blocks b_i [3], b_j [3]).

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <ceres/rotation.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <optional>

#include "factors/imu_preintegration.hpp"
#include "factors/pose2.hpp"

namespace rovar::factors {

constexpr int kTiltSize = 2;  // {roll, pitch}

// R_w_b = Rz(yaw) Ry(pitch) Rx(roll), for double and ceres::Jet.
template <typename T>
Eigen::Matrix<T, 3, 3> RotationFromYawTilt(const T& yaw, const T& roll, const T& pitch) {
  using std::cos;
  using std::sin;
  const T cy = cos(yaw), sy = sin(yaw), cp = cos(pitch), sp = sin(pitch), cr = cos(roll),
          sr = sin(roll);
  Eigen::Matrix<T, 3, 3> R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

// (yaw, roll, pitch) of R_w_b (the inverse of RotationFromYawTilt away from pitch +-pi/2).
inline Eigen::Vector3d YawTiltFromRotation(const Eigen::Matrix3d& R) {
  return {std::atan2(R(1, 0), R(0, 0)), std::atan2(R(2, 1), R(2, 2)),
          std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2)))};
}

class ImuFactor {
 public:
  // z_fixed: the mount's fixed height (the 8-block form); unset: z_i, z_j are blocks.
  ImuFactor(const ImuPreintegration& preintegration,
            const Eigen::Vector3d& gravity_w,
            std::optional<double> z_fixed)
      : pre_(preintegration), g_w_(gravity_w), z_fixed_(z_fixed.value_or(0.0)) {
    const ImuPreintegration::Matrix9d cov =
        0.5 * (pre_.covariance() + pre_.covariance().transpose()) +
        1e-12 * ImuPreintegration::Matrix9d::Identity();
    const ImuPreintegration::Matrix9d info = cov.inverse();
    sqrt_info_ = Eigen::LLT<ImuPreintegration::Matrix9d>(info).matrixU();
  }

  template <typename T>
  bool operator()(const T* pose_i,
                  const T* tilt_i,
                  const T* v_i,
                  const T* bg_i,
                  const T* ba_i,
                  const T* pose_j,
                  const T* tilt_j,
                  const T* v_j,
                  T* residual) const {
    const T z(z_fixed_);
    return Evaluate(pose_i, tilt_i, v_i, bg_i, ba_i, pose_j, tilt_j, v_j, z, z, residual);
  }

  template <typename T>
  bool operator()(const T* pose_i,
                  const T* tilt_i,
                  const T* v_i,
                  const T* bg_i,
                  const T* ba_i,
                  const T* pose_j,
                  const T* tilt_j,
                  const T* v_j,
                  const T* z_i,
                  const T* z_j,
                  T* residual) const {
    return Evaluate(pose_i, tilt_i, v_i, bg_i, ba_i, pose_j, tilt_j, v_j, z_i[0], z_j[0], residual);
  }

  // Owned by the caller; CHECK-fails for an empty preintegration (dt = 0) or a
  // non-finite gravity.
  static ceres::CostFunction* Create(const ImuPreintegration& preintegration,
                                     const Eigen::Vector3d& gravity_w,
                                     std::optional<double> z_fixed) {
    CHECK(preintegration.dt_s() > 0.0) << "ImuFactor: empty preintegration";
    CHECK(gravity_w.allFinite()) << "ImuFactor: gravity not finite";
    auto* functor = new ImuFactor(preintegration, gravity_w, z_fixed);
    if (z_fixed) {
      return new ceres::AutoDiffCostFunction<ImuFactor, 9, kPoseSize, kTiltSize, 3, 3, 3, kPoseSize,
                                             kTiltSize, 3>(functor);
    }
    return new ceres::AutoDiffCostFunction<ImuFactor, 9, kPoseSize, kTiltSize, 3, 3, 3, kPoseSize,
                                           kTiltSize, 3, 1, 1>(functor);
  }

 private:
  template <typename T>
  bool Evaluate(const T* pose_i,
                const T* tilt_i,
                const T* v_i,
                const T* bg_i,
                const T* ba_i,
                const T* pose_j,
                const T* tilt_j,
                const T* v_j,
                const T& z_i,
                const T& z_j,
                T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    using Mat3 = Eigen::Matrix<T, 3, 3>;
    const Mat3 R_i = RotationFromYawTilt(pose_i[2], tilt_i[0], tilt_i[1]);
    const Mat3 R_j = RotationFromYawTilt(pose_j[2], tilt_j[0], tilt_j[1]);
    const Vec3 dbg = Eigen::Map<const Vec3>(bg_i) - pre_.gyro_bias().cast<T>();
    const Vec3 dba = Eigen::Map<const Vec3>(ba_i) - pre_.acc_bias().cast<T>();

    const Vec3 phi_corr = pre_.J_R_g().cast<T>() * dbg;
    Mat3 corr;
    ceres::AngleAxisToRotationMatrix(phi_corr.data(), corr.data());  // column-major
    const Mat3 error_R = (pre_.dR().cast<T>() * corr).transpose() * R_i.transpose() * R_j;
    Vec3 r_R;
    ceres::RotationMatrixToAngleAxis(error_R.data(), r_R.data());

    const double T_s = pre_.dt_s();
    const Vec3 g = g_w_.cast<T>();
    const Vec3 vi = Eigen::Map<const Vec3>(v_i), vj = Eigen::Map<const Vec3>(v_j);
    const Vec3 pi(pose_i[0], pose_i[1], z_i), pj(pose_j[0], pose_j[1], z_j);
    const Vec3 r_v =
        R_i.transpose() * (vj - vi - g * T_s) -
        (pre_.dv().cast<T>() + pre_.J_v_g().cast<T>() * dbg + pre_.J_v_a().cast<T>() * dba);
    const Vec3 r_p =
        R_i.transpose() * (pj - pi - vi * T_s - 0.5 * g * T_s * T_s) -
        (pre_.dp().cast<T>() + pre_.J_p_g().cast<T>() * dbg + pre_.J_p_a().cast<T>() * dba);
    Eigen::Matrix<T, 9, 1> r;
    r << r_R, r_v, r_p;
    Eigen::Map<Eigen::Matrix<T, 9, 1>> out(residual);
    out = sqrt_info_.cast<T>() * r;
    return true;
  }

  ImuPreintegration pre_;
  Eigen::Vector3d g_w_;
  double z_fixed_;
  ImuPreintegration::Matrix9d sqrt_info_;
};

class ImuBiasWalkFactor {
 public:
  ImuBiasWalkFactor(double dt_s, double sigma_walk)
      : scale_(1.0 / (sigma_walk * std::sqrt(dt_s))) {}

  template <typename T>
  bool operator()(const T* b_i, const T* b_j, T* residual) const {
    for (int k = 0; k < 3; ++k) residual[k] = scale_ * (b_j[k] - b_i[k]);
    return true;
  }

  // Owned by the caller; CHECK-fails unless dt_s > 0 and sigma_walk > 0 (finite).
  static ceres::CostFunction* Create(double dt_s, double sigma_walk) {
    CHECK(std::isfinite(dt_s) && dt_s > 0.0) << "dt_s must be > 0";
    CHECK(std::isfinite(sigma_walk) && sigma_walk > 0.0) << "sigma_walk must be > 0";
    return new ceres::AutoDiffCostFunction<ImuBiasWalkFactor, 3, 3, 3>(
        new ImuBiasWalkFactor(dt_s, sigma_walk));
  }

 private:
  double scale_;
};

}  // namespace rovar::factors
