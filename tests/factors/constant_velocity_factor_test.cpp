#include "factors/constant_velocity_factor.hpp"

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

Eigen::Vector2d Residual(const ceres::CostFunction& cost,
                         const Pose& p0,
                         const Pose& p1,
                         const Pose& p2) {
  const double* params[] = {p0.data(), p1.data(), p2.data()};
  Eigen::Vector2d r;
  EXPECT_TRUE(cost.Evaluate(params, r.data(), nullptr));
  return r;
}

TEST(ConstantVelocityFactorTest, ZeroOnAConstantVelocityTrack) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> xy(-10.0, 10.0), v(-2.0, 2.0), dt(0.01, 0.5),
      yaw(-kPi, kPi);
  for (int i = 0; i < 10; ++i) {
    ConstantVelocityPrior prior;
    prior.dt1_s = dt(rng);
    prior.dt2_s = dt(rng);  // unequal intervals
    const double x = xy(rng), y = xy(rng), vx = v(rng), vy = v(rng);
    const Pose p0 = {x, y, yaw(rng)};
    const Pose p1 = {x + vx * prior.dt1_s, y + vy * prior.dt1_s, yaw(rng)};
    const Pose p2 = {p1[0] + vx * prior.dt2_s, p1[1] + vy * prior.dt2_s, yaw(rng)};
    std::unique_ptr<ceres::CostFunction> cost(ConstantVelocityFactor::Create(prior));
    EXPECT_LT(Residual(*cost, p0, p1, p2).norm(), 1e-9) << i;
  }
}

TEST(ConstantVelocityFactorTest, HandComputedValue) {
  // v1 = (1, 0) / 1, v2 = (2, 1) / 2 = (1, 0.5): v2 - v1 = (0, 0.5);
  // r = 2 * (0, 0.5) / (0.5 sqrt(1.5)).
  ConstantVelocityPrior prior;
  prior.dt1_s = 1.0;
  prior.dt2_s = 2.0;
  prior.sigma_acc_mps2 = 0.5;
  prior.weight = 2.0;
  std::unique_ptr<ceres::CostFunction> cost(ConstantVelocityFactor::Create(prior));
  const Eigen::Vector2d r = Residual(*cost, {0.0, 0.0, 0.0}, {1.0, 0.0, 1.0}, {3.0, 1.0, 2.0});
  EXPECT_NEAR(r.x(), 0.0, 1e-12);
  EXPECT_NEAR(r.y(), 2.0 * 0.5 / (0.5 * std::sqrt(1.5)), 1e-12);
}

TEST(ConstantVelocityFactorTest, JacobiansAtRandomStatesAndEdgeCases) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> xy(-10.0, 10.0), yaw(-kPi, kPi), dt(0.01, 0.5),
      sigma(0.1, 3.0);
  for (int i = 0; i < 8; ++i) {
    ConstantVelocityPrior prior;
    prior.dt1_s = dt(rng);
    prior.dt2_s = dt(rng);
    prior.sigma_acc_mps2 = sigma(rng);
    std::unique_ptr<ceres::CostFunction> cost(ConstantVelocityFactor::Create(prior));
    const Pose p0 = {xy(rng), xy(rng), yaw(rng)}, p1 = {xy(rng), xy(rng), yaw(rng)},
               p2 = {xy(rng), xy(rng), yaw(rng)};
    EXPECT_TRUE(CheckJacobians(*cost, {p0.data(), p1.data(), p2.data()})) << "state " << i;
  }
  // Standing still at yaw +-pi, and a tiny step with 1 ms intervals.
  ConstantVelocityPrior fast;
  fast.dt1_s = 1e-3;
  fast.dt2_s = 2e-3;
  std::unique_ptr<ceres::CostFunction> cost(ConstantVelocityFactor::Create(fast));
  const Pose still = {1.0, 1.0, kPi}, turned = {1.0, 1.0, -kPi + 1e-9},
             moved = {1.0 + 1e-9, 1.0, kPi - 1e-9};
  EXPECT_TRUE(CheckJacobians(*cost, {still.data(), turned.data(), moved.data()}));
}

TEST(ConstantVelocityFactorTest, EvaluatesWithoutAndWithSomeJacobians) {
  ConstantVelocityPrior prior;
  prior.dt1_s = 0.1;
  prior.dt2_s = 0.07;
  std::unique_ptr<ceres::CostFunction> cost(ConstantVelocityFactor::Create(prior));
  const Pose p0 = {0.0, 0.0, 0.0}, p1 = {0.1, 0.05, 0.2}, p2 = {0.3, 0.0, 0.1};
  EXPECT_TRUE(CheckPartialEvaluation(*cost, {p0.data(), p1.data(), p2.data()}));
}

TEST(ConstantVelocityFactorTest, CreateChecksTheIntervals) {
  ConstantVelocityPrior prior;
  prior.dt1_s = 0.1;
  prior.dt2_s = 0.0;
  EXPECT_DEATH(ConstantVelocityFactor::Create(prior), "dt2_s");
  prior.dt2_s = 0.1;
  prior.dt1_s = -0.1;
  EXPECT_DEATH(ConstantVelocityFactor::Create(prior), "dt1_s");
  prior.dt1_s = 0.1;
  prior.sigma_acc_mps2 = 0.0;
  EXPECT_DEATH(ConstantVelocityFactor::Create(prior), "sigma_acc");
}

}  // namespace
}  // namespace rovar::factors
