#pragma once
// The factor-graph smoothers (DESIGN.md "graph::WindowSmoother (online) |
// graph::BatchSmoother (whole recording)"). Both take node inputs (node_input.hpp,
// built from a recording by graph_inputs.hpp or pushed one at a time online), build
// each node's factors through the builders named in the configuration
// (factor_builder.hpp), and share one narrow interface (STYLE.md section 3):
// Update() per node (the window also solves and marginalises) and Estimate().
//
// Nodes: one pose (x, y, yaw) per agent and node time. A new node starts from the
// previous node moved by the VO delta (or by the last two nodes' velocity without VO);
// an agent's first node from its epoch's multilateration fix, with a weak prior on it
// (first_position_sigma_m, first_yaw_sigma_rad) that fixes the gauge until ranges and
// motion make the pose observable. Range-bias variables (an anchor's, when the uwb_range
// factor asks for them; a pair of agents', with inter-agent ranges) stay in the window
// (as GTSAM's keysToRetain) and are never marginalised.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rovar/graph/factor_builder.hpp"
#include "rovar/graph/node_input.hpp"
#include "rovar/graph/state_key.hpp"
#include "rovar/recording.hpp"
#include "rovar/trajectory.hpp"

namespace rovar::graph {

// The factor types and their settings, in the order they are built per node.
struct FactorConfig {
  std::vector<std::pair<std::string, FactorParams>> factors;
  // uwb_range, vo_motion, inter_agent_range and learned_prior (which adds nothing without
  // a learned prior on the inputs) with their defaults.
  static FactorConfig Default();
  // Sets one parameter of the factor type `factor` (DataError when it is not listed).
  void Set(const std::string& factor, const std::string& key, const std::string& value);
  bool Has(const std::string& factor) const;
};

struct SmootherOptions {
  // --- window (WindowSmoother) ---
  double lag_s = 2.0;  // nodes older than the agent's newest minus lag_s are marginalised
  // > 0: also at most this many pose nodes per agent (0: none), so that an update's cost
  // does not grow with the stream's rate: 31 is the lag at 15 Hz (a 100 Hz tag would
  // hold 200; LIAS fast, 3 tags, online: 206 s for its 135 s, with 31 23 s, the same ATE).
  int max_nodes = 31;
  // Initialisation: once a factor reads an agent's heading (its odometry, IMU or lever
  // arm), its nodes are not marginalised while its newest yaw std is over
  // init_yaw_sigma_rad (its heading not yet observed, so a linearisation would bake a
  // wrong yaw into the marginal prior), for at most init_max_s from its first node. An
  // agent with UWB alone has no heading to wait for: only its updates in that time get
  // init_max_iterations. The hold is off without newest_covariance.
  double init_yaw_sigma_rad = 0.1;
  double init_max_s = 30.0;
  int init_max_iterations = 10;  // per update while initialising
  // Per update (warm-started from the previous solution): iterations until one lowers
  // the cost by less than function_tolerance of it, at most max_iterations.
  int max_iterations = 10;
  double function_tolerance = 1e-5;
  // An update's Levenberg-Marquardt starts from the trust region the previous one ended
  // with, the window being one solve continued as nodes arrive; false: from Ceres'
  // default (a radius of 1e4) each time, whose damping lets each step go only about
  // twice as far as the one before (a 200 Hz IMU window: 7 iterations an update, not 3).
  bool carry_trust_region = true;
  double max_solve_time_s = 0;    // per-update solver budget; 0: none
  bool newest_covariance = true;  // the newest pose's covariance with every update
  // Reported covariances (window newest, batch marginals) are the graph's times this:
  // the graph's own are over-confident (unmodelled NLoS bias, correlated VO drift);
  // calibrated on trained-environment recordings so that the mean (x, y) NEES is ~2.
  double covariance_scale = 5.5;
  // --- batch (BatchSmoother) ---
  int batch_max_iterations = 50;
  bool batch_covariances = false;  // marginal (x, y) covariances of every node
  int batch_threads = 1;
  // A solve stops when an iteration lowers the cost by less than this share of it.
  // Ceres' default, 1e-6, takes 0.95x the time with a 200 Hz IMU and moves the estimates
  // by up to 2 mm (ATE medians +-0.002 m).
  double batch_function_tolerance = 1e-8;
  // A re-solve (after a retune or the outliers' removal) starts from the trust region the
  // solve before ended with (as carry_trust_region; false: 1.4x the time with the IMU).
  bool batch_carry_trust_region = true;
  // Rounds of re-estimating self-tuned noise models (FactorBuilder::Retune) and solving
  // again, at most, after the first solve; 0: the models stay as configured.
  int batch_max_retunes = 10;
  // --- both ---
  double first_position_sigma_m = 5.0;
  double first_yaw_sigma_rad = 3.0;
  // Prediction (gating) without VO: the position std grows by this per second.
  double no_vo_sigma_mps = 1.5;
  // A tag height state (factors::TagMount::height_state) walks randomly from node to
  // node: the std of its change over one second (m / sqrt(s)).
  double height_walk_sigma_m = 0.5;
  // World z of the floor (rovar's frame: z up, the floor at 0, as rf's fixes are bounded):
  // a tag height state is held above it by a one-sided factor (factors::HeightFloorFactor),
  // or above the lowest anchor where that is lower. Where the anchors are near one plane
  // it keeps the height from the mirror image under them.
  double height_floor_m = 0.0;
  // The window withholds (and counts) a newest estimate whose reported (x, y) std, along
  // its worst axis, is over this: the position is not determined (one range, no fix,
  // dead reckoning gone on too long). 0: every estimate is returned.
  double max_output_sigma_m = 5.0;

  bool IsValid(std::string* error) const;
};

struct NodeEstimate {
  std::string agent;
  int64_t t_ns = 0;
  double x = 0.0, y = 0.0, yaw = 0.0;
  double z = 0.0;                      // the tag height: its state, or the mount's fixed one
  std::optional<Eigen::Matrix3d> cov;  // (x, y, yaw)
};

struct SmootherStats {
  int nodes = 0;
  int rejected_inputs = 0;  // late or duplicated (time <= the agent's newest node)
  int restarts = 0;         // agents started afresh after a gap (NodeInput::restart)
  int withheld = 0;         // estimates not returned: position std over max_output_sigma_m
  int marginalised = 0;
  std::map<std::string, int> factors;   // built, by type
  std::map<std::string, int> rejected;  // measurements gated out, by type
  std::map<std::string, double> tuned;  // estimated from the data, by name: the newest
  int solves = 0, unusable_solves = 0;
  int iterations = 0;  // the solver's, over all solves
};

class GraphCore;

// Online fixed-lag smoother. Update() never throws on data: a late, duplicated or
// non-finite input is rejected and counted.
class WindowSmoother {
 public:
  WindowSmoother(const SmootherOptions& options,
                 const FactorConfig& factors,
                 std::map<std::string, factors::TagMount> mounts);
  ~WindowSmoother();

  // Adds the node, solves the window (warm start), marginalises what left the lag.
  // Returns the agent's newest estimate, or nullopt when the input was rejected or the
  // estimate withheld (SmootherOptions::max_output_sigma_m; both counted in stats()).
  std::optional<NodeEstimate> Update(const NodeInput& input);
  // The smoothed window, all agents, in time order.
  std::vector<NodeEstimate> Window() const;
  std::optional<NodeEstimate> Newest(const std::string& agent) const;
  // The input has ended: what the builders still hold for nodes that will not come (an
  // inter-agent range waiting for its peer's later node) is counted as not used
  // (stats().rejected), as the batch counts it. Once; later calls do nothing.
  void Finish();
  const SmootherStats& stats() const;

 private:
  SmootherOptions options_;
  bool finished_ = false;
  std::unique_ptr<GraphCore> core_;
};

// The online windows of several agents: one for all of them (joint: they range each
// other, so the inter-agent factors link them) or one per agent (as each device runs its
// own). Update routes each input to its window, created on first use.
class AgentWindows {
 public:
  AgentWindows(const SmootherOptions& options,
               const FactorConfig& factors,
               std::map<std::string, factors::TagMount> mounts,
               bool joint);
  std::optional<NodeEstimate> Update(const NodeInput& input);
  void Finish();                // each window's WindowSmoother::Finish
  SmootherStats stats() const;  // summed over the windows

 private:
  SmootherOptions options_;
  FactorConfig factors_;
  std::map<std::string, factors::TagMount> mounts_;
  bool joint_;
  std::map<std::string, std::unique_ptr<WindowSmoother>> windows_;  // "" when joint
};

// Adds `stats`' counts to *total (several smoothers' stats as one).
void Accumulate(const SmootherStats& stats, SmootherStats* total);

// Whole-recording smoother: every node stays; one sparse solve (SPARSE_NORMAL_CHOLESKY,
// SuiteSparse) at Estimate().
class BatchSmoother {
 public:
  BatchSmoother(const SmootherOptions& options,
                const FactorConfig& factors,
                std::map<std::string, factors::TagMount> mounts);
  ~BatchSmoother();

  bool Update(const NodeInput& input);  // false: rejected (late / duplicated)
  // Solves (once per call) and returns every node, in time order.
  std::vector<NodeEstimate> Estimate();
  const SmootherStats& stats() const;
  double last_solve_s() const { return last_solve_s_; }

 private:
  SmootherOptions options_;
  std::unique_ptr<GraphCore> core_;
  double last_solve_s_ = 0.0;
};

// The first guess of a tag height that meta.yaml does not give (m): a handheld or worn
// tag; the height state moves off it as soon as the ranges observe it.
constexpr double kUnknownTagHeightGuessM = 1.0;

// The key of the smoothers' mounts whose mount every agent not listed gets (no agent id
// is empty); without it they get factors::TagMount{} (fixed at height 0).
inline const std::string kEveryOtherAgent;

// The tag mount a recording's meta.yaml gives, the same for every agent: the height
// fixed (tag_height_m), a state with a prior (with tag_height_sigma_m) or a free state
// (unknown), and the lever arm; and that mount for each of `agents` and kEveryOtherAgent.
factors::TagMount TagMountOf(const RecordingMeta& meta);
std::map<std::string, factors::TagMount> TagMounts(const RecordingMeta& meta,
                                                   const std::vector<std::string>& agents);

// Whether a window fuses the IMU of an agent with this mount (the batch always does):
// only where the tag height is known (fixed, or held by a prior). With a free height the
// window's lag does not determine the vertical channel (height, vertical velocity,
// accelerometer bias; ISAS-Walk1 online 0.113 -> 0.184 m with it).
bool WindowFusesImu(const factors::TagMount& mount);

// Estimates as trajectories (one per agent, z = tag height), with the (x, y) covariance.
Trajectories ToTrajectories(const std::vector<NodeEstimate>& estimates);

}  // namespace rovar::graph
