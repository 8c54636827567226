#include "factors/learned_prior_factor.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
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

Eigen::Vector2d Residual(const ceres::CostFunction& cost, const Pose& pose) {
  const double* params[] = {pose.data()};
  Eigen::Vector2d r;
  EXPECT_TRUE(cost.Evaluate(params, r.data(), nullptr));
  return r;
}

PositionPrior DrawPrior(std::mt19937& rng) {
  std::uniform_real_distribution<double> xy(-10.0, 10.0), a(-1.0, 1.0), w(0.2, 2.0);
  Eigen::Matrix2d m;
  m << a(rng), a(rng), a(rng), a(rng);
  PositionPrior prior;
  prior.mean = Eigen::Vector2d(xy(rng), xy(rng));
  prior.cov = m * m.transpose() + 0.05 * Eigen::Matrix2d::Identity();
  prior.weight = w(rng);
  return prior;
}

TEST(LearnedPriorFactorTest, ZeroAtTheMeanForAnyYaw) {
  std::mt19937 rng(42);
  for (int i = 0; i < 10; ++i) {
    const PositionPrior prior = DrawPrior(rng);
    std::unique_ptr<ceres::CostFunction> cost(LearnedPriorFactor::Create(prior));
    for (double yaw : {0.0, 2.0, -kPi + 1e-9}) {
      EXPECT_LT(Residual(*cost, {prior.mean.x(), prior.mean.y(), yaw}).norm(), 1e-12);
    }
  }
}

TEST(LearnedPriorFactorTest, HandComputedValue) {
  // cov = diag(4, 0.25): S = diag(1/2, 2); p - mean = (1, 1); weight 2: r = (1, 4).
  PositionPrior prior;
  prior.mean = Eigen::Vector2d(1.0, -2.0);
  prior.cov = Eigen::Vector2d(4.0, 0.25).asDiagonal();
  prior.weight = 2.0;
  std::unique_ptr<ceres::CostFunction> cost(LearnedPriorFactor::Create(prior));
  const Eigen::Vector2d r = Residual(*cost, {2.0, -1.0, 0.4});
  EXPECT_NEAR(r.x(), 1.0, 1e-12);
  EXPECT_NEAR(r.y(), 4.0, 1e-12);
}

TEST(LearnedPriorFactorTest, CorrelatedCovarianceGivesTheMahalanobisDistance) {
  // cov = [[2, 1], [1, 2]], cov^-1 = [[2, -1], [-1, 2]] / 3; e = (1, 0): e^T cov^-1 e = 2/3.
  PositionPrior prior;
  prior.cov << 2.0, 1.0, 1.0, 2.0;
  const LearnedPriorFactor factor(prior);
  const Eigen::Matrix2d s = factor.sqrt_information();
  EXPECT_NEAR(s(1, 0), 0.0, 1e-15);  // upper triangular
  EXPECT_TRUE((s.transpose() * s).isApprox(prior.cov.inverse(), 1e-12));
  std::unique_ptr<ceres::CostFunction> cost(LearnedPriorFactor::Create(prior));
  EXPECT_NEAR(Residual(*cost, {1.0, 0.0, 0.0}).squaredNorm(), 2.0 / 3.0, 1e-12);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> xy(-5.0, 5.0);
  for (int i = 0; i < 5; ++i) {
    const PositionPrior p = DrawPrior(rng);
    std::unique_ptr<ceres::CostFunction> c(LearnedPriorFactor::Create(p));
    const Pose pose = {xy(rng), xy(rng), 0.0};
    const Eigen::Vector2d e = Eigen::Vector2d(pose[0], pose[1]) - p.mean;
    EXPECT_NEAR(Residual(*c, pose).squaredNorm(), p.weight * p.weight * e.dot(p.cov.inverse() * e),
                1e-9);
  }
}

TEST(LearnedPriorFactorTest, JacobiansAtRandomStates) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> xy(-10.0, 10.0), yaw(-kPi, kPi);
  for (int i = 0; i < 8; ++i) {
    const PositionPrior prior = DrawPrior(rng);
    std::unique_ptr<ceres::CostFunction> cost(LearnedPriorFactor::Create(prior));
    const Pose pose = {xy(rng), xy(rng), yaw(rng)};
    EXPECT_TRUE(CheckJacobians(*cost, {pose.data()})) << "state " << i;
  }
  // Edge cases: at the mean, yaw near +-pi, a nearly singular covariance.
  PositionPrior thin;
  thin.cov << 1.0, 0.999, 0.999, 1.0;
  std::unique_ptr<ceres::CostFunction> cost(LearnedPriorFactor::Create(thin));
  for (const Pose& pose :
       {Pose{0.0, 0.0, kPi}, Pose{0.1, -0.2, -kPi + 1e-9}, Pose{3.0, 3.0, 9.0}}) {
    EXPECT_TRUE(CheckJacobians(*cost, {pose.data()})) << pose[2];
  }
}

TEST(LearnedPriorFactorTest, EvaluatesWithoutJacobians) {
  std::mt19937 rng(42);
  for (int i = 0; i < 5; ++i) {
    std::unique_ptr<ceres::CostFunction> cost(LearnedPriorFactor::Create(DrawPrior(rng)));
    const Pose pose = {1.0, 2.0, 3.0};
    EXPECT_TRUE(CheckPartialEvaluation(*cost, {pose.data()}));
  }
}

TEST(LearnedPriorFactorTest, IsValidRejectsBadPriors) {
  std::string error;
  EXPECT_TRUE(PositionPrior{}.IsValid(&error));
  PositionPrior p;
  p.cov << 1.0, 0.5, 0.4, 1.0;  // not symmetric
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("symmetric"), std::string::npos);
  p.cov << 1.0, 2.0, 2.0, 1.0;  // indefinite
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("positive definite"), std::string::npos);
  p.cov << 1.0, 1.0, 1.0, 1.0;  // singular
  EXPECT_FALSE(p.IsValid(&error));
  p.cov.setZero();
  EXPECT_FALSE(p.IsValid(&error));
  p = PositionPrior{};
  p.mean.x() = NAN;
  EXPECT_FALSE(p.IsValid(&error));
  p = PositionPrior{};
  p.weight = -1.0;
  EXPECT_FALSE(p.IsValid(nullptr));
  p = PositionPrior{};
  p.cov(1, 1) = -1.0;
  EXPECT_DEATH(LearnedPriorFactor::Create(p), "positive definite");
}

}  // namespace
}  // namespace rovar::factors
