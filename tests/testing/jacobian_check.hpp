#pragma once
// Jacobian checks for Ceres cost functions (STYLE.md section 6).
//
// CheckJacobians runs ceres::GradientChecker (Ridders numeric differentiation) at one
// state and returns a gtest AssertionResult (the entry test is in JacobianCheckOptions):
// on failure its message holds the cost function's Jacobians, the numeric ones and
// GradientChecker's log, so
//   EXPECT_TRUE(CheckJacobians(*cost, {pose_i, pose_j})) << "state " << k;
// fails the test and prints both. [[nodiscard]]: a dropped result is a warning.
//
// CheckPartialEvaluation evaluates with all Jacobians, with none (jacobians == nullptr)
// and with each block's Jacobian left out in turn (jacobians[i] == nullptr): the
// residuals and the Jacobians that are asked for must not change.

#include <ceres/cost_function.h>
#include <ceres/manifold.h>
#include <ceres/numeric_diff_options.h>
#include <gtest/gtest.h>

#include <vector>

namespace rovar::testing {

struct JacobianCheckOptions {
  // Largest accepted error of a Jacobian entry relative to
  //   max(|user|, |numeric|, row_scale_fraction * largest |entry| of its residual row),
  // the row over all blocks, so entries that are 0 up to rounding pass. GradientChecker's
  // own verdict (each entry relative to itself) is tried first; a pass there passes.
  double relative_precision = 1e-7;
  double row_scale_fraction = 1e-3;
  // Ridders' first step, relative to each parameter; make it smaller near kinks (a tag
  // next to an anchor) so the first steps do not straddle them.
  double ridders_relative_initial_step_size = 1e-2;
  // Per-block manifolds as in the problem; nullptr or empty: all Euclidean.
  const std::vector<const ceres::Manifold*>* manifolds = nullptr;
};

[[nodiscard]] ::testing::AssertionResult CheckJacobians(
    const ceres::CostFunction& cost,
    const std::vector<const double*>& parameters,
    const JacobianCheckOptions& options = {});

[[nodiscard]] ::testing::AssertionResult CheckPartialEvaluation(
    const ceres::CostFunction& cost, const std::vector<const double*>& parameters);

}  // namespace rovar::testing
