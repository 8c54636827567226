#include "factors/vo_motion_factor.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>

#include "testing/jacobian_check.hpp"

namespace rovar::factors {
namespace {

using rovar::testing::CheckJacobians;
using rovar::testing::CheckPartialEvaluation;
using Pose = std::array<double, 3>;

Eigen::Vector3d Residual(const ceres::CostFunction& cost, const Pose& pose_i, const Pose& pose_j) {
  const double* params[] = {pose_i.data(), pose_j.data()};
  Eigen::Vector3d r;
  EXPECT_TRUE(cost.Evaluate(params, r.data(), nullptr));
  return r;
}

// The exact measurement of the motion pose_i -> pose_j.
VoMotionMeasurement TrueMotion(const Pose& pose_i, const Pose& pose_j) {
  const double c = std::cos(pose_i[2]), s = std::sin(pose_i[2]);
  const double dx_w = pose_j[0] - pose_i[0], dy_w = pose_j[1] - pose_i[1];
  VoMotionMeasurement z;
  z.dx = c * dx_w + s * dy_w;
  z.dy = -s * dx_w + c * dy_w;
  z.dyaw = NormalizeAngle(pose_j[2] - pose_i[2]);
  return z;
}

struct RandomCase {
  Pose pose_i, pose_j;
  VoMotionMeasurement z;
};

RandomCase Draw(std::mt19937& rng) {
  std::uniform_real_distribution<double> xy(-10.0, 10.0), yaw(-kPi, kPi), step(-1.0, 1.0),
      turn(-0.8, 0.8), noise(-0.1, 0.1), sigma(0.01, 0.2), w(0.2, 2.0);
  RandomCase c;
  c.pose_i = {xy(rng), xy(rng), yaw(rng)};
  c.pose_j = {c.pose_i[0] + step(rng), c.pose_i[1] + step(rng), c.pose_i[2] + turn(rng)};
  c.z = TrueMotion(c.pose_i, c.pose_j);
  c.z.dx += noise(rng);
  c.z.dy += noise(rng);
  c.z.dyaw += noise(rng);
  c.z.sigma_xy_m = sigma(rng);
  c.z.sigma_yaw_rad = sigma(rng);
  c.z.weight = w(rng);
  return c;
}

TEST(VoMotionFactorTest, ZeroAtTruth) {
  std::mt19937 rng(42);
  for (int i = 0; i < 10; ++i) {
    const RandomCase c = Draw(rng);
    VoMotionMeasurement z = TrueMotion(c.pose_i, c.pose_j);
    z.weight = c.z.weight;
    std::unique_ptr<ceres::CostFunction> cost(VoMotionFactor::Create(z));
    EXPECT_LT(Residual(*cost, c.pose_i, c.pose_j).norm(), 1e-12) << i;
  }
  // Across the +-pi seam: yaw pi - 0.05 -> -pi + 0.05 is a +0.1 turn.
  const Pose pose_i = {0.0, 0.0, kPi - 0.05}, pose_j = {-1.0, 0.0, -kPi + 0.05};
  const VoMotionMeasurement z = TrueMotion(pose_i, pose_j);
  EXPECT_NEAR(z.dyaw, 0.1, 1e-12);
  std::unique_ptr<ceres::CostFunction> cost(VoMotionFactor::Create(z));
  EXPECT_LT(Residual(*cost, pose_i, pose_j).norm(), 1e-12);
}

TEST(VoMotionFactorTest, HandComputedValue) {
  // Body at i faces +y; moving +2 in world y is +2 forward: R(-pi/2) (0, 2) = (2, 0).
  // r = 2 * [(2 - 1.5) / 0.25, (0 - 0.5) / 0.25, (0.1 - 0.05) / 0.01] = [4, -4, 10].
  VoMotionMeasurement z;
  z.dx = 1.5;
  z.dy = 0.5;
  z.dyaw = 0.05;
  z.sigma_xy_m = 0.25;
  z.sigma_yaw_rad = 0.01;
  z.weight = 2.0;
  std::unique_ptr<ceres::CostFunction> cost(VoMotionFactor::Create(z));
  const Eigen::Vector3d r = Residual(*cost, {1.0, 2.0, 0.5 * kPi}, {1.0, 4.0, 0.5 * kPi + 0.1});
  EXPECT_NEAR(r[0], 4.0, 1e-12);
  EXPECT_NEAR(r[1], -4.0, 1e-12);
  EXPECT_NEAR(r[2], 10.0, 1e-10);
  // The yaw residual is wrapped: a measured 0 turn against a true +0.1 turn over the seam
  // is +0.1 / 0.01 * 2 = 20, not ~ -2 pi / 0.01 * 2.
  z.dyaw = 0.0;
  std::unique_ptr<ceres::CostFunction> seam(VoMotionFactor::Create(z));
  const Eigen::Vector3d r_seam = Residual(*seam, {0.0, 0.0, kPi - 0.05}, {0.0, 0.0, -kPi + 0.05});
  EXPECT_NEAR(r_seam[2], 20.0, 1e-9);
}

TEST(VoMotionFactorTest, JacobiansAtRandomStates) {
  std::mt19937 rng(42);
  for (int i = 0; i < 8; ++i) {
    const RandomCase c = Draw(rng);
    std::unique_ptr<ceres::CostFunction> cost(VoMotionFactor::Create(c.z));
    EXPECT_TRUE(CheckJacobians(*cost, {c.pose_i.data(), c.pose_j.data()})) << "state " << i;
  }
}

TEST(VoMotionFactorTest, JacobiansAtEdgeCases) {
  VoMotionMeasurement z;
  z.dx = 0.3;
  z.dy = -0.1;
  z.dyaw = 0.05;
  std::unique_ptr<ceres::CostFunction> cost(VoMotionFactor::Create(z));
  const std::array<std::array<Pose, 2>, 6> cases = {{
      {{{1.0, 2.0, kPi - 1e-9}, {1.3, 2.1, -kPi + 1e-9}}},   // across the seam
      {{{1.0, 2.0, -kPi + 1e-9}, {1.3, 2.1, kPi - 1e-9}}},   // across it backwards
      {{{1.0, 2.0, kPi}, {1.3, 2.1, kPi}}},                  // on it
      {{{1.0, 2.0, 0.0}, {1.0 + 1e-9, 2.0 - 1e-9, 1e-10}}},  // tiny motion
      {{{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}}},                  // no motion at the origin
      {{{-3.0, 5.0, 7.0}, {-2.5, 5.5, 7.2}}},                // yaw outside (-pi, pi]
  }};
  for (size_t k = 0; k < cases.size(); ++k) {
    EXPECT_TRUE(CheckJacobians(*cost, {cases[k][0].data(), cases[k][1].data()})) << "case " << k;
  }
}

TEST(VoMotionFactorTest, EvaluatesWithoutAndWithSomeJacobians) {
  std::mt19937 rng(42);
  for (int i = 0; i < 5; ++i) {
    const RandomCase c = Draw(rng);
    std::unique_ptr<ceres::CostFunction> cost(VoMotionFactor::Create(c.z));
    EXPECT_TRUE(CheckPartialEvaluation(*cost, {c.pose_i.data(), c.pose_j.data()}));
  }
}

TEST(VoMotionFactorTest, IsValidRejectsBadMeasurements) {
  std::string error;
  EXPECT_TRUE(VoMotionFactor::IsValid(VoMotionMeasurement{}, &error));
  VoMotionMeasurement z;
  z.sigma_yaw_rad = 0.0;
  EXPECT_FALSE(VoMotionFactor::IsValid(z, &error));
  z = VoMotionMeasurement{};
  z.weight = -1.0;
  EXPECT_FALSE(VoMotionFactor::IsValid(z, &error));
  z = VoMotionMeasurement{};
  z.dx = std::nan("");
  EXPECT_FALSE(VoMotionFactor::IsValid(z, &error));
  EXPECT_DEATH(VoMotionFactor::Create(z), "finite");
}

vo::VoFeatures Features(double dx, double dy, double dyaw, int keypoints) {
  vo::VoFeatures f;
  f.valid = true;
  f.dx = dx;
  f.dy = dy;
  f.dyaw = dyaw;
  f.r_m = std::hypot(dx, dy);
  f.keypoints_min = keypoints;
  f.keypoints_mean = keypoints;
  return f;
}

TEST(VoMotionFromFeaturesTest, HandComputedSigmas) {
  // r = 0.5 m, dyaw = -0.2, M = 600: k = 1 + (300 / 600)^2 = 1.25.
  const VoNoiseModel model;
  const std::optional<VoMotionMeasurement> z =
      VoMotionFromFeatures(Features(0.3, 0.4, -0.2, 600), model, 0.7);
  ASSERT_TRUE(z.has_value());
  EXPECT_DOUBLE_EQ(z->dx, 0.3);
  EXPECT_DOUBLE_EQ(z->dy, 0.4);
  EXPECT_DOUBLE_EQ(z->dyaw, -0.2);
  EXPECT_DOUBLE_EQ(z->weight, 0.7);
  EXPECT_NEAR(z->sigma_xy_m, (0.01 + 0.05 * 0.5) * 1.25, 1e-15);
  EXPECT_NEAR(z->sigma_yaw_rad, (0.005 + 0.05 * 0.2 + 0.01 * 0.5) * 1.25, 1e-15);
  std::string error;
  EXPECT_TRUE(VoMotionFactor::IsValid(*z, &error)) << error;
}

TEST(VoMotionFromFeaturesTest, NoMeasurementAcrossAResetOrWithoutCoverage) {
  const VoNoiseModel model;
  vo::VoFeatures f = Features(0.3, 0.4, -0.2, 600);
  f.reset = true;
  EXPECT_FALSE(VoMotionFromFeatures(f, model).has_value());
  f = Features(0.3, 0.4, -0.2, 600);
  f.valid = false;
  EXPECT_FALSE(VoMotionFromFeatures(f, model).has_value());
  EXPECT_FALSE(VoMotionFromFeatures(vo::VoFeatures{}, model).has_value());
}

TEST(VoMotionFromFeaturesTest, FewerKeypointsInflateTheNoiseUpToTheCap) {
  const VoNoiseModel model;
  double last_xy = 0.0, last_yaw = 0.0;
  for (int m : {5000, 1000, 600, 300, 150}) {
    const auto z = VoMotionFromFeatures(Features(0.3, 0.0, 0.1, m), model);
    ASSERT_TRUE(z.has_value());
    EXPECT_GT(z->sigma_xy_m, last_xy) << m;
    EXPECT_GT(z->sigma_yaw_rad, last_yaw) << m;
    last_xy = z->sigma_xy_m;
    last_yaw = z->sigma_yaw_rad;
  }
  // M = 300 doubles the noise; M <= ~100 hits the cap of 10, M = 0 counts as 1.
  const double base_xy = 0.01 + 0.05 * 0.3;
  EXPECT_NEAR(VoMotionFromFeatures(Features(0.3, 0.0, 0.1, 300), model)->sigma_xy_m, 2.0 * base_xy,
              1e-15);
  for (int m : {100, 50, 1, 0}) {
    EXPECT_NEAR(VoMotionFromFeatures(Features(0.3, 0.0, 0.1, m), model)->sigma_xy_m, 10.0 * base_xy,
                1e-15)
        << m;
  }
  VoNoiseModel capped = model;
  capped.max_inflation = 3.0;
  EXPECT_NEAR(VoMotionFromFeatures(Features(0.3, 0.0, 0.1, 150), capped)->sigma_xy_m, 3.0 * base_xy,
              1e-15);
  EXPECT_DOUBLE_EQ(capped.Inflation(1000), 1.0 + 0.09);
  // Odometry that is not visual: no keypoint inflation at all.
  EXPECT_DOUBLE_EQ(capped.Inflation(VoSample::kNotVisual), 1.0);
  EXPECT_NEAR(
      VoMotionFromFeatures(Features(0.3, 0.0, 0.1, VoSample::kNotVisual), model)->sigma_xy_m,
      base_xy, 1e-15);
}

TEST(VoMotionFromFeaturesTest, NoiseModelIsValid) {
  std::string error;
  EXPECT_TRUE(VoNoiseModel{}.IsValid(&error));
  VoNoiseModel m;
  m.sigma_xy_min_m = 0.0;
  EXPECT_FALSE(m.IsValid(&error));
  m = VoNoiseModel{};
  m.max_inflation = 0.5;
  EXPECT_FALSE(m.IsValid(&error));
  m = VoNoiseModel{};
  m.ref_keypoints = -1.0;
  EXPECT_FALSE(m.IsValid(&error));
  m = VoNoiseModel{};
  m.sigma_yaw_per_m = std::nan("");
  EXPECT_FALSE(m.IsValid(&error));
  m = VoNoiseModel{};
  m.sigma_yaw_per_rad = -0.1;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_DEATH(VoMotionFromFeatures(Features(0.1, 0.0, 0.0, 500), m), "per-unit");
}

}  // namespace
}  // namespace rovar::factors
