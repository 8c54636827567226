#pragma once
// The linearised prior left by marginalisation (a Schur complement), over a list of
// parameter blocks x = (x_1, ..., x_n) kept in the window:
//
//   r = r0 + J * (x (-) x0)                              (J.rows() residuals)
//   (x (-) x0)_k = NormalizeAngle(x_k - x0_k)  for the entries flagged is_angle
//                = x_k - x0_k                  otherwise
//
// x0 is the linearisation point, concatenated over the blocks in block order (so are
// is_angle and J's columns). Blocks: whatever the window keeps, e.g. poses [3: x, y, yaw]
// (m, rad) and range biases [1: m]; units are the blocks'. Analytic Jacobians: d r /
// d x_i = J's columns of block i (the wrap has derivative 1). No manifold.
//
// FromInformation turns the Gauss-Newton quadratic the Schur complement leaves,
//   0.5 dx^T H dx + b^T dx,
// into this form, 0.5 |r0 + J dx|^2 = 0.5 dx^T H dx + b^T dx + const, with J^T J = H and
// J^T r0 = b, by the symmetric eigen-decomposition H = V L V^T keeping the eigenvalues
// L > eigen_threshold * max(L) (VINS-Mono, Basalt):  J = sqrt(L) V^T,  r0 = L^-1/2 V^T b.
// A rank-deficient H (an unobservable gauge) thus gives fewer rows than columns.

#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "factors/pose2.hpp"

namespace rovar::factors {

class MarginalPrior : public ceres::CostFunction {
 public:
  // CHECK-fails unless: block sizes > 0, x0 and is_angle of their total size, J of that
  // many columns and r0.size() > 0 rows, everything finite.
  MarginalPrior(std::vector<int> block_sizes,
                Eigen::VectorXd x0,
                std::vector<bool> is_angle,
                Eigen::MatrixXd J,
                Eigen::VectorXd r0)
      : block_sizes_(std::move(block_sizes)),
        x0_(std::move(x0)),
        is_angle_(std::move(is_angle)),
        J_(std::move(J)),
        r0_(std::move(r0)) {
    CHECK(!block_sizes_.empty()) << "MarginalPrior: no parameter blocks";
    int total = 0;
    offsets_.reserve(block_sizes_.size());
    for (int size : block_sizes_) {
      CHECK_GT(size, 0) << "MarginalPrior: block sizes must be > 0";
      offsets_.push_back(total);
      total += size;
    }
    CHECK_EQ(x0_.size(), total) << "MarginalPrior: x0 size";
    CHECK_EQ(static_cast<int>(is_angle_.size()), total) << "MarginalPrior: is_angle size";
    CHECK_EQ(J_.cols(), total) << "MarginalPrior: J columns";
    CHECK_GT(r0_.size(), 0) << "MarginalPrior: no residuals";
    CHECK_EQ(J_.rows(), r0_.size()) << "MarginalPrior: J rows vs r0 size";
    CHECK(x0_.allFinite() && J_.allFinite() && r0_.allFinite()) << "MarginalPrior: not finite";
    set_num_residuals(static_cast<int>(r0_.size()));
    for (int size : block_sizes_) mutable_parameter_block_sizes()->push_back(size);
  }

  // The prior of the quadratic 0.5 dx^T H dx + b^T dx (file comment); H symmetric
  // (symmetrised here), b of its size. Returns nullptr when H keeps no eigenvalue (H ~ 0,
  // nothing to constrain: add no prior). CHECK-fails on inconsistent sizes.
  static std::unique_ptr<MarginalPrior> FromInformation(std::vector<int> block_sizes,
                                                        Eigen::VectorXd x0,
                                                        std::vector<bool> is_angle,
                                                        const Eigen::MatrixXd& H,
                                                        const Eigen::VectorXd& b,
                                                        double eigen_threshold = 1e-10) {
    CHECK_EQ(H.rows(), H.cols()) << "MarginalPrior::FromInformation: H not square";
    CHECK_EQ(H.rows(), b.size()) << "MarginalPrior::FromInformation: b size";
    CHECK(H.allFinite() && b.allFinite()) << "MarginalPrior::FromInformation: not finite";
    CHECK(eigen_threshold >= 0.0) << "MarginalPrior::FromInformation: eigen_threshold < 0";
    const Eigen::MatrixXd H_sym = 0.5 * (H + H.transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H_sym);
    CHECK(eig.info() == Eigen::Success) << "MarginalPrior::FromInformation: eigen failed";
    const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
    if (lambda.size() == 0) return nullptr;
    const double lambda_max = lambda.maxCoeff();
    if (!(lambda_max > 0.0)) return nullptr;
    const double cut = eigen_threshold * lambda_max;
    std::vector<int> keep;
    for (int k = 0; k < lambda.size(); ++k) {
      if (lambda(k) > cut && lambda(k) > 0.0) keep.push_back(k);
    }
    const int rank = static_cast<int>(keep.size());
    Eigen::MatrixXd J(rank, H.cols());
    Eigen::VectorXd r0(rank);
    for (int row = 0; row < rank; ++row) {
      const int k = keep[row];
      const double sqrt_l = std::sqrt(lambda(k));
      const auto v = eig.eigenvectors().col(k);
      J.row(row) = sqrt_l * v.transpose();
      r0(row) = v.dot(b) / sqrt_l;
    }
    return std::make_unique<MarginalPrior>(std::move(block_sizes), std::move(x0),
                                           std::move(is_angle), std::move(J), std::move(r0));
  }

  // A prior on one block: r = (x (-) x0) / sigma, entry by entry (sigma > 0, finite).
  static std::unique_ptr<MarginalPrior> Diagonal(const Eigen::VectorXd& x0,
                                                 const Eigen::VectorXd& sigma,
                                                 std::vector<bool> is_angle) {
    CHECK_EQ(x0.size(), sigma.size()) << "MarginalPrior::Diagonal: sigma size";
    CHECK((sigma.array() > 0.0).all() && sigma.allFinite()) << "MarginalPrior::Diagonal: sigma";
    const int n = static_cast<int>(x0.size());
    return std::make_unique<MarginalPrior>(std::vector<int>{n}, x0, std::move(is_angle),
                                           Eigen::MatrixXd(sigma.cwiseInverse().asDiagonal()),
                                           Eigen::VectorXd::Zero(n));
  }

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override {
    const int n = static_cast<int>(x0_.size());
    Eigen::VectorXd dx(n);
    for (size_t i = 0; i < block_sizes_.size(); ++i) {
      for (int k = 0; k < block_sizes_[i]; ++k) {
        const int idx = offsets_[i] + k;
        const double d = parameters[i][k] - x0_(idx);
        dx(idx) = is_angle_[idx] ? NormalizeAngle(d) : d;
      }
    }
    Eigen::Map<Eigen::VectorXd> r(residuals, r0_.size());
    r = r0_ + J_ * dx;
    if (jacobians == nullptr) return true;
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    for (size_t i = 0; i < block_sizes_.size(); ++i) {
      if (jacobians[i] == nullptr) continue;
      Eigen::Map<RowMajor> jac(jacobians[i], J_.rows(), block_sizes_[i]);
      jac = J_.middleCols(offsets_[i], block_sizes_[i]);
    }
    return true;
  }

  const std::vector<int>& block_sizes() const { return block_sizes_; }
  const Eigen::VectorXd& x0() const { return x0_; }
  const std::vector<bool>& is_angle() const { return is_angle_; }
  const Eigen::MatrixXd& J() const { return J_; }
  const Eigen::VectorXd& r0() const { return r0_; }
  // The quadratic back: H = J^T J, b = J^T r0 (equal to FromInformation's inputs up to
  // the dropped eigen-directions).
  Eigen::MatrixXd H() const { return J_.transpose() * J_; }
  Eigen::VectorXd b() const { return J_.transpose() * r0_; }

 private:
  std::vector<int> block_sizes_;
  std::vector<int> offsets_;  // first column of each block in x0 / J
  Eigen::VectorXd x0_;
  std::vector<bool> is_angle_;
  Eigen::MatrixXd J_;
  Eigen::VectorXd r0_;
};

}  // namespace rovar::factors
