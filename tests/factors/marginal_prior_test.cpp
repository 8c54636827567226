#include "factors/marginal_prior.hpp"

#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "testing/jacobian_check.hpp"

namespace rovar::factors {
namespace {

using rovar::testing::CheckJacobians;
using rovar::testing::CheckPartialEvaluation;

Eigen::MatrixXd RandomMatrix(int rows, int cols, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = u(rng);
  }
  return m;
}

Eigen::VectorXd Evaluate(const MarginalPrior& prior, const std::vector<const double*>& params) {
  Eigen::VectorXd r(prior.num_residuals());
  EXPECT_TRUE(prior.Evaluate(params.data(), r.data(), nullptr));
  return r;
}

// Two poses and a bias: blocks {3, 3, 1}, yaws at entries 2 and 5.
const std::vector<int> kSizes = {3, 3, 1};
const std::vector<bool> kAngles = {false, false, true, false, false, true, false};

TEST(MarginalPriorTest, ResidualIsR0AtTheLinearisationPoint) {
  std::mt19937 rng(42);
  Eigen::VectorXd x0(7);
  x0 << 1.0, 2.0, 3.0, -1.0, 0.5, -3.0, 0.2;
  const Eigen::MatrixXd J = RandomMatrix(5, 7, rng);
  const Eigen::VectorXd r0 = RandomMatrix(5, 1, rng);
  const MarginalPrior prior(kSizes, x0, kAngles, J, r0);
  EXPECT_EQ(prior.num_residuals(), 5);
  EXPECT_EQ(prior.parameter_block_sizes(), (std::vector<int32_t>{3, 3, 1}));
  EXPECT_TRUE(Evaluate(prior, {&x0[0], &x0[3], &x0[6]}).isApprox(r0, 1e-15));
  const MarginalPrior zero(kSizes, x0, kAngles, J, Eigen::VectorXd::Zero(5));
  EXPECT_LT(Evaluate(zero, {&x0[0], &x0[3], &x0[6]}).norm(), 1e-15);
  // Turning a yaw by 2 pi changes nothing.
  Eigen::VectorXd x = x0;
  x[2] += 2.0 * kPi;
  x[5] -= 4.0 * kPi;
  EXPECT_LT(Evaluate(zero, {&x[0], &x[3], &x[6]}).norm(), 1e-12);
}

TEST(MarginalPriorTest, HandComputedValue) {
  // x0 = (1, 2, 3.1), x = (1.5, 2, -3.1): dx = (0.5, 0, -6.2 + 2 pi), yaw wrapped.
  Eigen::VectorXd x0(3);
  x0 << 1.0, 2.0, 3.1;
  Eigen::MatrixXd J(2, 3);
  J << 1.0, 2.0, 3.0, 0.0, -1.0, 10.0;
  Eigen::VectorXd r0(2);
  r0 << 0.25, -0.5;
  const MarginalPrior prior({3}, x0, {false, false, true}, J, r0);
  const double x[3] = {1.5, 2.0, -3.1};
  const double wrapped = -6.2 + 2.0 * kPi;  // 0.0831853...
  const Eigen::VectorXd r = Evaluate(prior, {x});
  EXPECT_NEAR(r[0], 0.25 + 0.5 + 3.0 * wrapped, 1e-12);
  EXPECT_NEAR(r[1], -0.5 + 10.0 * wrapped, 1e-12);
  // Without the angle flag, the raw -6.2 enters.
  const MarginalPrior plain({3}, x0, {false, false, false}, J, r0);
  EXPECT_NEAR(Evaluate(plain, {x})[1], -0.5 - 62.0, 1e-12);
}

TEST(MarginalPriorTest, JacobiansAtRandomStatesAndAcrossTheSeam) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int i = 0; i < 6; ++i) {
    Eigen::VectorXd x0(7), x(7);
    for (int k = 0; k < 7; ++k) {
      x0[k] = u(rng);
      x[k] = x0[k] + 0.3 * u(rng);
    }
    const MarginalPrior prior(kSizes, x0, kAngles, RandomMatrix(7, 7, rng),
                              RandomMatrix(7, 1, rng));
    EXPECT_TRUE(CheckJacobians(prior, {&x[0], &x[3], &x[6]})) << "state " << i;
  }
  // The yaw linearised at +pi - 1e-9 and evaluated at -pi + 1e-9 (a 2e-9 turn), and at
  // the linearisation point itself.
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(7), x = Eigen::VectorXd::Zero(7);
  x0[2] = kPi - 1e-9;
  x[2] = -kPi + 1e-9;
  x0[5] = -kPi;
  x[5] = kPi;
  const MarginalPrior prior(kSizes, x0, kAngles, RandomMatrix(4, 7, rng), RandomMatrix(4, 1, rng));
  EXPECT_TRUE(CheckJacobians(prior, {&x[0], &x[3], &x[6]}));
  EXPECT_TRUE(CheckJacobians(prior, {&x0[0], &x0[3], &x0[6]}));
}

TEST(MarginalPriorTest, EvaluatesWithoutAndWithSomeJacobians) {
  std::mt19937 rng(42);
  const Eigen::VectorXd x0 = RandomMatrix(7, 1, rng);
  const MarginalPrior prior(kSizes, x0, kAngles, RandomMatrix(3, 7, rng), RandomMatrix(3, 1, rng));
  const Eigen::VectorXd x = RandomMatrix(7, 1, rng);
  EXPECT_TRUE(CheckPartialEvaluation(prior, {&x[0], &x[3], &x[6]}));
  // The Jacobian of block 1 is J's columns 3..5, row-major.
  double j1[3 * 3];
  double* jacs[] = {nullptr, j1, nullptr};
  const double* params[] = {&x[0], &x[3], &x[6]};
  double r[3];
  ASSERT_TRUE(prior.Evaluate(params, r, jacs));
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) EXPECT_EQ(j1[row * 3 + col], prior.J()(row, 3 + col));
  }
}

TEST(MarginalPriorTest, FromInformationReproducesHAndB) {
  std::mt19937 rng(42);
  for (int i = 0; i < 5; ++i) {
    const Eigen::MatrixXd A = RandomMatrix(10, 7, rng);
    const Eigen::MatrixXd H = A.transpose() * A + 0.1 * Eigen::MatrixXd::Identity(7, 7);
    const Eigen::VectorXd b = RandomMatrix(7, 1, rng);
    const Eigen::VectorXd x0 = RandomMatrix(7, 1, rng);
    const std::unique_ptr<MarginalPrior> prior =
        MarginalPrior::FromInformation(kSizes, x0, kAngles, H, b);
    ASSERT_NE(prior, nullptr);
    EXPECT_EQ(prior->num_residuals(), 7);
    EXPECT_LT((prior->J().transpose() * prior->J() - H).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((prior->J().transpose() * prior->r0() - b).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((prior->H() - H).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((prior->b() - b).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(prior->x0(), x0);
    EXPECT_EQ(prior->block_sizes(), kSizes);
    EXPECT_EQ(prior->is_angle(), kAngles);
    // The cost is the quadratic up to a constant: 0.5 |r|^2 - 0.5 |r0|^2 = 0.5 dx'H dx + b'dx.
    const Eigen::VectorXd dx = 0.1 * RandomMatrix(7, 1, rng);
    const Eigen::VectorXd x = x0 + dx;
    const Eigen::VectorXd r = Evaluate(*prior, {&x[0], &x[3], &x[6]});
    EXPECT_NEAR(0.5 * r.squaredNorm() - 0.5 * prior->r0().squaredNorm(),
                0.5 * dx.dot(H * dx) + b.dot(dx), 1e-9);
  }
}

TEST(MarginalPriorTest, FromInformationHandlesARankDeficientH) {
  std::mt19937 rng(42);
  // Rank 4 of 7 (e.g. an unobservable gauge), b in H's range, plus rounding noise.
  const Eigen::MatrixXd A = RandomMatrix(4, 7, rng);
  Eigen::MatrixXd H = A.transpose() * A;
  H(0, 1) += 1e-15;  // slightly asymmetric, as a Schur complement comes out
  const Eigen::VectorXd b = A.transpose() * RandomMatrix(4, 1, rng);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(7);
  const std::unique_ptr<MarginalPrior> prior =
      MarginalPrior::FromInformation(kSizes, x0, kAngles, H, b);
  ASSERT_NE(prior, nullptr);
  EXPECT_EQ(prior->num_residuals(), 4);
  EXPECT_EQ(prior->J().cols(), 7);
  EXPECT_LT((prior->J().transpose() * prior->J() - H).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((prior->J().transpose() * prior->r0() - b).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_TRUE(prior->r0().allFinite() && prior->J().allFinite());
  const Eigen::VectorXd x = RandomMatrix(7, 1, rng);
  EXPECT_TRUE(CheckJacobians(*prior, {&x[0], &x[3], &x[6]}));
  // A higher threshold drops more directions; H = 0 leaves nothing (no prior).
  Eigen::MatrixXd scaled = Eigen::MatrixXd::Zero(7, 7);
  scaled(0, 0) = 1.0;
  scaled(1, 1) = 1e-6;
  EXPECT_EQ(MarginalPrior::FromInformation(kSizes, x0, kAngles, scaled, Eigen::VectorXd::Zero(7))
                ->num_residuals(),
            2);
  EXPECT_EQ(
      MarginalPrior::FromInformation(kSizes, x0, kAngles, scaled, Eigen::VectorXd::Zero(7), 1e-3)
          ->num_residuals(),
      1);
  EXPECT_EQ(MarginalPrior::FromInformation(kSizes, x0, kAngles, Eigen::MatrixXd::Zero(7, 7),
                                           Eigen::VectorXd::Zero(7)),
            nullptr);
}

TEST(MarginalPriorTest, SolvingThePriorAloneGivesTheGaussNewtonStep) {
  // minimise 0.5 dx'H dx + b'dx: dx* = -H^-1 b, so the solver lands on x0 - H^-1 b.
  std::mt19937 rng(42);
  const Eigen::MatrixXd A = RandomMatrix(9, 7, rng);
  const Eigen::MatrixXd H = A.transpose() * A + Eigen::MatrixXd::Identity(7, 7);
  const Eigen::VectorXd b = 0.3 * RandomMatrix(7, 1, rng);
  Eigen::VectorXd x0(7);
  x0 << 1.0, 2.0, 0.5, -1.0, 0.0, 2.5, 0.3;
  std::unique_ptr<MarginalPrior> prior = MarginalPrior::FromInformation(kSizes, x0, kAngles, H, b);
  ASSERT_NE(prior, nullptr);
  Eigen::VectorXd x = x0;
  ceres::Problem problem;
  problem.AddResidualBlock(prior.release(), nullptr, &x[0], &x[3], &x[6]);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ASSERT_NE(summary.termination_type, ceres::FAILURE) << summary.BriefReport();
  const Eigen::VectorXd expected = x0 - H.ldlt().solve(b);
  EXPECT_LT((x - expected).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(MarginalPriorTest, ConstructorChecksTheSizes) {
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(7);
  EXPECT_DEATH(
      MarginalPrior(kSizes, x0, kAngles, Eigen::MatrixXd::Zero(2, 6), Eigen::VectorXd::Zero(2)),
      "J columns");
  EXPECT_DEATH(
      MarginalPrior(kSizes, x0, {true}, Eigen::MatrixXd::Zero(2, 7), Eigen::VectorXd::Zero(2)),
      "is_angle");
  EXPECT_DEATH(
      MarginalPrior(kSizes, x0, kAngles, Eigen::MatrixXd::Zero(2, 7), Eigen::VectorXd::Zero(3)),
      "J rows");
}

}  // namespace
}  // namespace rovar::factors
