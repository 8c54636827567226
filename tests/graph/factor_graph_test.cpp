// The smoothers' Ceres adapter: marginalisation by Schur complement is exact on a
// linear-Gaussian problem (the window matches the batch solution), covariances, variance
// components, outlier removal with and without Ceres' fast removal, a warm trust region.
#include "graph/factor_graph.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "factors/learned_prior_factor.hpp"
#include "factors/marginal_prior.hpp"

namespace rovar::graph {
namespace {

// A linear test factor: world-frame pose difference, r = (x_j - x_i - d) / sigma (the
// yaw entry wrapped; the test keeps yaws small so the wrap never acts).
struct LinearOdometry {
  Eigen::Vector3d d;
  double sigma;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = (b[i] - a[i] - T(d[i])) / T(sigma);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& d, double sigma) {
    return new ceres::AutoDiffCostFunction<LinearOdometry, 3, 3, 3>(new LinearOdometry{d, sigma});
  }
};

// A linear absolute prior on the whole pose.
struct LinearPose {
  Eigen::Vector3d z;
  double sigma;
  template <typename T>
  bool operator()(const T* a, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = (a[i] - T(z[i])) / T(sigma);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& z, double sigma) {
    return new ceres::AutoDiffCostFunction<LinearPose, 3, 3>(new LinearPose{z, sigma});
  }
};

struct Chain {
  std::vector<Eigen::Vector3d> odometry, absolute;  // odometry[k]: node k -> k + 1
};

Chain MakeChain(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.05);
  Chain chain;
  for (int k = 0; k < n; ++k) {
    chain.absolute.emplace_back(0.5 * k + noise(rng), 0.1 * k + noise(rng), 0.01 * k + noise(rng));
    chain.odometry.emplace_back(0.5 + noise(rng), 0.1 + noise(rng), 0.01 + noise(rng));
  }
  return chain;
}

void AddNode(FactorGraph* graph, const Chain& chain, int k, bool link = true) {
  const StateKey key = StateKey::Pose("a", k);
  const double zero[3] = {0.0, 0.0, 0.0};
  graph->AddVariable(key, zero);
  // Absolute priors on every third node only, so the chain carries information.
  if (k % 3 == 0)
    graph->AddFactor("abs", LinearPose::Create(chain.absolute[k], 0.3), nullptr, {key});
  if (k > 0 && link) {
    graph->AddFactor("odo", LinearOdometry::Create(chain.odometry[k - 1], 0.05), nullptr,
                     {StateKey::Pose("a", k - 1), key});
  }
}

SolveOptions Exact() {
  SolveOptions options;
  options.max_iterations = 50;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  return options;
}

TEST(FactorGraph, WindowWithMarginalisationMatchesBatchOnALinearProblem) {
  const int n = 40, window = 6;
  const Chain chain = MakeChain(n, 7);
  FactorGraph batch;
  for (int k = 0; k < n; ++k) AddNode(&batch, chain, k);
  batch.Solve(Exact());

  FactorGraph online;
  int marginalised = 0;
  for (int k = 0; k < n; ++k) {
    AddNode(&online, chain, k);
    online.Solve(Exact());
    if (k >= window) {
      online.Marginalize(StateKey::Pose("a", k - window));
      ++marginalised;
    }
  }
  EXPECT_EQ(marginalised, n - window);
  EXPECT_GT(online.FactorCounts()["marginal_prior"], 0);
  online.Solve(Exact());
  // The newest node has seen everything: it must equal the batch solution.
  for (int k = n - window; k < n; ++k) {
    const StateKey key = StateKey::Pose("a", k);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(online.Value(key)[i], batch.Value(key)[i], 1e-6)
          << "node " << k << " entry " << i;
    }
  }
  // And so must its marginal covariance (the window's newest vs the batch's).
  const StateKey newest = StateKey::Pose("a", n - 1);
  const auto cov_online = online.DenseCovariance({newest});
  const auto cov_batch = batch.DenseCovariance({newest});
  ASSERT_TRUE(cov_online && cov_batch);
  EXPECT_LT((*cov_online - *cov_batch).cwiseAbs().maxCoeff(), 1e-9);
  // Without marginalisation (just dropping old nodes) the answer differs: the test can fail.
  FactorGraph dropped;
  for (int k = n - window; k < n; ++k) AddNode(&dropped, chain, k, k > n - window);
  dropped.Solve(Exact());
  const double diff = std::abs(dropped.Value(newest)[0] - batch.Value(newest)[0]) +
                      std::abs(dropped.Value(newest)[1] - batch.Value(newest)[1]);
  EXPECT_GT(diff, 1e-4);
}

TEST(FactorGraph, MarginalisingAnUnconstrainedDirectionAddsNoInformation) {
  // A node with only an (x, y) prior and an odometry link: its yaw is unobserved by the
  // prior; after marginalising it, the neighbour's yaw stays as free as before.
  FactorGraph graph;
  const double zero[3] = {0.0, 0.0, 0.0};
  graph.AddVariable(StateKey::Pose("a", 0), zero);
  graph.AddVariable(StateKey::Pose("a", 1), zero);
  factors::PositionPrior prior;
  prior.cov = Eigen::Matrix2d::Identity() * 0.01;
  graph.AddFactor("prior", factors::LearnedPriorFactor::Create(prior), nullptr,
                  {StateKey::Pose("a", 0)});
  graph.AddFactor("odo", LinearOdometry::Create(Eigen::Vector3d(1, 0, 0), 0.1), nullptr,
                  {StateKey::Pose("a", 0), StateKey::Pose("a", 1)});
  graph.Marginalize(StateKey::Pose("a", 0));
  EXPECT_EQ(graph.NumFactors(), 1);
  graph.Solve(Exact());
  EXPECT_NEAR(graph.Value(StateKey::Pose("a", 1))[0], 1.0, 1e-9);
  // x, y are determined; yaw is not: the dense covariance is singular.
  EXPECT_FALSE(graph.DenseCovariance({StateKey::Pose("a", 1)}).has_value());
}

TEST(FactorGraph, SparseAndDenseCovariancesAgree) {
  const Chain chain = MakeChain(12, 3);
  FactorGraph graph;
  for (int k = 0; k < 12; ++k) AddNode(&graph, chain, k);
  graph.Solve(Exact());
  const StateKey key = StateKey::Pose("a", 5);
  const auto dense = graph.DenseCovariance({key});
  const auto sparse = graph.SparseCovariances({key});
  ASSERT_TRUE(dense.has_value());
  ASSERT_EQ(sparse.count(key), 1u);
  EXPECT_LT((*dense - sparse.at(key)).cwiseAbs().maxCoeff(), 1e-9);
}

// The redundancies of all factors sum to the residuals less the unknowns (the hat
// matrix's trace is the parameter count), each group's is within (0, its residuals),
// and its squared residuals are twice its cost; the stochastic trace is within 3 % of
// the exact one. Re-weighted by their variance components until they settle, a group
// stated 6x too loose (the absolute priors: sigma 0.3 for noise of 0.05) and one stated
// right (the odometry) both end at their noise.
TEST(FactorGraph, VarianceComponentsFindEachGroupsNoise) {
  const Chain chain = MakeChain(12, 3);
  FactorGraph graph;
  for (int k = 0; k < 12; ++k) AddNode(&graph, chain, k);
  graph.Solve(Exact());
  const auto both = graph.RedundancyOf({"abs", "odo"});
  const auto abs = graph.RedundancyOf({"abs"});
  const auto odo = graph.RedundancyOf({"odo"});
  ASSERT_TRUE(both && abs && odo);
  EXPECT_EQ(both->factors, 4 + 11);
  EXPECT_NEAR(both->redundancy, 3.0 * (4 + 11) - 3.0 * 12, 1e-6);
  EXPECT_NEAR(abs->redundancy + odo->redundancy, both->redundancy, 1e-6);
  EXPECT_GT(abs->redundancy, 0.0);
  EXPECT_LT(abs->redundancy, 12.0);
  EXPECT_NEAR(both->squared_residuals, 2.0 * graph.Cost(), 1e-9);
  EXPECT_FALSE(graph.RedundancyOf({"none"}).has_value());

  const int n = 600;
  const Chain long_chain = MakeChain(n, 7);
  FactorGraph longer;
  auto abs_scale = std::make_shared<ceres::LossFunctionWrapper>(
      new ceres::ScaledLoss(nullptr, 1.0, ceres::TAKE_OWNERSHIP), ceres::TAKE_OWNERSHIP);
  auto odo_scale = std::make_shared<ceres::LossFunctionWrapper>(
      new ceres::ScaledLoss(nullptr, 1.0, ceres::TAKE_OWNERSHIP), ceres::TAKE_OWNERSHIP);
  const double zero[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < n; ++k) {
    const StateKey key = StateKey::Pose("a", k);
    longer.AddVariable(key, zero);
    if (k % 3 == 0) {
      longer.AddFactor("abs", LinearPose::Create(long_chain.absolute[k], 0.3), abs_scale, {key});
    }
    if (k > 0) {
      longer.AddFactor("odo", LinearOdometry::Create(long_chain.odometry[k - 1], 0.05), odo_scale,
                       {StateKey::Pose("a", k - 1), key});
    }
  }
  SolveOptions sparse = Exact();
  sparse.linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  longer.Solve(sparse);
  const auto exact = longer.RedundancyOf({"abs"});
  const auto probed = longer.RedundancyOf({"abs"}, 0);
  ASSERT_TRUE(exact && probed);
  EXPECT_NEAR(probed->redundancy / exact->redundancy, 1.0, 0.03);
  double s_abs = 1.0, s_odo = 1.0;
  for (int round = 0; round < 12; ++round) {
    const auto a = longer.RedundancyOf({"abs"});
    const auto o = longer.RedundancyOf({"odo"});
    ASSERT_TRUE(a && o);
    s_abs *= std::sqrt(a->squared_residuals / a->redundancy);
    s_odo *= std::sqrt(o->squared_residuals / o->redundancy);
    abs_scale->Reset(new ceres::ScaledLoss(nullptr, 1.0 / (s_abs * s_abs), ceres::TAKE_OWNERSHIP),
                     ceres::TAKE_OWNERSHIP);
    odo_scale->Reset(new ceres::ScaledLoss(nullptr, 1.0 / (s_odo * s_odo), ceres::TAKE_OWNERSHIP),
                     ceres::TAKE_OWNERSHIP);
    longer.Solve(sparse);
  }
  std::printf("variance components: abs sigma %.4f, odo sigma %.4f (noise 0.05 both)\n",
              0.3 * s_abs, 0.05 * s_odo);
  EXPECT_NEAR(0.3 * s_abs, 0.05, 0.01);
  EXPECT_NEAR(0.05 * s_odo, 0.05, 0.0075);
}

// Outliers out, then solved again: the batch's problem (no fast removal: one rebuild)
// gives what the window's (fast removal: each factor removed) gives, with a loss shared
// by every prior.
TEST(FactorGraph, RemovingOutliersWithoutFastRemovalMatchesFastRemoval) {
  const int n = 30;
  const Chain chain = MakeChain(n, 5);
  const auto loss = std::make_shared<ceres::HuberLoss>(2.0);
  std::vector<double> solutions[2];
  std::map<std::string, int> removed[2];
  for (const bool fast : {true, false}) {
    FactorGraph graph(fast);
    for (int k = 0; k < n; ++k) {
      const StateKey key = StateKey::Pose("a", k);
      AddNode(&graph, chain, k);
      // Every fifth node also gets a prior 5 m off: |r|^2 ~ 280, over the chi2 of 25.
      Eigen::Vector3d z = chain.absolute[k];
      if (k % 5 == 2) z.x() += 5.0;
      graph.AddFactor("fix", LinearPose::Create(z, 0.3), loss, {key}, 25.0);
    }
    graph.Solve(Exact());
    removed[fast] = graph.RemoveOutliers();
    EXPECT_EQ(graph.FactorCounts()["fix"], n - n / 5);
    graph.Solve(Exact());
    for (int k = 0; k < n; ++k) {
      const double* x = graph.Value(StateKey::Pose("a", k));
      solutions[fast].insert(solutions[fast].end(), x, x + 3);
    }
  }
  EXPECT_EQ(removed[true], (std::map<std::string, int>{{"fix", n / 5}}));
  EXPECT_EQ(removed[false], removed[true]);
  for (size_t i = 0; i < solutions[true].size(); ++i) {
    EXPECT_NEAR(solutions[false][i], solutions[true][i], 1e-9) << i;
  }
}

// A chain growing node by node, solved after each as the window is (warm-started, to a
// function tolerance of 1e-5): its odometry is stiff (1 mm) and its absolute priors weak
// (1 m), so the chain's common offset is poorly observed; Levenberg-Marquardt from Ceres'
// default trust region is damped along it and needs steps that a warm trust region
// (the previous solve's) does not.
TEST(FactorGraph, AWarmTrustRegionTakesFewerIterationsToTheSameSolution) {
  const int n = 30;
  const Chain chain = MakeChain(n, 3);
  SolveOptions window;
  window.function_tolerance = 1e-5;
  int iterations[2] = {0, 0};
  std::vector<double> newest[2];
  for (const bool warm : {false, true}) {
    window.warm_trust_region = warm;
    FactorGraph graph;
    for (int k = 0; k < n; ++k) {
      const StateKey key = StateKey::Pose("a", k);
      const double zero[3] = {0.0, 0.0, 0.0};
      graph.AddVariable(key, k > 0 ? graph.Value(StateKey::Pose("a", k - 1)) : zero);
      if (k % 3 == 0)
        graph.AddFactor("abs", LinearPose::Create(chain.absolute[k], 1.0), nullptr, {key});
      if (k > 0) {
        graph.AddFactor("odo", LinearOdometry::Create(chain.odometry[k - 1], 0.001), nullptr,
                        {StateKey::Pose("a", k - 1), key});
      }
      const SolveSummary summary = graph.Solve(window);
      ASSERT_TRUE(summary.usable);
      iterations[warm] += summary.iterations;
    }
    const double* x = graph.Value(StateKey::Pose("a", n - 1));
    newest[warm].assign(x, x + 3);
  }
  std::printf("iterations over %d solves: %d cold, %d warm\n", n, iterations[0], iterations[1]);
  EXPECT_LT(iterations[1], 0.7 * iterations[0]);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(newest[1][i], newest[0][i], 1e-3) << i;
}

}  // namespace
}  // namespace rovar::graph
