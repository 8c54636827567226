#include "factors/imu_factor.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "factors/imu_preintegration.hpp"
#include "testing/jacobian_check.hpp"

namespace rovar::factors {
namespace {

using rovar::testing::CheckJacobians;
using rovar::testing::CheckPartialEvaluation;

// A smooth 3-D motion with analytic derivatives: position, velocity, acceleration and a
// body rotation R(t) = Rz(yaw(t)) Ry(pitch(t)) Rx(roll(t)) with small, varying tilt.
struct Motion {
  Eigen::Vector3d p(double t) const { return {2.0 * std::sin(t), std::cos(0.7 * t), 0.3 * t * t}; }
  Eigen::Vector3d v(double t) const {
    return {2.0 * std::cos(t), -0.7 * std::sin(0.7 * t), 0.6 * t};
  }
  Eigen::Vector3d a(double t) const { return {-2.0 * std::sin(t), -0.49 * std::cos(0.7 * t), 0.6}; }
  Eigen::Vector3d ypr(double t) const {  // yaw, roll, pitch
    return {0.8 * t + 0.3, 0.2 * std::sin(1.3 * t), 0.15 * std::cos(0.9 * t)};
  }
  Eigen::Matrix3d R(double t) const {
    const Eigen::Vector3d e = ypr(t);
    return RotationFromYawTilt(e[0], e[1], e[2]);
  }
  // Body rate from the rotation's derivative (central difference of R^T R').
  Eigen::Vector3d omega(double t) const {
    const double h = 1e-6;
    const Eigen::Matrix3d W = R(t).transpose() * (R(t + h) - R(t - h)) / (2.0 * h);
    return {W(2, 1), W(0, 2), W(1, 0)};
  }
};

constexpr double kG = 9.81;
const Eigen::Vector3d kGravity(0.0, 0.0, -kG);

// Ideal samples of `motion` over [t0, t1] at `rate_hz` (midpoint values, so that the held
// sample integrates to second order), biases added.
ImuPreintegration Preintegrate(const Motion& motion,
                               double t0,
                               double t1,
                               double rate_hz,
                               const Eigen::Vector3d& bg_true,
                               const Eigen::Vector3d& ba_true,
                               const Eigen::Vector3d& bg0,
                               const Eigen::Vector3d& ba0) {
  ImuPreintegration pre(ImuNoise{}, bg0, ba0);
  const int n = static_cast<int>(std::lround((t1 - t0) * rate_hz));
  const double dt = (t1 - t0) / n;
  const Eigen::Vector3d g(0.0, 0.0, -kG);
  for (int k = 0; k < n; ++k) {
    const double t = t0 + (k + 0.5) * dt;
    const Eigen::Vector3d acc = motion.R(t).transpose() * (motion.a(t) - g) + ba_true;
    pre.Integrate(acc, motion.omega(t) + bg_true, dt);
  }
  return pre;
}

TEST(ImuPreintegrationTest, PredictsTheTrueMotion) {
  const Motion m;
  const double t0 = 0.4, t1 = 1.4;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const ImuPreintegration pre = Preintegrate(m, t0, t1, 2000.0, zero, zero, zero, zero);
  const Eigen::Vector3d g(0.0, 0.0, -kG);
  const double T = t1 - t0;
  EXPECT_NEAR(pre.dt_s(), T, 1e-12);
  const Eigen::Matrix3d R_j = m.R(t0) * pre.dR();
  EXPECT_LT((R_j - m.R(t1)).norm(), 1e-4);
  EXPECT_LT((m.v(t0) + g * T + m.R(t0) * pre.dv() - m.v(t1)).norm(), 1e-3);
  EXPECT_LT((m.p(t0) + m.v(t0) * T + 0.5 * g * T * T + m.R(t0) * pre.dp() - m.p(t1)).norm(), 1e-3);
}

TEST(ImuPreintegrationTest, BiasJacobiansMatchReintegration) {
  const Motion m;
  const Eigen::Vector3d b0_g(0.01, -0.02, 0.005), b0_a(0.1, -0.05, 0.2);
  const Eigen::Vector3d d_g(2e-3, -1e-3, 3e-3), d_a(2e-2, 1e-2, -3e-2);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const ImuPreintegration at_b0 = Preintegrate(m, 0.0, 0.5, 400.0, zero, zero, b0_g, b0_a);
  const ImuPreintegration at_b1 =
      Preintegrate(m, 0.0, 0.5, 400.0, zero, zero, b0_g + d_g, b0_a + d_a);
  const Eigen::Matrix3d dR_first = at_b0.dR() * ExpSO3(at_b0.J_R_g() * d_g);
  const Eigen::Vector3d dv_first = at_b0.dv() + at_b0.J_v_g() * d_g + at_b0.J_v_a() * d_a;
  const Eigen::Vector3d dp_first = at_b0.dp() + at_b0.J_p_g() * d_g + at_b0.J_p_a() * d_a;
  // First order: the error is O(|d|^2), far below the change itself.
  const double change_v = (at_b1.dv() - at_b0.dv()).norm();
  const double change_p = (at_b1.dp() - at_b0.dp()).norm();
  ASSERT_GT(change_v, 1e-3);
  EXPECT_LT((dR_first - at_b1.dR()).norm(), 1e-5);
  EXPECT_LT((dv_first - at_b1.dv()).norm(), 1e-3 * change_v);
  EXPECT_LT((dp_first - at_b1.dp()).norm(), 1e-3 * change_p);
}

TEST(ImuPreintegrationTest, CovarianceOfARandomWalkInFreeFall) {
  // No rotation, no specific force (free fall): the errors are uncoupled random walks,
  // var(phi) = s_g^2 T, var(v) = s_a^2 T, var(p) = s_a^2 T^3 / 3 (to O(dt)).
  ImuNoise noise;
  ImuPreintegration pre(noise, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const int n = 1000;
  const double T = 2.0, dt = T / n;
  for (int k = 0; k < n; ++k) pre.Integrate(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), dt);
  const auto& C = pre.covariance();
  const double sg2 = noise.gyro_noise_density * noise.gyro_noise_density;
  const double sa2 = noise.acc_noise_density * noise.acc_noise_density;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(C(k, k), sg2 * T, 1e-9 * sg2);
    EXPECT_NEAR(C(3 + k, 3 + k), sa2 * T, 1e-9 * sa2);
    EXPECT_NEAR(C(6 + k, 6 + k), sa2 * T * T * T / 3.0, 1e-2 * sa2 * T * T * T / 3.0);
    EXPECT_NEAR(C(3 + k, 6 + k), sa2 * T * T / 2.0, 1e-2 * sa2 * T * T / 2.0);
  }
  EXPECT_NEAR(C(0, 3), 0.0, 1e-15);
}

TEST(ImuRotationTest, YawTiltRoundTrip) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> yaw(-3.0, 3.0), tilt(-1.2, 1.2);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d e(yaw(rng), tilt(rng), tilt(rng));
    const Eigen::Matrix3d R = RotationFromYawTilt(e[0], e[1], e[2]);
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_LT((YawTiltFromRotation(R) - e).norm(), 1e-9) << i;
  }
}

// The states of Motion at time t, as blocks.
struct NodeStates {
  std::array<double, 3> pose, v, bg, ba;
  std::array<double, 2> tilt;
  double z;
};

NodeStates StatesAt(const Motion& m,
                    double t,
                    const Eigen::Vector3d& bg,
                    const Eigen::Vector3d& ba) {
  const Eigen::Vector3d p = m.p(t), v = m.v(t), e = m.ypr(t);
  return {{p.x(), p.y(), e[0]},     {v.x(), v.y(), v.z()}, {bg.x(), bg.y(), bg.z()},
          {ba.x(), ba.y(), ba.z()}, {e[1], e[2]},          p.z()};
}

std::vector<const double*> Blocks(const NodeStates& i, const NodeStates& j, bool with_z) {
  std::vector<const double*> b = {i.pose.data(), i.tilt.data(), i.v.data(),    i.bg.data(),
                                  i.ba.data(),   j.pose.data(), j.tilt.data(), j.v.data()};
  if (with_z) {
    b.push_back(&i.z);
    b.push_back(&j.z);
  }
  return b;
}

Eigen::Matrix<double, 9, 1> Residual(const ceres::CostFunction& cost,
                                     const std::vector<const double*>& blocks) {
  Eigen::Matrix<double, 9, 1> r;
  EXPECT_TRUE(cost.Evaluate(blocks.data(), r.data(), nullptr));
  return r;
}

TEST(ImuFactorTest, ZeroAtTheTrueStatesWithBiasesCorrected) {
  const Motion m;
  const Eigen::Vector3d bg(0.01, -0.02, 0.015), ba(0.1, 0.2, -0.1);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  // Preintegrated at a zero bias; the states hold the true biases (small: first order).
  const ImuPreintegration pre = Preintegrate(m, 1.0, 1.2, 2000.0, bg, ba, zero, zero);
  const NodeStates i = StatesAt(m, 1.0, bg, ba), j = StatesAt(m, 1.2, bg, ba);
  std::unique_ptr<ceres::CostFunction> with_z(ImuFactor::Create(pre, kGravity, std::nullopt));
  const Eigen::Matrix<double, 9, 1> r = Residual(*with_z, Blocks(i, j, true));
  // Whitened: an error of one sigma is 1; the discretisation leaves far less.
  EXPECT_LT(r.norm(), 0.05) << r.transpose();
  // And a wrong bias state is seen.
  NodeStates wrong = i;
  wrong.ba[0] += 0.5;
  EXPECT_GT(Residual(*with_z, Blocks(wrong, j, true)).norm(), 10.0 * r.norm());
}

TEST(ImuFactorTest, HandComputedValueAtRest) {
  // One sample at rest (a = (0, 0, g), w = 0) for 0.1 s: dv = (0, 0, g) 0.1; a node that
  // moves at 1 m/s in x at j has r_v = (1, 0, 0) before whitening.
  ImuPreintegration pre(ImuNoise{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  pre.Integrate(Eigen::Vector3d(0.0, 0.0, kG), Eigen::Vector3d::Zero(), 0.1);
  NodeStates i{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0}, 1.0};
  NodeStates j = i;
  j.v = {1.0, 0.0, 0.0};
  std::unique_ptr<ceres::CostFunction> cost(ImuFactor::Create(pre, kGravity, 1.0));
  const Eigen::Matrix<double, 9, 1> r = Residual(*cost, Blocks(i, j, false));
  Eigen::Matrix<double, 9, 1> raw = Eigen::Matrix<double, 9, 1>::Zero();
  raw[3] = 1.0;
  const ImuPreintegration::Matrix9d cov =
      pre.covariance() + 1e-12 * ImuPreintegration::Matrix9d::Identity();
  // |r|^2 = raw^T Sigma^-1 raw, whatever the square root.
  EXPECT_NEAR(r.squaredNorm(), raw.dot(cov.inverse() * raw), 1e-6 * r.squaredNorm());
}

TEST(ImuFactorTest, JacobiansAtRandomStatesBothForms) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0), yaw(-kPi, kPi), tilt(-0.6, 0.6);
  const Motion m;
  const ImuPreintegration pre =
      Preintegrate(m, 0.0, 0.15, 200.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                   Eigen::Vector3d(0.01, 0.0, -0.01), Eigen::Vector3d(0.05, 0.0, 0.1));
  std::unique_ptr<ceres::CostFunction> fixed(ImuFactor::Create(pre, kGravity, 1.2));
  std::unique_ptr<ceres::CostFunction> free(ImuFactor::Create(pre, kGravity, std::nullopt));
  rovar::testing::JacobianCheckOptions options;
  options.relative_precision = 1e-6;
  for (int k = 0; k < 6; ++k) {
    const auto node = [&]() {
      NodeStates s{{3 * u(rng), 3 * u(rng), yaw(rng)},
                   {u(rng), u(rng), 0.2 * u(rng)},
                   {0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng)},
                   {0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)},
                   {tilt(rng), tilt(rng)},
                   1.0 + 0.5 * u(rng)};
      return s;
    };
    // j near i, as consecutive nodes are (the rotation error well inside (-pi, pi),
    // where Log is smooth).
    const NodeStates i = node();
    NodeStates j = node();
    j.pose[2] = i.pose[2] + 0.3 * u(rng);
    j.tilt = {i.tilt[0] + 0.1 * u(rng), i.tilt[1] + 0.1 * u(rng)};
    EXPECT_TRUE(CheckJacobians(*fixed, Blocks(i, j, false), options)) << "state " << k;
    EXPECT_TRUE(CheckJacobians(*free, Blocks(i, j, true), options)) << "state " << k;
  }
  // Edge cases: the rotation error near 0 (the true states) and yaw across +-pi.
  const NodeStates i = StatesAt(m, 0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  NodeStates j = StatesAt(m, 0.15, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(CheckJacobians(*free, Blocks(i, j, true), options)) << "true states";
  NodeStates wrapped_i = i, wrapped_j = j;
  wrapped_i.pose[2] = kPi - 0.01;
  wrapped_j.pose[2] = -kPi + 0.01;
  EXPECT_TRUE(CheckJacobians(*free, Blocks(wrapped_i, wrapped_j, true), options)) << "wrap";
  EXPECT_TRUE(CheckPartialEvaluation(*free, Blocks(i, j, true)));
  EXPECT_TRUE(CheckPartialEvaluation(*fixed, Blocks(i, j, false)));
}

TEST(ImuBiasWalkFactorTest, ValueAndJacobians) {
  std::unique_ptr<ceres::CostFunction> cost(ImuBiasWalkFactor::Create(0.25, 0.01));
  const std::array<double, 3> b0 = {0.1, 0.2, 0.3}, b1 = {0.1, 0.25, 0.2};
  const double* blocks[] = {b0.data(), b1.data()};
  Eigen::Vector3d r;
  ASSERT_TRUE(cost->Evaluate(blocks, r.data(), nullptr));
  // 1 / (0.01 * sqrt(0.25)) = 200.
  EXPECT_NEAR(r[0], 0.0, 1e-12);
  EXPECT_NEAR(r[1], 200.0 * 0.05, 1e-9);
  EXPECT_NEAR(r[2], 200.0 * -0.1, 1e-9);
  EXPECT_TRUE(CheckJacobians(*cost, {b0.data(), b1.data()}));
  EXPECT_TRUE(CheckPartialEvaluation(*cost, {b0.data(), b1.data()}));
}

}  // namespace
}  // namespace rovar::factors
