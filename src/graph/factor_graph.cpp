#include "graph/factor_graph.hpp"

#include <glog/logging.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <random>
#include <set>
#include <utility>

#include "factors/marginal_prior.hpp"

namespace rovar::graph {
namespace {

// The Jacobian over `blocks` (its columns, in that order) of the residual blocks `rows`
// (empty: all), through the losses as the solver sees it, with their residuals.
bool Jacobian(ceres::Problem* problem,
              const std::vector<double*>& blocks,
              const std::vector<ceres::ResidualBlockId>& rows,
              ceres::CRSMatrix* jacobian,
              std::vector<double>* residuals = nullptr) {
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = blocks;
  options.residual_blocks = rows;
  options.apply_loss_function = true;
  return problem->Evaluate(options, nullptr, residuals, nullptr, jacobian);
}

using RowSparse = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor>>;

RowSparse AsSparse(const ceres::CRSMatrix& crs) {
  return RowSparse(crs.num_rows, crs.num_cols, static_cast<int>(crs.values.size()), crs.rows.data(),
                   crs.cols.data(), crs.values.data());
}

ceres::Problem::Options ProblemOptions(bool fast_removal) {
  ceres::Problem::Options options;
  options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.enable_fast_removal = fast_removal;
  return options;
}

}  // namespace

FactorGraph::FactorGraph(bool fast_removal)
    : fast_removal_(fast_removal),
      problem_(std::make_unique<ceres::Problem>(ProblemOptions(fast_removal))),
      trust_region_radius_(ceres::Solver::Options().initial_trust_region_radius) {}

FactorGraph::~FactorGraph() {
  problem_.reset();  // before the cost functions it points to
}

void FactorGraph::AddVariable(const StateKey& key, const double* initial) {
  const auto [it, added] = variables_.try_emplace(key);
  CHECK(added) << "FactorGraph: variable " << key << " exists";
  std::copy(initial, initial + key.Size(), it->second.value.begin());
  problem_->AddParameterBlock(it->second.value.data(), key.Size());
}

FactorGraph::VariableMap::iterator FactorGraph::Find(const StateKey& key) {
  const auto it = variables_.find(key);
  CHECK(it != variables_.end()) << "FactorGraph: no variable " << key;
  return it;
}

const double* FactorGraph::Value(const StateKey& key) const {
  const auto it = variables_.find(key);
  CHECK(it != variables_.end()) << "FactorGraph: no variable " << key;
  return it->second.value.data();
}

double* FactorGraph::MutableValue(const StateKey& key) { return Find(key)->second.value.data(); }

void FactorGraph::AddFactor(const std::string& type,
                            ceres::CostFunction* cost,
                            std::shared_ptr<ceres::LossFunction> loss,
                            const std::vector<StateKey>& keys,
                            double outlier_chi2) {
  CHECK(cost != nullptr) << "FactorGraph: null cost for " << type;
  Factor factor;
  factor.type = &*types_.insert(type).first;
  factor.outlier_chi2 = outlier_chi2;
  factor.cost.reset(cost);
  factor.loss = std::move(loss);
  CHECK_EQ(cost->parameter_block_sizes().size(), keys.size()) << type;
  std::vector<double*> blocks;
  for (size_t i = 0; i < keys.size(); ++i) {
    CHECK_EQ(cost->parameter_block_sizes()[i], keys[i].Size()) << type << " block " << i;
    factor.variables.push_back(Find(keys[i]));
    blocks.push_back(factor.variables.back()->second.value.data());
  }
  factor.id = problem_->AddResidualBlock(cost, factor.loss.get(), blocks);
  factors_.push_back(std::move(factor));
  const auto it = std::prev(factors_.end());
  for (const VariableMap::iterator& v : it->variables) v->second.factors.push_back(it);
}

void FactorGraph::ForEachFactor(
    const std::string& type,
    const std::function<void(const ceres::CostFunction&, const double* const*, int64_t)>& visit)
    const {
  const auto known = types_.find(type);
  if (known == types_.end()) return;
  std::vector<const double*> values;
  for (const Factor& factor : factors_) {
    if (factor.type != &*known) continue;
    values.clear();
    for (const VariableMap::iterator& v : factor.variables)
      values.push_back(v->second.value.data());
    visit(*factor.cost, values.data(), factor.variables.front()->first.t_ns);
  }
}

void FactorGraph::RemoveFactor(FactorList::iterator it) {
  if (problem_ != nullptr) problem_->RemoveResidualBlock(it->id);
  for (const VariableMap::iterator& v : it->variables) {
    auto& list = v->second.factors;
    list.erase(std::remove(list.begin(), list.end(), it), list.end());
  }
  factors_.erase(it);
}

std::map<std::string, int> FactorGraph::RemoveOutliers() {
  std::map<std::string, int> removed;
  std::vector<FactorList::iterator> outliers;
  for (auto it = factors_.begin(); it != factors_.end(); ++it) {
    if (it->outlier_chi2 <= 0.0) continue;
    std::vector<const double*> params;
    for (const VariableMap::iterator& v : it->variables) params.push_back(v->second.value.data());
    Eigen::VectorXd r(it->cost->num_residuals());
    if (!it->cost->Evaluate(params.data(), r.data(), nullptr) ||
        r.squaredNorm() > it->outlier_chi2) {
      outliers.push_back(it);
    }
  }
  // Without fast removal, one rebuild instead of an O(size) search per factor.
  if (!fast_removal_ && !outliers.empty()) problem_.reset();
  for (const auto& it : outliers) {
    ++removed[*it->type];
    RemoveFactor(it);
  }
  if (problem_ == nullptr) RebuildProblem();
  return removed;
}

void FactorGraph::RebuildProblem() {
  problem_ = std::make_unique<ceres::Problem>(ProblemOptions(fast_removal_));
  for (auto& [key, v] : variables_) problem_->AddParameterBlock(v.value.data(), key.Size());
  std::vector<double*> blocks;
  for (Factor& factor : factors_) {
    blocks.clear();
    for (const VariableMap::iterator& v : factor.variables) {
      blocks.push_back(v->second.value.data());
    }
    factor.id = problem_->AddResidualBlock(factor.cost.get(), factor.loss.get(), blocks);
  }
}

SolveSummary FactorGraph::Solve(const SolveOptions& options) {
  SolveSummary out;
  if (factors_.empty()) {
    out.usable = true;
    out.message = "no factors";
    return out;
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = options.linear_solver;
  solver.sparse_linear_algebra_library_type = options.sparse_library;
  solver.max_num_iterations = options.max_iterations;
  if (options.max_time_s > 0.0) solver.max_solver_time_in_seconds = options.max_time_s;
  solver.num_threads = options.threads;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  if (options.warm_trust_region) solver.initial_trust_region_radius = trust_region_radius_;
  solver.minimizer_progress_to_stdout = false;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, problem_.get(), &summary);
  out.usable = summary.IsSolutionUsable();
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.time_s = summary.total_time_in_seconds;
  if (out.usable && !summary.iterations.empty()) {
    trust_region_radius_ = summary.iterations.back().trust_region_radius;
  }
  out.message = summary.message;
  return out;
}

double FactorGraph::Cost() const {
  double cost = 0.0;
  if (factors_.empty()) return cost;
  const bool ok =
      problem_->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  return ok ? cost : std::numeric_limits<double>::infinity();
}

void FactorGraph::Marginalize(const StateKey& key) {
  const auto var = Find(key);
  const std::vector<FactorList::iterator> touching = var->second.factors;

  // Local layout: the marginalised variable first, then its neighbours in key order.
  std::vector<StateKey> kept;
  for (const auto& it : touching) {
    for (const VariableMap::iterator& v : it->variables) {
      if (v->first != key && std::find(kept.begin(), kept.end(), v->first) == kept.end()) {
        kept.push_back(v->first);
      }
    }
  }
  std::sort(kept.begin(), kept.end());
  std::map<StateKey, int> offset = {{key, 0}};
  int n = key.Size();
  for (const StateKey& k : kept) {
    offset[k] = n;
    n += k.Size();
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  for (const auto& it : touching) {
    if (!Linearize(*it, offset, &H, &b)) {
      LOG(WARNING) << "FactorGraph: " << *it->type << " could not be evaluated while marginalising "
                   << key << "; dropped";
    }
  }
  for (const auto& it : touching) RemoveFactor(it);
  problem_->RemoveParameterBlock(var->second.value.data());
  variables_.erase(var);
  if (!kept.empty()) AddSchurComplement(key.Size(), kept, H, b);
}

bool FactorGraph::Linearize(const Factor& factor,
                            const std::map<StateKey, int>& offset,
                            Eigen::MatrixXd* H,
                            Eigen::VectorXd* b) const {
  const ceres::CostFunction& cost = *factor.cost;
  const int nr = cost.num_residuals();
  std::vector<const double*> params;
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac;
  std::vector<double*> jac_ptr;
  for (const VariableMap::iterator& v : factor.variables) {
    params.push_back(v->second.value.data());
    jac.emplace_back(nr, v->first.Size());
  }
  for (auto& j : jac) jac_ptr.push_back(j.data());
  Eigen::VectorXd r(nr);
  if (!cost.Evaluate(params.data(), r.data(), jac_ptr.data())) return false;
  double weight = 1.0;
  if (factor.loss) {
    double rho[3];
    factor.loss->Evaluate(r.squaredNorm(), rho);
    weight = std::sqrt(std::max(rho[1], 0.0));
  }
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nr, H->cols());
  for (size_t i = 0; i < factor.variables.size(); ++i) {
    const StateKey& k = factor.variables[i]->first;
    J.middleCols(offset.at(k), k.Size()) += jac[i];
  }
  J *= weight;
  r *= weight;
  H->noalias() += J.transpose() * J;
  b->noalias() += J.transpose() * r;
  return true;
}

void FactorGraph::AddSchurComplement(int m,
                                     const std::vector<StateKey>& kept,
                                     const Eigen::MatrixXd& H,
                                     const Eigen::VectorXd& b) {
  // A pseudo-inverse of H_mm: an unobserved direction of the marginalised variable
  // carries no information to its neighbours.
  const int c = static_cast<int>(H.rows()) - m;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H.topLeftCorner(m, m));
  const Eigen::VectorXd lambda = eig.eigenvalues();
  const double threshold = 1e-12 * std::max(1.0, lambda.cwiseAbs().maxCoeff());
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < m; ++i) inv[i] = lambda[i] > threshold ? 1.0 / lambda[i] : 0.0;
  const Eigen::MatrixXd Hmm_inv =
      eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::MatrixXd Hcm = H.bottomLeftCorner(c, m);
  Eigen::MatrixXd Hs = H.bottomRightCorner(c, c) - Hcm * Hmm_inv * Hcm.transpose();
  Hs = 0.5 * (Hs + Hs.transpose()).eval();
  const Eigen::VectorXd bs = b.tail(c) - Hcm * Hmm_inv * b.head(m);

  std::vector<int> sizes;
  std::vector<bool> is_angle;
  Eigen::VectorXd x0(c);
  int at = 0;
  for (const StateKey& k : kept) {
    sizes.push_back(k.Size());
    const double* value = Value(k);
    for (int i = 0; i < k.Size(); ++i) {
      x0[at++] = value[i];
      is_angle.push_back(k.IsAngle(i));
    }
  }
  std::unique_ptr<factors::MarginalPrior> prior =
      factors::MarginalPrior::FromInformation(sizes, x0, is_angle, Hs, bs);
  if (prior == nullptr || prior->num_residuals() == 0) return;
  AddFactor("marginal_prior", prior.release(), nullptr, kept);
}

std::optional<Eigen::MatrixXd> FactorGraph::DenseCovariance(
    const std::vector<StateKey>& keys) const {
  if (factors_.empty()) return std::nullopt;
  // Columns in time order, the variables that are not per node last: the window's
  // information matrix is then banded (nodes link their neighbours in time) with dense
  // rows for those few at the end, and a Cholesky without reordering fills only that.
  std::vector<const VariableMap::value_type*> order;
  for (const auto& entry : variables_) order.push_back(&entry);
  std::stable_sort(order.begin(), order.end(), [](const auto* a, const auto* b) {
    return std::make_pair(!a->first.PerNode(), a->first.t_ns) <
           std::make_pair(!b->first.PerNode(), b->first.t_ns);
  });
  std::vector<double*> blocks;
  std::map<StateKey, int> offset;
  int n = 0;
  for (const auto* entry : order) {
    blocks.push_back(const_cast<double*>(entry->second.value.data()));
    offset[entry->first] = n;
    n += entry->first.Size();
  }
  ceres::CRSMatrix crs;
  if (!Jacobian(problem_.get(), blocks, {}, &crs)) return std::nullopt;
  const RowSparse J = AsSparse(crs);
  const Eigen::SparseMatrix<double> H = J.transpose() * J;
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower,
                              Eigen::NaturalOrdering<int>>
      ldlt(H);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  const Eigen::VectorXd d = ldlt.vectorD();
  if (d.minCoeff() <= 1e-12 * std::max(1.0, d.cwiseAbs().maxCoeff())) return std::nullopt;
  int m = 0;
  for (const StateKey& k : keys) m += k.Size();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, m);
  int col = 0;
  for (const StateKey& k : keys) {
    const auto it = offset.find(k);
    CHECK(it != offset.end()) << "FactorGraph: no variable " << k;
    for (int i = 0; i < k.Size(); ++i) E(it->second + i, col++) = 1.0;
  }
  const Eigen::MatrixXd X = ldlt.solve(E);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  return Eigen::MatrixXd(E.transpose() * X);
}

std::map<StateKey, Eigen::MatrixXd> FactorGraph::SparseCovariances(
    const std::vector<StateKey>& keys) const {
  std::map<StateKey, Eigen::MatrixXd> out;
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::SPARSE_QR;
  options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  options.apply_loss_function = true;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (const StateKey& k : keys) {
    const double* v = Value(k);
    pairs.emplace_back(v, v);
  }
  if (!covariance.Compute(pairs, problem_.get())) return out;
  for (const StateKey& k : keys) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> block(k.Size(),
                                                                                 k.Size());
    const double* v = Value(k);
    if (covariance.GetCovarianceBlock(v, v, block.data())) out[k] = block;
  }
  return out;
}

std::optional<FactorGraph::Redundancy> FactorGraph::RedundancyOf(const std::set<std::string>& types,
                                                                 int exact_columns) const {
  std::vector<ceres::ResidualBlockId> group;
  for (const Factor& f : factors_) {
    if (types.count(*f.type) != 0) group.push_back(f.id);
  }
  if (group.empty()) return std::nullopt;
  std::vector<double*> blocks;
  for (const auto& entry : variables_)
    blocks.push_back(const_cast<double*>(entry.second.value.data()));
  // The Jacobians of the whole graph and of the group, over the same columns.
  ceres::CRSMatrix all_crs, group_crs;
  std::vector<double> residuals;
  if (!Jacobian(problem_.get(), blocks, {}, &all_crs) ||
      !Jacobian(problem_.get(), blocks, group, &group_crs, &residuals)) {
    return std::nullopt;
  }
  const RowSparse J = AsSparse(all_crs), Jg = AsSparse(group_crs);
  // H = J^T J, damped by 1e-9 of its largest diagonal entry so that directions no
  // factor constrains (where the group adds nothing either) do not make it singular.
  Eigen::SparseMatrix<double> H = J.transpose() * J;
  double largest = 0.0;
  for (int k = 0; k < H.cols(); ++k) largest = std::max(largest, H.coeff(k, k));
  for (int k = 0; k < H.cols(); ++k) H.coeffRef(k, k) += 1e-9 * std::max(largest, 1.0);
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  Redundancy out;
  out.factors = static_cast<int>(group.size());
  for (double r : residuals) out.squared_residuals += r * r;
  // tr(J_g Sigma J_g^T) = tr(H^-1 J_g^T J_g): exactly, column block by column block, up
  // to exact_columns unknowns; beyond, Hutchinson's estimate z^T H^-1 J_g^T J_g z over
  // kProbes Rademacher vectors z (a fixed seed), which is within ~1 % there.
  const Eigen::SparseMatrix<double> Jgt = Jg.transpose();
  const int n = static_cast<int>(H.cols());
  double trace = 0.0;
  if (n <= exact_columns) {
    for (int c0 = 0; c0 < n; c0 += 256) {
      const int width = std::min(256, n - c0);
      const Eigen::MatrixXd X = ldlt.solve(Eigen::MatrixXd(Jgt * Jg.middleCols(c0, width)));
      for (int c = 0; c < width; ++c) trace += X(c0 + c, c);
    }
  } else {
    std::mt19937_64 rng(20241225);
    Eigen::MatrixXd Z(n, kProbes);
    for (int k = 0; k < Z.size(); ++k) Z.data()[k] = (rng() & 1) ? 1.0 : -1.0;
    const Eigen::MatrixXd X = ldlt.solve(Eigen::MatrixXd(Jgt * (Jg * Z)));
    trace = (Z.cwiseProduct(X)).sum() / kProbes;
  }
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  out.redundancy = static_cast<double>(Jg.rows()) - trace;
  return out;
}

std::map<std::string, int> FactorGraph::FactorCounts() const {
  std::map<std::string, int> counts;
  for (const Factor& f : factors_) ++counts[*f.type];
  return counts;
}

}  // namespace rovar::graph
