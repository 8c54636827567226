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
// g_w: gravity in the world frame (m/s^2; (0, 0, -9.81) where z is up). Blocks: pose_i [3],
// tilt_i [2], v_i [3], b_g,i [3], b_a,i [3], pose_j [3], tilt_j [2], v_j [3], and with a
// height state z_i [1], z_j [1]. Units m, s, rad. The bias Jacobians enter through the
// first-order correction above (Forster Sec. VI-A), so a solve that moves b_i away from
// b_0 needs no re-integration. No robust loss inside.
//
// Jacobians (analytic; Forster eq. 72-76 with right perturbations R <- R Exp(dtheta)).
// With E = Exp(r_R), J^-1 = Jr^-1(r_R), phi = J_R_g db_g, a_v = v_j - v_i - g_w T and
// a_p = p_j - p_i - v_i T - 1/2 g_w T^2:
//
//   d r_R / dtheta_i = -J^-1 R_j^T R_i          d r_R / dtheta_j = J^-1
//   d r_v / dtheta_i = [R_i^T a_v]x             d r_p / dtheta_i = [R_i^T a_p]x
//   d r_v / dv_i = -R_i^T,  d r_v / dv_j = R_i^T,  d r_p / dv_i = -R_i^T T
//   d r_p / dp_i = -R_i^T,  d r_p / dp_j = R_i^T   (columns x, y of the pose, z of z)
//   d r_R / db_g = -J^-1 E^T Jr(phi) J_R_g,  d r_v / db = -J_v_*,  d r_p / db = -J_p_*
//
// and the angles to dtheta (R = Rz(yaw) Ry(pitch) Rx(roll): R^T dR = [e_x]x droll +
// [Rx^T e_y]x dpitch + [R^T e_z]x dyaw):
//
//   dtheta = R^T e_z dyaw + e_x droll + (0, cos roll, -sin roll) dpitch
//
// The whitened Jacobians are U times these.
//
// ImuBiasWalkFactor: r = (b_j - b_i) / (sigma_walk sqrt(T)) for b_g or b_a (3 residuals,
// blocks b_i [3], b_j [3]).

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <type_traits>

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

class ImuFactor : public ceres::CostFunction {
 public:
  // z_fixed: the mount's fixed height (the 8-block form); unset: z_i, z_j are blocks.
  ImuFactor(const ImuPreintegration& preintegration,
            const Eigen::Vector3d& gravity_w,
            std::optional<double> z_fixed)
      : pre_(preintegration), g_w_(gravity_w), z_fixed_(z_fixed) {
    const ImuPreintegration::Matrix9d cov =
        0.5 * (pre_.covariance() + pre_.covariance().transpose()) +
        1e-12 * ImuPreintegration::Matrix9d::Identity();
    const ImuPreintegration::Matrix9d info = cov.inverse();
    sqrt_info_ = Eigen::LLT<ImuPreintegration::Matrix9d>(info).matrixU();
    set_num_residuals(9);
    *mutable_parameter_block_sizes() = {kPoseSize, kTiltSize, 3, 3, 3, kPoseSize, kTiltSize, 3};
    if (!z_fixed_) {
      mutable_parameter_block_sizes()->push_back(1);
      mutable_parameter_block_sizes()->push_back(1);
    }
  }

  // Owned by the caller; CHECK-fails for an empty preintegration (dt = 0) or a
  // non-finite gravity.
  static ceres::CostFunction* Create(const ImuPreintegration& preintegration,
                                     const Eigen::Vector3d& gravity_w,
                                     std::optional<double> z_fixed) {
    CHECK(preintegration.dt_s() > 0.0) << "ImuFactor: empty preintegration";
    CHECK(gravity_w.allFinite()) << "ImuFactor: gravity not finite";
    return new ImuFactor(preintegration, gravity_w, z_fixed);
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

 private:
  using Vec3 = Eigen::Vector3d;
  using Mat3 = Eigen::Matrix3d;
  using Jacobian9x3 = Eigen::Matrix<double, 9, 3>;

  // What the Jacobians read of one evaluation (the names of the file comment).
  struct Terms {
    Mat3 R_i, R_j, E;
    Vec3 a_v, a_p, phi, r_R;
    double roll_i, roll_j;
  };
  // Writes each requested block's whitened Jacobian (row-major, 9 x block size).
  void WriteJacobians(const Terms& t, double** jacobians) const;

  // dtheta per (yaw, roll, pitch) of R = RotationFromYawTilt(yaw, roll, pitch).
  static Mat3 AngleRates(const Mat3& R, double roll) {
    Mat3 m;
    m.col(0) = R.row(2).transpose();  // R^T e_z
    m.col(1) = Vec3::UnitX();
    m.col(2) = Vec3(0.0, std::cos(roll), -std::sin(roll));
    return m;
  }

  ImuPreintegration pre_;
  Vec3 g_w_;
  std::optional<double> z_fixed_;
  ImuPreintegration::Matrix9d sqrt_info_;
};

inline bool ImuFactor::Evaluate(double const* const* parameters,
                                double* residuals,
                                double** jacobians) const {
  const double *pose_i = parameters[0], *tilt_i = parameters[1], *pose_j = parameters[5],
               *tilt_j = parameters[6];
  const double z_i = z_fixed_ ? *z_fixed_ : parameters[8][0];
  const double z_j = z_fixed_ ? *z_fixed_ : parameters[9][0];
  Terms t;
  t.roll_i = tilt_i[0];
  t.roll_j = tilt_j[0];
  t.R_i = RotationFromYawTilt(pose_i[2], tilt_i[0], tilt_i[1]);
  t.R_j = RotationFromYawTilt(pose_j[2], tilt_j[0], tilt_j[1]);
  const Vec3 v_i = Eigen::Map<const Vec3>(parameters[2]);
  const Vec3 v_j = Eigen::Map<const Vec3>(parameters[7]);
  const Vec3 dbg = Eigen::Map<const Vec3>(parameters[3]) - pre_.gyro_bias();
  const Vec3 dba = Eigen::Map<const Vec3>(parameters[4]) - pre_.acc_bias();

  t.phi = pre_.J_R_g() * dbg;
  t.E = (pre_.dR() * ExpSO3(t.phi)).transpose() * t.R_i.transpose() * t.R_j;
  t.r_R = LogSO3(t.E);
  const double T = pre_.dt_s();
  t.a_v = v_j - v_i - g_w_ * T;
  t.a_p =
      Vec3(pose_j[0] - pose_i[0], pose_j[1] - pose_i[1], z_j - z_i) - v_i * T - 0.5 * g_w_ * T * T;
  Eigen::Matrix<double, 9, 1> r;
  r << t.r_R, t.R_i.transpose() * t.a_v - (pre_.dv() + pre_.J_v_g() * dbg + pre_.J_v_a() * dba),
      t.R_i.transpose() * t.a_p - (pre_.dp() + pre_.J_p_g() * dbg + pre_.J_p_a() * dba);
  Eigen::Map<Eigen::Matrix<double, 9, 1>> out(residuals);
  out = sqrt_info_ * r;
  if (jacobians != nullptr) WriteJacobians(t, jacobians);
  return true;
}

inline void ImuFactor::WriteJacobians(const Terms& t, double** jacobians) const {
  const Mat3 Jr_inv = InverseRightJacobianSO3(t.r_R);
  const Mat3 Rt = t.R_i.transpose();
  Jacobian9x3 d_theta_i = Jacobian9x3::Zero(), d_theta_j = Jacobian9x3::Zero();
  d_theta_i.block<3, 3>(0, 0) = -Jr_inv * t.R_j.transpose() * t.R_i;
  d_theta_i.block<3, 3>(3, 0) = Skew(Rt * t.a_v);
  d_theta_i.block<3, 3>(6, 0) = Skew(Rt * t.a_p);
  d_theta_j.block<3, 3>(0, 0) = Jr_inv;
  const Jacobian9x3 by_angles_i = d_theta_i * AngleRates(t.R_i, t.roll_i);
  const Jacobian9x3 by_angles_j = d_theta_j * AngleRates(t.R_j, t.roll_j);

  // The raw Jacobian of block b, whitened into jacobians[b].
  const auto write = [&](int b, const auto& raw) {
    if (jacobians[b] == nullptr) return;
    constexpr int kCols = std::decay_t<decltype(raw)>::ColsAtCompileTime;
    constexpr int kOrder = kCols == 1 ? Eigen::ColMajor : Eigen::RowMajor;
    Eigen::Map<Eigen::Matrix<double, 9, kCols, kOrder>> whitened(jacobians[b]);
    whitened = sqrt_info_ * raw;
  };
  Jacobian9x3 J = Jacobian9x3::Zero();
  J.block<3, 2>(6, 0) = -Rt.leftCols<2>();
  J.col(2) = by_angles_i.col(0);
  write(0, J);
  write(1, Eigen::Matrix<double, 9, 2>(by_angles_i.rightCols<2>()));
  J.setZero();
  J.block<3, 3>(3, 0) = -Rt;
  J.block<3, 3>(6, 0) = -Rt * pre_.dt_s();
  write(2, J);
  J.setZero();
  J.block<3, 3>(0, 0) = -Jr_inv * t.E.transpose() * RightJacobianSO3(t.phi) * pre_.J_R_g();
  J.block<3, 3>(3, 0) = -pre_.J_v_g();
  J.block<3, 3>(6, 0) = -pre_.J_p_g();
  write(3, J);
  J.setZero();
  J.block<3, 3>(3, 0) = -pre_.J_v_a();
  J.block<3, 3>(6, 0) = -pre_.J_p_a();
  write(4, J);
  J.setZero();
  J.block<3, 2>(6, 0) = Rt.leftCols<2>();
  J.col(2) = by_angles_j.col(0);
  write(5, J);
  write(6, Eigen::Matrix<double, 9, 2>(by_angles_j.rightCols<2>()));
  J.setZero();
  J.block<3, 3>(3, 0) = Rt;
  write(7, J);
  if (!z_fixed_) {
    Eigen::Matrix<double, 9, 1> dz = Eigen::Matrix<double, 9, 1>::Zero();
    dz.segment<3>(6) = -Rt.col(2);
    write(8, dz);
    dz.segment<3>(6) = Rt.col(2);
    write(9, dz);
  }
}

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
