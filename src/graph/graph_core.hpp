#pragma once
// What the window and batch smoothers share (src/graph internal): the graph, the factor
// builders, the per-agent node bookkeeping and the FactorContext the builders see.

#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "graph/factor_graph.hpp"
#include "rovar/graph/factor_builder.hpp"
#include "rovar/graph/smoother.hpp"

namespace rovar::graph {

class GraphCore : public FactorContext, public TuningContext {
 public:
  // fast_removal: FactorGraph's, and TuningContext::Sliding() (windows true, the batch
  // false).
  GraphCore(const SmootherOptions& options,
            const FactorConfig& config,
            std::map<std::string, factors::TagMount> mounts,
            bool fast_removal);

  // Adds the node and its factors; false (counted) for a late, duplicated or
  // non-finite input.
  bool AddNode(const NodeInput& input);
  // Marginalises each agent's nodes older than its newest minus lag_s (and beyond
  // max_nodes), except while the agent initialises (SmootherOptions::init_*: an agent
  // whose heading a factor reads, until it is known).
  void MarginalizeOld(double lag_s, int max_nodes, double init_yaw_sigma_rad, double init_max_s);
  SolveSummary Solve(const SolveOptions& options);
  // Each builder's Retune at the current solution; true when any asks for a new solve.
  bool Retune();
  // Counts what the builders still hold (FactorBuilder::Held) as rejected, by type.
  void CountHeld();
  // Drops the factors over their outlier_chi2 at the current estimate (counted as
  // rejected by type); returns how many.
  int RejectOutliers();
  // Stores the newest pose covariance of `agent` (for its next prediction).
  void UpdateNewestCovariance(const std::string& agent);

  std::optional<NodeEstimate> Newest(const std::string& agent) const;
  // Batch start: per agent, the rigid 2-D fit (rotation about z + translation) of the
  // initial node positions (dead-reckoned by VO from a first yaw of 0; the nodes without
  // VO start at their fix) onto the epochs' multilateration fixes, applied to its nodes,
  // so that an agent starting in any heading is not left in a local minimum. Needs >= 10
  // fixes spanning >= 2 m; returns the agents aligned. Then AlignInertialHeading for each
  // agent with an IMU.
  int AlignInitialGuesses();
  // Whether the agent's heading is known (MarginalizeOld's initialisation guard passed).
  bool Initialised(const std::string& agent) const;
  std::vector<NodeEstimate> AllNodes() const;  // time order
  FactorGraph& graph() { return graph_; }
  SmootherStats& stats() { return stats_; }
  const SmootherStats& stats() const { return stats_; }
  const std::map<std::string, factors::TagMount>& mounts() const { return mounts_; }

  // --- FactorContext (Value, Has and ReportTuned are TuningContext's too) ---
  const NodeInput& input() const override;
  StateKey node() const override;
  std::vector<StateKey> RecentNodes(const std::string& agent, int count) const override;
  std::optional<StateKey> NodeNear(const std::string& agent,
                                   int64_t t_ns,
                                   int64_t max_dt_ns) const override;
  std::optional<std::pair<StateKey, StateKey>> NodesAround(const std::string& agent,
                                                           int64_t t_ns) const override;
  const double* Value(const StateKey& key) const override;
  bool Has(const StateKey& key) const override;
  void AddState(const StateKey& key, const double* initial) override;
  void SetGuess(const StateKey& key, const double* value) override;
  std::optional<StateKey> Height(const StateKey& pose) const override;
  std::optional<Eigen::Matrix4d> PredictedCovariance() const override;
  factors::TagMount Mount(const std::string& agent) const override;
  StateKey Bias(const StateKey& key, double prior_sigma_m) override;
  void Add(const std::string& type,
           ceres::CostFunction* cost,
           std::shared_ptr<ceres::LossFunction> loss,
           const std::vector<StateKey>& keys,
           double outlier_chi2 = 0.0) override;
  bool Added(const std::string& type) const override;
  void CountRejected(const std::string& type) override;
  void ReportTuned(const std::string& name, double value) override;

  // --- TuningContext ---
  void ForEachFactor(const std::string& type, const FactorVisitor& visit) const override;
  bool Sliding() const override { return sliding_; }
  std::optional<VarianceComponent> Variance(const std::set<std::string>& types) const override;

 private:
  struct AgentState {
    std::deque<int64_t> node_times;  // in the graph, oldest first
    int64_t last_t_ns = 0;           // newest node ever added (also after marginalisation)
    bool started = false;
    int64_t first_t_ns = 0;
    bool initialised = false;  // heading observed (or init_max_s passed)
    // A factor reads the agent's heading (its odometry, IMU or lever arm): its nodes are
    // held until the heading is known. Without (UWB alone) they leave at the lag from the
    // start; the first init_max_s still get init_max_iterations.
    bool steered = false;
    // (x, y, yaw, z_tag) at node_times.back(); z_tag's rows 0 for a fixed height.
    std::optional<Eigen::Matrix4d> newest_cov;
    // The fixes of the nodes in the graph (AlignInitialGuesses), oldest first; those of
    // marginalised nodes are dropped with them, so a window's memory stays flat.
    std::deque<std::pair<int64_t, Eigen::Vector2d>> fixes;
  };
  // From the fix (or prior, or nearest range) when `fresh`, else from the previous node
  // (by the VO; without it a window predicts at constant velocity), or at the fix where
  // StartsAtFix.
  std::array<double, 3> InitialGuess(const NodeInput& input,
                                     const AgentState& agent,
                                     bool fresh) const;
  // The new node's tag height state and its factors, for an agent with one (after the
  // node time is in agent.node_times).
  void AddHeight(const NodeInput& input, const AgentState& agent, bool first);
  // A batch node without odometry starts at its fix, whatever its builders predict: a
  // batch's previous node is an unsolved guess too, and a prediction chained from it
  // dead-reckons the whole recording from its first node.
  bool StartsAtFix(const NodeInput& input) const;
  Eigen::Matrix4d PredictionNoise(const NodeInput& input, int64_t dt_ns) const;
  // AlignInitialGuesses for an agent with velocity states (an IMU): the velocities from
  // the position guesses, and the heading offset of a sweep that costs the graph least.
  void AlignInertialHeading(const std::string& name, const AgentState& agent);
  NodeEstimate Estimate(const std::string& agent, int64_t t_ns) const;

  SmootherOptions options_;
  std::vector<std::pair<std::string, std::unique_ptr<FactorBuilder>>> builders_;
  std::map<std::string, factors::TagMount> mounts_;
  FactorGraph graph_;
  std::map<std::string, AgentState> agents_;
  SmootherStats stats_;
  const NodeInput* input_ = nullptr;  // while building a node
  std::vector<std::string> added_;    // the factor types added for it
  std::optional<Eigen::Matrix4d> predicted_cov_;
  double lowest_anchor_z_ = std::numeric_limits<double>::infinity();  // of the ranges so far
  bool sliding_;  // a window (fast removal), not a batch
};

}  // namespace rovar::graph
