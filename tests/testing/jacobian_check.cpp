#include "testing/jacobian_check.hpp"

#include <ceres/gradient_checker.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

namespace rovar::testing {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

const Eigen::IOFormat kFormat(Eigen::FullPrecision, 0, ", ", "\n", "    [", "]");

// a == b up to rounding (the double and the Jet evaluation may round differently).
bool Same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  return ((a - b).array().abs() <= 1e-12 * (1.0 + b.array().abs())).all();
}

// Evaluates cost at parameters; want[i] says whether block i's Jacobian is asked for
// (nullptr otherwise); want empty: no Jacobians at all (jacobians may then be nullptr).
bool Evaluate(const ceres::CostFunction& cost,
              const std::vector<const double*>& parameters,
              const std::vector<bool>& want,
              Eigen::VectorXd* residuals,
              std::vector<RowMajor>* jacobians) {
  const int m = cost.num_residuals();
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  residuals->setConstant(m, 0.0);
  std::vector<RowMajor> unused;
  if (jacobians == nullptr) jacobians = &unused;
  jacobians->assign(sizes.size(), RowMajor());
  std::vector<double*> ptrs(sizes.size(), nullptr);
  for (size_t i = 0; i < want.size(); ++i) {
    if (!want[i]) continue;
    (*jacobians)[i].setConstant(m, sizes[i], 0.0);
    ptrs[i] = (*jacobians)[i].data();
  }
  return cost.Evaluate(parameters.data(), residuals->data(), want.empty() ? nullptr : ptrs.data());
}

}  // namespace

::testing::AssertionResult CheckJacobians(const ceres::CostFunction& cost,
                                          const std::vector<const double*>& parameters,
                                          const JacobianCheckOptions& options) {
  const size_t blocks = cost.parameter_block_sizes().size();
  if (parameters.size() != blocks) {
    return ::testing::AssertionFailure()
           << "CheckJacobians: " << parameters.size() << " parameter blocks given, the cost "
           << "function has " << blocks;
  }
  ceres::NumericDiffOptions numeric;
  numeric.ridders_relative_initial_step_size = options.ridders_relative_initial_step_size;
  const std::vector<const ceres::Manifold*>* manifolds =
      options.manifolds != nullptr && !options.manifolds->empty() ? options.manifolds : nullptr;
  const ceres::GradientChecker checker(&cost, manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  if (checker.Probe(parameters.data(), options.relative_precision, &results)) {
    return ::testing::AssertionSuccess();
  }
  // GradientChecker judges every entry on its own relative error, so an entry that is 0 up
  // to rounding (2e-15 against 3e-15) fails it. Failed evaluations fail; the Jacobians are
  // then judged again with each entry's error relative to its residual row's scale.
  std::string verdict;
  if (!results.return_value) {
    verdict = "the evaluation failed";
  } else if (results.local_jacobians.size() != blocks ||
             results.local_numeric_jacobians.size() != blocks) {
    verdict = "GradientChecker returned no Jacobians";
  } else if (Eigen::VectorXd r;
             !Evaluate(cost, parameters, {}, &r, nullptr) || !Same(r, results.residuals)) {
    verdict = "the residuals with and without Jacobians differ";
  } else {
    const int rows = cost.num_residuals();
    double worst = 0.0;
    for (int i = 0; i < rows; ++i) {
      double row_scale = 0.0;
      for (size_t k = 0; k < blocks; ++k) {
        row_scale = std::max({row_scale, results.local_jacobians[k].row(i).cwiseAbs().maxCoeff(),
                              results.local_numeric_jacobians[k].row(i).cwiseAbs().maxCoeff()});
      }
      for (size_t k = 0; k < blocks; ++k) {
        const Eigen::MatrixXd& user = results.local_jacobians[k];
        const Eigen::MatrixXd& numeric = results.local_numeric_jacobians[k];
        for (int j = 0; j < user.cols(); ++j) {
          const double error = std::abs(user(i, j) - numeric(i, j));
          const double scale = std::max({std::abs(user(i, j)), std::abs(numeric(i, j)),
                                         row_scale * options.row_scale_fraction});
          if (!std::isfinite(error)) {
            worst = std::numeric_limits<double>::infinity();
          } else if (error > 0.0) {
            worst = std::max(worst, error / scale);
          }
        }
      }
    }
    if (worst <= options.relative_precision) return ::testing::AssertionSuccess();
    std::ostringstream text;
    text << "worst entry error relative to its row " << worst;
    verdict = text.str();
  }
  std::ostringstream out;
  out << "Jacobian check failed: " << verdict << " (relative precision "
      << options.relative_precision << ")\n";
  out << "residuals:\n" << results.residuals.transpose().format(kFormat) << "\n";
  for (size_t i = 0; i < results.local_jacobians.size(); ++i) {
    out << "block " << i << " Jacobian (cost function):\n"
        << results.local_jacobians[i].format(kFormat) << "\n";
    if (i < results.local_numeric_jacobians.size()) {
      out << "block " << i << " Jacobian (numeric):\n"
          << results.local_numeric_jacobians[i].format(kFormat) << "\n";
    }
  }
  out << results.error_log;
  return ::testing::AssertionFailure() << out.str();
}

::testing::AssertionResult CheckPartialEvaluation(const ceres::CostFunction& cost,
                                                  const std::vector<const double*>& parameters) {
  const size_t blocks = cost.parameter_block_sizes().size();
  if (parameters.size() != blocks) {
    return ::testing::AssertionFailure() << "CheckPartialEvaluation: wrong number of blocks";
  }
  Eigen::VectorXd r_full;
  std::vector<RowMajor> j_full;
  if (!Evaluate(cost, parameters, std::vector<bool>(blocks, true), &r_full, &j_full)) {
    return ::testing::AssertionFailure() << "evaluation with all Jacobians returned false";
  }
  if (!r_full.allFinite()) return ::testing::AssertionFailure() << "non-finite residual";
  Eigen::VectorXd r;
  std::vector<RowMajor> j;
  if (!Evaluate(cost, parameters, {}, &r, &j)) {
    return ::testing::AssertionFailure() << "evaluation with jacobians == nullptr returned false";
  }
  if (!Same(r, r_full)) {
    return ::testing::AssertionFailure() << "residuals without Jacobians differ:\n"
                                         << r.transpose().format(kFormat) << "\nvs\n"
                                         << r_full.transpose().format(kFormat);
  }
  for (size_t skip = 0; skip < blocks; ++skip) {
    std::vector<bool> want(blocks, true);
    want[skip] = false;
    if (!Evaluate(cost, parameters, want, &r, &j)) {
      return ::testing::AssertionFailure()
             << "evaluation with jacobians[" << skip << "] == nullptr returned false";
    }
    if (!Same(r, r_full)) {
      return ::testing::AssertionFailure()
             << "residuals with jacobians[" << skip << "] == nullptr differ";
    }
    for (size_t i = 0; i < blocks; ++i) {
      if (i == skip) continue;
      if (!Same(j[i], j_full[i])) {
        return ::testing::AssertionFailure()
               << "block " << i << " Jacobian with jacobians[" << skip << "] == nullptr:\n"
               << j[i].format(kFormat) << "\nvs all Jacobians:\n"
               << j_full[i].format(kFormat);
      }
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace rovar::testing
