#include "rovar/graph/smoother.hpp"

#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "graph/graph_core.hpp"
#include "rovar/error.hpp"

namespace rovar::graph {

FactorConfig FactorConfig::Default() {
  // The same as config/tracker.yaml (tested): tuned on trained-environment recordings.
  const auto params = [](const char* factor, std::map<std::string, std::string> values) {
    return FactorParams("defaults", factor, std::move(values));
  };
  FactorConfig config;
  config.factors.emplace_back("uwb_range", params("uwb_range", {{"sigma_m", "0.1"},
                                                                {"loss", "huber"},
                                                                {"loss_scale", "1"},
                                                                {"gate_chi2", "16"},
                                                                {"gate_reset_s", "2"},
                                                                {"anchor_bias", "false"},
                                                                {"bias_prior_sigma_m", "0.1"},
                                                                {"noise_model", "auto"},
                                                                {"components", "2"},
                                                                {"tuning_samples", "1000"}}));
  config.factors.emplace_back("vo_motion", params("vo_motion", {{"sigma_xy_min_m", "0.003"},
                                                                {"sigma_xy_per_m", "0.015"},
                                                                {"sigma_yaw_min_rad", "0.001"},
                                                                {"sigma_yaw_per_rad", "0.01"},
                                                                {"sigma_yaw_per_m", "0.003"}}));
  config.factors.emplace_back(
      "inter_agent_range",
      params("inter_agent_range", {{"sigma_m", "0.1"}, {"max_dt_s", "0.1"}, {"gate_chi2", "16"}}));
  config.factors.emplace_back("imu", params("imu", {{"gyro_noise_density", "2.6e-3"},
                                                    {"acc_noise_density", "2.3e-2"},
                                                    {"gyro_bias_walk", "1e-4"},
                                                    {"acc_bias_walk", "1e-3"},
                                                    {"gravity_mps2", "9.81"},
                                                    {"gyro_bias_sigma", "0.05"},
                                                    {"acc_bias_sigma", "0.3"},
                                                    {"tilt_sigma_rad", "0.2"},
                                                    {"velocity_sigma_mps", "2"},
                                                    {"max_gap_s", "0.25"}}));
  config.factors.emplace_back("constant_velocity",
                              params("constant_velocity", {{"sigma_acc_mps2", "0"},
                                                           {"fallback_sigma_acc_mps2", "1"},
                                                           {"with_odometry", "false"}}));
  config.factors.emplace_back(
      "learned_prior",
      params("learned_prior", {{"cov_scale", "16"}, {"loss", "huber"}, {"loss_scale", "2"}}));
  return config;
}

void FactorConfig::Set(const std::string& factor,
                       const std::string& key,
                       const std::string& value) {
  for (auto& [name, params] : factors) {
    if (name == factor) {
      params = params.With(key, value);
      return;
    }
  }
  throw DataError("FactorConfig::Set: no factor " + factor + " in the configuration");
}

bool FactorConfig::Has(const std::string& factor) const {
  return std::any_of(factors.begin(), factors.end(),
                     [&](const auto& entry) { return entry.first == factor; });
}

bool SmootherOptions::IsValid(std::string* error) const {
  const char* why = nullptr;
  if (!(lag_s > 0.0) || lag_s > 3600.0) {
    why = "lag_s must be in (0, 3600]";
  } else if (!(init_yaw_sigma_rad > 0.0) || !(init_max_s >= 0.0) || !std::isfinite(init_max_s)) {
    why = "init_yaw_sigma_rad must be > 0 and init_max_s finite and >= 0";
  } else if (max_nodes < 0 || max_nodes == 1) {
    why = "max_nodes must be 0 (no limit) or >= 2";
  } else if (max_iterations < 1 || batch_max_iterations < 1 || init_max_iterations < 1) {
    why = "max_iterations, init_max_iterations and batch_max_iterations must be >= 1";
  } else if (!(function_tolerance > 0.0 && function_tolerance < 1.0)) {
    why = "function_tolerance must be in (0, 1)";
  } else if (!(max_solve_time_s >= 0.0)) {
    why = "max_solve_time_s must be >= 0";
  } else if (!(covariance_scale > 0.0) || !std::isfinite(covariance_scale)) {
    why = "covariance_scale must be finite and > 0";
  } else if (batch_threads < 1 || batch_max_retunes < 0) {
    why = "batch_threads must be >= 1 and batch_max_retunes >= 0";
  } else if (!(batch_function_tolerance > 0.0 && batch_function_tolerance < 1.0)) {
    why = "batch_function_tolerance must be in (0, 1)";
  } else if (!(first_position_sigma_m > 0.0) || !(first_yaw_sigma_rad > 0.0) ||
             !std::isfinite(first_position_sigma_m) || !std::isfinite(first_yaw_sigma_rad)) {
    why = "first_position_sigma_m and first_yaw_sigma_rad must be finite and > 0";
  } else if (!(no_vo_sigma_mps >= 0.0) || !std::isfinite(no_vo_sigma_mps)) {
    why = "no_vo_sigma_mps must be finite and >= 0";
  } else if (!(height_walk_sigma_m > 0.0) || !std::isfinite(height_walk_sigma_m)) {
    why = "height_walk_sigma_m must be finite and > 0";
  } else if (!std::isfinite(height_floor_m)) {
    why = "height_floor_m must be finite";
  } else if (!(max_output_sigma_m >= 0.0) || !std::isfinite(max_output_sigma_m)) {
    why = "max_output_sigma_m must be finite and >= 0";
  }
  if (why == nullptr) return true;
  if (error) *error = std::string("SmootherOptions: ") + why;
  return false;
}

// --- WindowSmoother -----------------------------------------------------------------

WindowSmoother::WindowSmoother(const SmootherOptions& options,
                               const FactorConfig& factors,
                               std::map<std::string, factors::TagMount> mounts)
    : options_(options),
      core_(std::make_unique<GraphCore>(options, factors, std::move(mounts), true)) {}

WindowSmoother::~WindowSmoother() = default;

std::optional<NodeEstimate> WindowSmoother::Update(const NodeInput& input) {
  if (!core_->AddNode(input)) return std::nullopt;
  SolveOptions solve;
  // While the agent initialises (heading unknown, far from the solution) the warm
  // start is poor: more iterations (init_max_iterations) until it is known.
  solve.max_iterations = core_->Initialised(input.agent)
                             ? options_.max_iterations
                             : std::max(options_.max_iterations, options_.init_max_iterations);
  solve.function_tolerance = options_.function_tolerance;
  solve.max_time_s = options_.max_solve_time_s;
  // The window is block-tridiagonal per agent: a sparse Cholesky costs O(nodes), a
  // dense QR O(nodes^3) (5 ms an iteration at 60 nodes).
  solve.linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  solve.sparse_library = ceres::SUITE_SPARSE;
  solve.warm_trust_region = options_.carry_trust_region;
  core_->Solve(solve);
  core_->Retune();  // self-tuned noise models: from the window's newest errors
  if (options_.newest_covariance) core_->UpdateNewestCovariance(input.agent);
  std::optional<NodeEstimate> newest = core_->Newest(input.agent);
  if (newest && newest->cov) *newest->cov *= options_.covariance_scale;
  if (newest && newest->cov && options_.max_output_sigma_m > 0.0) {
    // Undetermined (a first node on one range, dead reckoning past its uncertainty): the
    // largest (x, y) std over the bound; withheld and counted, not returned.
    const Eigen::Matrix2d cov_xy = newest->cov->topLeftCorner<2, 2>();
    const double largest =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov_xy, Eigen::EigenvaluesOnly)
            .eigenvalues()
            .maxCoeff();
    if (!(largest <= options_.max_output_sigma_m * options_.max_output_sigma_m)) {
      ++core_->stats().withheld;
      newest.reset();
    }
  }
  // The initialisation guard reads the newest covariance; without it there is none
  // (holding nodes for init_max_s would then marginalise them all at once).
  core_->MarginalizeOld(options_.lag_s, options_.max_nodes, options_.init_yaw_sigma_rad,
                        options_.newest_covariance ? options_.init_max_s : 0.0);
  return newest;
}

std::vector<NodeEstimate> WindowSmoother::Window() const { return core_->AllNodes(); }

std::optional<NodeEstimate> WindowSmoother::Newest(const std::string& agent) const {
  std::optional<NodeEstimate> newest = core_->Newest(agent);
  if (newest && newest->cov) *newest->cov *= options_.covariance_scale;
  return newest;
}

void WindowSmoother::Finish() {
  if (finished_) return;
  finished_ = true;
  core_->CountHeld();
}

const SmootherStats& WindowSmoother::stats() const { return core_->stats(); }

// --- AgentWindows -------------------------------------------------------------------

AgentWindows::AgentWindows(const SmootherOptions& options,
                           const FactorConfig& factors,
                           std::map<std::string, factors::TagMount> mounts,
                           bool joint)
    : options_(options), factors_(factors), mounts_(std::move(mounts)), joint_(joint) {}

std::optional<NodeEstimate> AgentWindows::Update(const NodeInput& input) {
  std::unique_ptr<WindowSmoother>& window = windows_[joint_ ? "" : input.agent];
  if (!window) window = std::make_unique<WindowSmoother>(options_, factors_, mounts_);
  return window->Update(input);
}

void AgentWindows::Finish() {
  for (auto& [key, window] : windows_) window->Finish();
}

SmootherStats AgentWindows::stats() const {
  SmootherStats total;
  for (const auto& [key, window] : windows_) Accumulate(window->stats(), &total);
  return total;
}

void Accumulate(const SmootherStats& stats, SmootherStats* total) {
  total->nodes += stats.nodes;
  total->rejected_inputs += stats.rejected_inputs;
  total->restarts += stats.restarts;
  total->withheld += stats.withheld;
  total->marginalised += stats.marginalised;
  for (const auto& [type, n] : stats.factors) total->factors[type] += n;
  for (const auto& [type, n] : stats.rejected) total->rejected[type] += n;
  for (const auto& [name, value] : stats.tuned) total->tuned[name] = value;
  total->solves += stats.solves;
  total->unusable_solves += stats.unusable_solves;
  total->iterations += stats.iterations;
}

// --- BatchSmoother ------------------------------------------------------------------

BatchSmoother::BatchSmoother(const SmootherOptions& options,
                             const FactorConfig& factors,
                             std::map<std::string, factors::TagMount> mounts)
    : options_(options),
      core_(std::make_unique<GraphCore>(options, factors, std::move(mounts), false)) {}

BatchSmoother::~BatchSmoother() = default;

bool BatchSmoother::Update(const NodeInput& input) { return core_->AddNode(input); }

std::vector<NodeEstimate> BatchSmoother::Estimate() {
  SolveOptions solve;
  solve.max_iterations = options_.batch_max_iterations;
  solve.linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  solve.sparse_library = ceres::SUITE_SPARSE;
  solve.threads = options_.batch_threads;
  solve.function_tolerance = options_.batch_function_tolerance;
  solve.warm_trust_region = options_.batch_carry_trust_region;
  const auto start = std::chrono::steady_clock::now();
  if (core_->stats().solves == 0) {  // the first solve only
    core_->CountHeld();
    core_->AlignInitialGuesses();
  }
  SolveSummary summary = core_->Solve(solve);
  // Self-tuned noise models: fit to the errors at the solution, solve again, until they
  // settle (Pfeifer et al. 2019's alternation).
  int retunes = 0;
  while (retunes < options_.batch_max_retunes && core_->Retune()) {
    summary = core_->Solve(solve);
    ++retunes;
  }
  // Outliers (factors over their outlier_chi2 at the solution, e.g. NLoS ranges) out,
  // then solve again from there.
  const int outliers = core_->RejectOutliers();
  if (outliers > 0) summary = core_->Solve(solve);
  last_solve_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  LOG(INFO) << "batch smoother: " << core_->stats().nodes << " nodes, "
            << core_->graph().NumFactors() << " factors, " << summary.iterations << " iterations, "
            << retunes << " noise re-estimates, " << outliers << " outliers removed, cost "
            << summary.initial_cost << " -> " << summary.final_cost << " in " << last_solve_s_
            << " s (" << summary.message << ")";
  std::vector<NodeEstimate> out = core_->AllNodes();
  if (options_.batch_covariances) {
    std::vector<StateKey> keys;
    for (const NodeEstimate& e : out) keys.push_back(StateKey::Pose(e.agent, e.t_ns));
    const std::map<StateKey, Eigen::MatrixXd> cov = core_->graph().SparseCovariances(keys);
    for (NodeEstimate& e : out) {
      const auto it = cov.find(StateKey::Pose(e.agent, e.t_ns));
      if (it != cov.end()) e.cov = Eigen::Matrix3d(it->second * options_.covariance_scale);
    }
  }
  return out;
}

const SmootherStats& BatchSmoother::stats() const { return core_->stats(); }

factors::TagMount TagMountOf(const RecordingMeta& meta) {
  factors::TagMount mount;
  mount.tag_height_m = meta.tag_height_m.value_or(kUnknownTagHeightGuessM);
  mount.p_b_tag = meta.p_b_tag;
  mount.height_state = !meta.tag_height_m || meta.tag_height_sigma_m.has_value();
  mount.height_sigma_m = meta.tag_height_sigma_m.value_or(0.0);
  return mount;
}

std::map<std::string, factors::TagMount> TagMounts(const RecordingMeta& meta,
                                                   const std::vector<std::string>& agents) {
  std::map<std::string, factors::TagMount> mounts = {{kEveryOtherAgent, TagMountOf(meta)}};
  for (const std::string& agent : agents) mounts[agent] = TagMountOf(meta);
  return mounts;
}

bool WindowFusesImu(const factors::TagMount& mount) {
  return !mount.height_state || mount.height_sigma_m > 0.0;
}

Trajectories ToTrajectories(const std::vector<NodeEstimate>& estimates) {
  Trajectories out;
  for (const NodeEstimate& e : estimates) {
    Trajectory& trajectory = out[e.agent];
    trajectory.agent = e.agent;
    if (!trajectory.points.empty() && e.t_ns <= trajectory.points.back().t_ns) continue;
    TrajectoryPoint point = MakePlanarPoint(e.t_ns, e.x, e.y, e.z, e.yaw);
    if (e.cov) point.cov_xy = e.cov->topLeftCorner<2, 2>();
    trajectory.points.push_back(std::move(point));
  }
  return out;
}

}  // namespace rovar::graph
