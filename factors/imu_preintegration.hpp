#pragma once
// IMU preintegration on SO(3) (Forster, Carlone, Dellaert, Scaramuzza, "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", IEEE T-RO 2017, Sec. V-VI;
// equation numbers below are the paper's).
//
// The IMU body frame b: gyro w_m = w + b_g + n_g, accelerometer a_m = R_w_b^T (a_w - g_w)
// + b_a + n_a, g_w = (0, 0, -g) (world z up). Between node times t_i < t_j the samples
// are held piecewise constant (sample k over [t_k, t_k+1)), and with the bias
// linearisation point (b_g0, b_a0), per step of length dt (eq. 35-38):
//
//   dR_k+1 = dR_k Exp((w_k - b_g0) dt)
//   dv_k+1 = dv_k + dR_k (a_k - b_a0) dt
//   dp_k+1 = dp_k + dv_k dt + 1/2 dR_k (a_k - b_a0) dt^2
//
// so that, for the true states, R_j = R_i dR, v_j = v_i + g_w T + R_i dv and
// p_j = p_i + v_i T + 1/2 g_w T^2 + R_i dp (T = t_j - t_i). The 9x9 covariance of the
// errors (dphi, dv, dp) propagates with A, B of eq. 62-63:
//
//   A = [ dR_k,k+1^T          0    0 ]    B_g = [ Jr_k dt ]    B_a = [ 0            ]
//       [ -dR_k [a]x dt       I    0 ]          [ 0       ]          [ dR_k dt      ]
//       [ -1/2 dR_k [a]x dt^2 I dt I ]          [ 0       ]          [ 1/2 dR_k dt^2]
//   Sigma_k+1 = A Sigma_k A^T + B_g (s_g^2 / dt) B_g^T + B_a (s_a^2 / dt) B_a^T
//
// (s_g, s_a: the noise densities; a = a_k - b_a0; Jr_k = Jr((w_k - b_g0) dt), the right
// Jacobian of SO(3)). The first-order bias Jacobians (Appendix B, eq. 69-71) let a factor
// correct the preintegrated values for a bias b = b0 + db without integrating again:
//
//   dR(b) = dR Exp(J_R_g db_g),  dv(b) = dv + J_v_g db_g + J_v_a db_a,
//   dp(b) = dp + J_p_g db_g + J_p_a db_a, with per step
//   J_p_a += J_v_a dt - 1/2 dR_k dt^2,  J_p_g += J_v_g dt - 1/2 dR_k [a]x J_R_g dt^2,
//   J_v_a -= dR_k dt,  J_v_g -= dR_k [a]x J_R_g dt,  J_R_g = dR_k,k+1^T J_R_g - Jr_k dt.
//
// Units: s, m, rad; densities per sqrt(Hz). No allocation after construction.

#include <glog/logging.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

namespace rovar::factors {

// MEMS noise of one IMU (continuous-time densities). The defaults are a consumer MEMS
// unit (InvenSense ICM-20948 datasheet: gyro 0.015 deg/s/sqrt(Hz), accelerometer
// 230 ug/sqrt(Hz)) with the densities inflated 10x for vibration, quantisation and
// handling (the usual practice of VINS-Mono and OpenVINS for real, unmodelled motion),
// and bias random walks in the range the same systems use for such units.
struct ImuNoise {
  double gyro_noise_density = 2.6e-3;  // rad/s/sqrt(Hz)
  double acc_noise_density = 2.3e-2;   // m/s^2/sqrt(Hz)
  double gyro_bias_walk = 1e-4;        // rad/s^2/sqrt(Hz)
  double acc_bias_walk = 1e-3;         // m/s^3/sqrt(Hz)

  // Every field finite and > 0.
  bool IsValid(std::string* error) const {
    const double all[] = {gyro_noise_density, acc_noise_density, gyro_bias_walk, acc_bias_walk};
    for (double v : all) {
      if (!(std::isfinite(v) && v > 0.0)) {
        if (error != nullptr) *error = "ImuNoise: every field must be finite and > 0";
        return false;
      }
    }
    return true;
  }
};

// [v]x, the cross-product matrix.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Exp: so(3) -> SO(3).
inline Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + Skew(phi);
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

// Jr(phi) = I - (1 - cos|phi|) / |phi|^2 [phi]x + (|phi| - sin|phi|) / |phi|^3 [phi]x^2.
inline Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d K = Skew(phi);
  if (angle < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * K + K * K / 6.0;
  const double a2 = angle * angle;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(angle)) / a2 * K +
         (angle - std::sin(angle)) / (a2 * angle) * K * K;
}

// Log: SO(3) -> so(3), the angle in [0, pi] (through the unit quaternion, accurate near 0).
inline Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return 2.0 * std::atan2(s, q.w()) / s * q.vec();
}

// Jr^-1(phi) = I + 1/2 [phi]x + (1 / |phi|^2 - (1 + cos|phi|) / (2 |phi| sin|phi|)) [phi]x^2.
inline Eigen::Matrix3d InverseRightJacobianSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d K = Skew(phi);
  if (angle < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * K + K * K / 12.0;
  const double c =
      1.0 / (angle * angle) - (1.0 + std::cos(angle)) / (2.0 * angle * std::sin(angle));
  return Eigen::Matrix3d::Identity() + 0.5 * K + c * K * K;
}

class ImuPreintegration {
 public:
  using Matrix9d = Eigen::Matrix<double, 9, 9>;

  ImuPreintegration(const ImuNoise& noise,
                    const Eigen::Vector3d& gyro_bias,
                    const Eigen::Vector3d& acc_bias)
      : noise_(noise), b_g0_(gyro_bias), b_a0_(acc_bias) {
    std::string error;
    CHECK(noise.IsValid(&error)) << error;
    CHECK(gyro_bias.allFinite() && acc_bias.allFinite()) << "ImuPreintegration: bias not finite";
  }

  // Integrates one sample held for dt_s (> 0, finite); a non-finite sample is a CHECK.
  void Integrate(const Eigen::Vector3d& acc, const Eigen::Vector3d& gyro, double dt_s) {
    CHECK(std::isfinite(dt_s) && dt_s > 0.0) << "ImuPreintegration: dt must be > 0";
    CHECK(acc.allFinite() && gyro.allFinite()) << "ImuPreintegration: sample not finite";
    const Eigen::Vector3d a = acc - b_a0_;
    const Eigen::Vector3d phi = (gyro - b_g0_) * dt_s;
    const Eigen::Matrix3d dR_step = ExpSO3(phi);
    const Eigen::Matrix3d Jr = RightJacobianSO3(phi);
    const Eigen::Matrix3d dR_a = dR_ * Skew(a);
    const double dt2 = dt_s * dt_s;

    Matrix9d A = Matrix9d::Identity();
    A.block<3, 3>(0, 0) = dR_step.transpose();
    A.block<3, 3>(3, 0) = -dR_a * dt_s;
    A.block<3, 3>(6, 0) = -0.5 * dR_a * dt2;
    A.block<3, 3>(6, 3) = Eigen::Matrix3d::Identity() * dt_s;
    Eigen::Matrix<double, 9, 3> Bg = Eigen::Matrix<double, 9, 3>::Zero();
    Eigen::Matrix<double, 9, 3> Ba = Eigen::Matrix<double, 9, 3>::Zero();
    Bg.block<3, 3>(0, 0) = Jr * dt_s;
    Ba.block<3, 3>(3, 0) = dR_ * dt_s;
    Ba.block<3, 3>(6, 0) = 0.5 * dR_ * dt2;
    const double var_g = noise_.gyro_noise_density * noise_.gyro_noise_density / dt_s;
    const double var_a = noise_.acc_noise_density * noise_.acc_noise_density / dt_s;
    cov_ = A * cov_ * A.transpose() + var_g * Bg * Bg.transpose() + var_a * Ba * Ba.transpose();

    // Bias Jacobians, then the values; each update reads the previous step's terms.
    J_p_a_ += J_v_a_ * dt_s - 0.5 * dR_ * dt2;
    J_p_g_ += J_v_g_ * dt_s - 0.5 * dR_a * J_R_g_ * dt2;
    J_v_a_ -= dR_ * dt_s;
    J_v_g_ -= dR_a * J_R_g_ * dt_s;
    J_R_g_ = dR_step.transpose() * J_R_g_ - Jr * dt_s;

    dp_ += dv_ * dt_s + 0.5 * dR_ * a * dt2;
    dv_ += dR_ * a * dt_s;
    dR_ = dR_ * dR_step;
    // Keep dR orthonormal over long intervals.
    dR_ = Eigen::Quaterniond(dR_).normalized().toRotationMatrix();
    dt_s_ += dt_s;
  }

  double dt_s() const { return dt_s_; }
  const Eigen::Matrix3d& dR() const { return dR_; }
  const Eigen::Vector3d& dv() const { return dv_; }
  const Eigen::Vector3d& dp() const { return dp_; }
  // Covariance of (dphi, dv, dp).
  const Matrix9d& covariance() const { return cov_; }
  const Eigen::Matrix3d& J_R_g() const { return J_R_g_; }
  const Eigen::Matrix3d& J_v_g() const { return J_v_g_; }
  const Eigen::Matrix3d& J_v_a() const { return J_v_a_; }
  const Eigen::Matrix3d& J_p_g() const { return J_p_g_; }
  const Eigen::Matrix3d& J_p_a() const { return J_p_a_; }
  const Eigen::Vector3d& gyro_bias() const { return b_g0_; }
  const Eigen::Vector3d& acc_bias() const { return b_a0_; }

 private:
  ImuNoise noise_;
  Eigen::Vector3d b_g0_, b_a0_;
  double dt_s_ = 0.0;
  Eigen::Matrix3d dR_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d dv_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dp_ = Eigen::Vector3d::Zero();
  Matrix9d cov_ = Matrix9d::Zero();
  Eigen::Matrix3d J_R_g_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_v_g_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_v_a_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_p_g_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_p_a_ = Eigen::Matrix3d::Zero();
};

}  // namespace rovar::factors
