// The Jacobian helpers of tests/testing/jacobian_check.hpp must be able to fail.
#include "testing/jacobian_check.hpp"

#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace rovar::testing {
namespace {

// r = (x0 * x1, sin(x2)) with d r0 / d x1 optionally off by `error`; optionally a
// different residual when no Jacobian is asked for.
class Probe : public ceres::SizedCostFunction<2, 2, 1> {
 public:
  Probe(double error, bool lie_without_jacobians) : error_(error), lie_(lie_without_jacobians) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    r[0] = p[0][0] * p[0][1];
    r[1] = std::sin(p[1][0]);
    if (jac == nullptr) {
      if (lie_) r[1] += 1e-3;
      return true;
    }
    if (jac[0] != nullptr) {
      jac[0][0] = p[0][1];
      jac[0][1] = p[0][0] + error_;
      jac[0][2] = 0.0;
      jac[0][3] = 0.0;
    }
    if (jac[1] != nullptr) {
      jac[1][0] = 0.0;
      jac[1][1] = std::cos(p[1][0]);
    }
    return true;
  }

 private:
  double error_;
  bool lie_;
};

TEST(JacobianCheckTest, PassesOnCorrectJacobians) {
  const Probe probe(0.0, false);
  const double a[2] = {1.5, -0.7}, b = 0.3;
  EXPECT_TRUE(CheckJacobians(probe, {a, &b}));
  EXPECT_TRUE(CheckPartialEvaluation(probe, {a, &b}));
}

TEST(JacobianCheckTest, FailsAndPrintsBothJacobiansOnAWrongOne) {
  const Probe probe(1e-4, false);
  const double a[2] = {1.5, -0.7}, b = 0.3;
  const ::testing::AssertionResult result = CheckJacobians(probe, {a, &b});
  EXPECT_FALSE(result);
  const std::string message = result.message();
  EXPECT_NE(message.find("Jacobian (cost function)"), std::string::npos) << message;
  EXPECT_NE(message.find("Jacobian (numeric)"), std::string::npos) << message;
  EXPECT_NE(message.find("1.5001"), std::string::npos) << message;  // the wrong entry
  // Wrong number of blocks.
  EXPECT_FALSE(CheckJacobians(probe, {a}));
}

// r = 20 x + 2e-15 y, reporting d r / d y = 2.5e-15: wrong by 25% of an entry that is 0
// up to rounding next to one of 20. GradientChecker alone rejects it; the row scale passes.
class Rounding : public ceres::SizedCostFunction<1, 2> {
 public:
  explicit Rounding(double d_r_d_y) : d_r_d_y_(d_r_d_y) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    r[0] = 20.0 * p[0][0] + 2e-15 * p[0][1];
    if (jac != nullptr && jac[0] != nullptr) {
      jac[0][0] = 20.0;
      jac[0][1] = d_r_d_y_;
    }
    return true;
  }

 private:
  double d_r_d_y_;
};

TEST(JacobianCheckTest, ToleratesRoundingLevelEntriesOnly) {
  const double x[2] = {0.5, 1.5};
  EXPECT_TRUE(CheckJacobians(Rounding(2.5e-15), {x}));
  EXPECT_FALSE(CheckJacobians(Rounding(1e-4), {x}));  // a real error
}

TEST(JacobianCheckTest, PartialEvaluationCatchesADifferentResidual) {
  const Probe probe(0.0, true);
  const double a[2] = {1.5, -0.7}, b = 0.3;
  EXPECT_FALSE(CheckPartialEvaluation(probe, {a, &b}));
}

}  // namespace
}  // namespace rovar::testing
