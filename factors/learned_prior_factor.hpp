#pragma once
// Absolute (x, y) position prior with a full 2x2 covariance (the learned fusion's output).
//
//   r = weight * S (p - mean),   S^T S = cov^-1,   p = (pose[0], pose[1])     (2 residuals)
//
// S = L^T from the Cholesky factorisation cov^-1 = L L^T (upper triangular, precomputed).
// Block: pose_w_b [3: x, y, yaw] (world frame, m, rad; yaw does not enter) -> <2, 3>.
// mean in metres (world), cov in m^2. weight (>= 0, default 1) scales the residual. No
// robust loss inside.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <string>

#include "factors/pose2.hpp"

namespace rovar::factors {

struct PositionPrior {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();     // world, m
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();  // m^2
  double weight = 1.0;                                // >= 0

  // Finite; cov symmetric (to 1e-9 relative) and positive definite; weight >= 0.
  bool IsValid(std::string* error) const {
    const char* problem = nullptr;
    if (!mean.allFinite() || !cov.allFinite() || !std::isfinite(weight)) {
      problem = "PositionPrior: every field must be finite";
    } else if (std::abs(cov(0, 1) - cov(1, 0)) > 1e-9 * cov.cwiseAbs().maxCoeff()) {
      problem = "PositionPrior: cov must be symmetric";
    } else if (!(cov(0, 0) > 0.0) || !(cov.determinant() > 0.0) ||
               cov.llt().info() != Eigen::Success) {
      problem = "PositionPrior: cov must be positive definite";
    } else if (!(weight >= 0.0)) {
      problem = "PositionPrior: weight must be >= 0";
    }
    if (problem != nullptr && error != nullptr) *error = problem;
    return problem == nullptr;
  }
};

class LearnedPriorFactor {
 public:
  // CHECK-fails on an invalid prior (so does the inverse's Cholesky).
  explicit LearnedPriorFactor(const PositionPrior& prior) : mean_(prior.mean) {
    std::string error;
    CHECK(prior.IsValid(&error)) << error;
    const Eigen::Matrix2d cov = 0.5 * (prior.cov + prior.cov.transpose());
    const Eigen::LLT<Eigen::Matrix2d> llt(cov.inverse());
    CHECK(llt.info() == Eigen::Success) << "LearnedPriorFactor: cov^-1 not positive definite";
    sqrt_information_ = prior.weight * Eigen::Matrix2d(llt.matrixU());
  }

  template <typename T>
  bool operator()(const T* pose_w_b, T* residual) const {
    const T e[2] = {pose_w_b[0] - mean_.x(), pose_w_b[1] - mean_.y()};
    const Eigen::Matrix2d& s = sqrt_information_;
    residual[0] = s(0, 0) * e[0] + s(0, 1) * e[1];
    residual[1] = s(1, 0) * e[0] + s(1, 1) * e[1];
    return true;
  }

  // weight * S (upper triangular; (weight S)^T (weight S) = weight^2 cov^-1).
  const Eigen::Matrix2d& sqrt_information() const { return sqrt_information_; }

  // Owned by the caller; CHECK-fails on an invalid prior.
  static ceres::CostFunction* Create(const PositionPrior& prior) {
    return new ceres::AutoDiffCostFunction<LearnedPriorFactor, 2, kPoseSize>(
        new LearnedPriorFactor(prior));
  }

 private:
  Eigen::Vector2d mean_;
  Eigen::Matrix2d sqrt_information_;  // weight * S
};

}  // namespace rovar::factors
