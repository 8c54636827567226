#pragma once
// The Ceres adapter of the smoothers (src/graph internal): variables by StateKey with
// stable storage, factors with their types and keys, one persistent ceres::Problem
// (fast removal) for warm-started solves, marginalisation of a variable into a
// MarginalPrior by a Schur complement, and marginal covariances.
//
// Marginalisation of variable m: the factors touching m are linearised at the current
// estimate (a robust loss through its first-order weight sqrt(rho'), as IRLS does),
// giving H = J^T J and b = J^T r over [m, C] (C: the other variables they touch); the
// Schur complement H* = H_CC - H_Cm H_mm^+ H_mC, b* = b_C - H_Cm H_mm^+ b_m becomes one
// MarginalPrior on C (factors/marginal_prior.hpp), and m and its factors leave.

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "rovar/graph/state_key.hpp"

namespace rovar::graph {

struct SolveOptions {
  int max_iterations = 10;
  double max_time_s = 0.0;  // <= 0: no budget
  ceres::LinearSolverType linear_solver = ceres::DENSE_QR;
  ceres::SparseLinearAlgebraLibraryType sparse_library = ceres::SUITE_SPARSE;
  int threads = 1;
  double function_tolerance = 1e-8;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  // Levenberg-Marquardt starts from the trust region the graph's previous usable solve
  // ended with (warm-started values, a warm solver), not from Ceres' default radius.
  bool warm_trust_region = false;
};

struct SolveSummary {
  bool usable = false;  // ceres says the solution is usable
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double time_s = 0.0;
  std::string message;
};

class FactorGraph {
 public:
  // fast_removal: Ceres keeps, per variable, the set of its factors, for removals in
  // O(1) (windows marginalise at every update). Without it (a batch, which removes only
  // its outliers, once), the graph takes ~10 % less memory, and RemoveOutliers rebuilds
  // the problem in O(size).
  explicit FactorGraph(bool fast_removal = true);
  ~FactorGraph();
  FactorGraph(const FactorGraph&) = delete;
  FactorGraph& operator=(const FactorGraph&) = delete;

  bool Has(const StateKey& key) const { return variables_.count(key) != 0; }
  // Adds a variable with its initial value (key.Size() numbers). CHECKs it is new.
  void AddVariable(const StateKey& key, const double* initial);
  const double* Value(const StateKey& key) const;
  double* MutableValue(const StateKey& key);

  // Adds a factor over `keys` (existing variables); takes ownership of cost and shares
  // loss (null: none). outlier_chi2 > 0: RemoveOutliers drops it when |r|^2 exceeds that.
  void AddFactor(const std::string& type,
                 ceres::CostFunction* cost,
                 std::shared_ptr<ceres::LossFunction> loss,
                 const std::vector<StateKey>& keys,
                 double outlier_chi2 = 0.0);
  // Removes the factors whose squared residual (without loss) at the current estimate
  // is over their outlier_chi2; returns the counts by type.
  std::map<std::string, int> RemoveOutliers();

  SolveSummary Solve(const SolveOptions& options);
  // The total cost at the current values (robust losses applied); +inf if Ceres fails.
  double Cost() const;

  // Marginalises `key` into a MarginalPrior on its neighbours and removes it.
  void Marginalize(const StateKey& key);

  // Marginal covariances of `keys` at the current estimate, from the information matrix
  // of the whole graph (sparse LDLT; windows). Nullopt when it is singular.
  std::optional<Eigen::MatrixXd> DenseCovariance(const std::vector<StateKey>& keys) const;
  // Per-key marginal covariance blocks through ceres::Covariance (sparse; batch).
  std::map<StateKey, Eigen::MatrixXd> SparseCovariances(const std::vector<StateKey>& keys) const;

  // What the factors of `types` leave over at the current estimate (a variance
  // component, Foerstner's): their squared residuals, whitened and through their losses,
  // and their redundancy, the residual count less tr(J_g Sigma J_g^T) = tr(H^-1 J_g^T
  // J_g), J_g their Jacobian, H = J^T J the whole graph's information (exact up to
  // exact_columns unknowns, beyond that a stochastic trace estimate). Nullopt without
  // such factors or where H cannot be factored.
  struct Redundancy {
    int factors = 0;
    double squared_residuals = 0.0;  // sum |r|^2
    double redundancy = 0.0;         // n_residuals - tr(J_g Sigma J_g^T)
  };
  std::optional<Redundancy> RedundancyOf(const std::set<std::string>& types,
                                         int exact_columns = kExactColumns) const;
  static constexpr int kExactColumns = 2000;
  static constexpr int kProbes = 64;

  // Calls visit(cost, values, t_ns) for each factor of `type` (values in the cost's
  // block order, t_ns: its first variable's time).
  void ForEachFactor(
      const std::string& type,
      const std::function<void(const ceres::CostFunction&, const double* const*, int64_t)>& visit)
      const;

  int NumFactors() const { return static_cast<int>(factors_.size()); }
  std::map<std::string, int> FactorCounts() const;

 private:
  // A long batch holds ~10^5 factors, so each keeps only what the Ceres problem does not:
  // its type by pointer into types_, its variables by iterator, a loss shared by type.
  struct Factor;
  using FactorList = std::list<Factor>;
  struct Variable {
    std::array<double, 3> value{};              // key.Size() of them used
    std::vector<FactorList::iterator> factors;  // the factors touching it
  };
  using VariableMap = std::map<StateKey, Variable>;
  struct Factor {
    const std::string* type = nullptr;
    std::unique_ptr<ceres::CostFunction> cost;
    std::shared_ptr<ceres::LossFunction> loss;
    std::vector<VariableMap::iterator> variables;  // in the cost's block order
    double outlier_chi2 = 0.0;
    ceres::ResidualBlockId id = nullptr;
  };

  VariableMap::iterator Find(const StateKey& key);
  void RemoveFactor(FactorList::iterator it);
  // A new ceres::Problem over the variables and factors.
  void RebuildProblem();
  // Adds the factor's J^T J and J^T r (robust-weighted) at the current estimate into H and
  // b over the local layout `offset`; false when it cannot be evaluated.
  bool Linearize(const Factor& factor,
                 const std::map<StateKey, int>& offset,
                 Eigen::MatrixXd* H,
                 Eigen::VectorXd* b) const;
  // The Schur complement of the first m rows of (H, b) as a MarginalPrior on `kept`.
  void AddSchurComplement(int m,
                          const std::vector<StateKey>& kept,
                          const Eigen::MatrixXd& H,
                          const Eigen::VectorXd& b);

  bool fast_removal_;
  std::set<std::string> types_;
  VariableMap variables_;
  FactorList factors_;
  std::unique_ptr<ceres::Problem> problem_;
  double trust_region_radius_;  // where the last usable solve ended
};

}  // namespace rovar::graph
