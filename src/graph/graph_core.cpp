#include "graph/graph_core.hpp"

#include <glog/logging.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "factors/height_walk_factor.hpp"
#include "factors/marginal_prior.hpp"
#include "rovar/error.hpp"

namespace rovar::graph {
namespace {

// How far a tag height may read below the floor before the floor factor holds it (m):
// the floor's unevenness and the GT's own error (NTU VIRAL's drone starts at -0.04 m).
constexpr double kFloorSigmaM = 0.05;

// The states a node may have besides its pose (marginalised with it).
constexpr StateKind kNodeStates[] = {StateKind::kHeight, StateKind::kTilt, StateKind::kVelocity,
                                     StateKind::kGyroBias, StateKind::kAccBias};

bool FiniteInput(const NodeInput& input) {
  for (const rf::RangeObs& r : input.ranges) {
    if (!std::isfinite(r.range_m) || !r.p_w_anchor.allFinite() || !r.offset_w.allFinite()) {
      return false;
    }
  }
  if (input.fix_xy && !input.fix_xy->allFinite()) return false;
  if (input.fix_z && !std::isfinite(*input.fix_z)) return false;
  if (input.vo) {
    const vo::VoFeatures& f = *input.vo;
    if (!std::isfinite(f.dx) || !std::isfinite(f.dy) || !std::isfinite(f.dyaw)) return false;
  }
  for (const PeerRange& p : input.peer_ranges) {
    if (!std::isfinite(p.range_m)) return false;
  }
  for (const ImuSample& s : input.imu) {
    if (!s.acc.allFinite() || !s.gyro.allFinite() || s.t_ns > input.t_ns) return false;
  }
  if (input.prior && (!input.prior->mean.allFinite() || !input.prior->cov.allFinite())) {
    return false;
  }
  return std::isfinite(input.weights.a_rf) && std::isfinite(input.weights.a_vo);
}

// A prior on one variable: r = (x - x0) / sigma.
ceres::CostFunction* DiagonalPrior(const StateKey& key,
                                   const double* x0,
                                   const std::vector<double>& sigma) {
  const int n = key.Size();
  std::vector<bool> is_angle;
  for (int i = 0; i < n; ++i) is_angle.push_back(key.IsAngle(i));
  return factors::MarginalPrior::Diagonal(Eigen::Map<const Eigen::VectorXd>(x0, n),
                                          Eigen::Map<const Eigen::VectorXd>(sigma.data(), n),
                                          is_angle)
      .release();
}

}  // namespace

GraphCore::GraphCore(const SmootherOptions& options,
                     const FactorConfig& config,
                     std::map<std::string, factors::TagMount> mounts,
                     bool fast_removal)
    : options_(options), mounts_(std::move(mounts)), graph_(fast_removal), sliding_(fast_removal) {
  std::string error;
  if (!options_.IsValid(&error)) throw DataError(error);
  for (const auto& [name, params] : config.factors) {
    builders_.emplace_back(name, MakeFactorBuilder(name, params));
  }
}

std::array<double, 3> GraphCore::InitialGuess(const NodeInput& input,
                                              const AgentState& agent,
                                              bool fresh) const {
  if (fresh) {
    std::array<double, 3> x{0.0, 0.0, 0.0};
    if (input.fix_xy) {
      x[0] = input.fix_xy->x();
      x[1] = input.fix_xy->y();
    } else if (input.prior) {
      x[0] = input.prior->mean.x();
      x[1] = input.prior->mean.y();
    } else if (!input.ranges.empty()) {
      // No fix (e.g. one range an epoch): on the nearest anchor's range circle at the
      // tag height, on its +x side (never on the anchor itself: the range has no
      // derivative there).
      const auto nearest = std::min_element(
          input.ranges.begin(), input.ranges.end(),
          [](const rf::RangeObs& a, const rf::RangeObs& b) { return a.range_m < b.range_m; });
      const double dz = Mount(input.agent).tag_height_m - nearest->p_w_anchor.z();
      const double horizontal =
          std::sqrt(std::max(nearest->range_m * nearest->range_m - dz * dz, 0.0));
      x[0] = nearest->p_w_anchor.x() + std::max(horizontal, 0.1);
      x[1] = nearest->p_w_anchor.y();
    }
    return x;
  }
  const double* prev = graph_.Value(StateKey::Pose(input.agent, agent.node_times.back()));
  std::array<double, 3> x{prev[0], prev[1], prev[2]};
  if (input.HasOdometry()) {
    const double c = std::cos(prev[2]), s = std::sin(prev[2]);
    x[0] += c * input.vo->dx - s * input.vo->dy;
    x[1] += s * input.vo->dx + c * input.vo->dy;
    x[2] = factors::NormalizeAngle(prev[2] + input.vo->dyaw);
  } else if (StartsAtFix(input)) {
    x[0] = input.fix_xy->x();
    x[1] = input.fix_xy->y();
  } else if (agent.node_times.size() >= 2) {
    // Constant velocity from the last two nodes.
    const int64_t t1 = agent.node_times.back();
    const int64_t t0 = agent.node_times[agent.node_times.size() - 2];
    const double* p0 = graph_.Value(StateKey::Pose(input.agent, t0));
    const double ratio = static_cast<double>(input.t_ns - t1) / static_cast<double>(t1 - t0);
    x[0] += std::clamp(ratio, 0.0, 10.0) * (prev[0] - p0[0]);
    x[1] += std::clamp(ratio, 0.0, 10.0) * (prev[1] - p0[1]);
  }
  return x;
}

bool GraphCore::StartsAtFix(const NodeInput& input) const {
  return !sliding_ && input.fix_xy && !input.HasOdometry();
}

Eigen::Matrix4d GraphCore::PredictionNoise(const NodeInput& input, int64_t dt_ns) const {
  const double dt = static_cast<double>(dt_ns) * 1e-9;
  double sigma_xy, sigma_yaw;
  if (input.HasOdometry()) {
    sigma_xy = 0.05 + 0.1 * input.vo->r_m;
    sigma_yaw = 0.02 + 0.1 * std::abs(input.vo->dyaw);
  } else {
    sigma_xy = options_.no_vo_sigma_mps * dt + 0.05;
    sigma_yaw = 0.5 * dt + 0.02;
  }
  const double var_z = Mount(input.agent).height_state
                           ? options_.height_walk_sigma_m * options_.height_walk_sigma_m * dt
                           : 0.0;
  return Eigen::Vector4d(sigma_xy * sigma_xy, sigma_xy * sigma_xy, sigma_yaw * sigma_yaw, var_z)
      .asDiagonal();
}

void GraphCore::AddHeight(const NodeInput& input, const AgentState& agent, bool first) {
  const factors::TagMount mount = Mount(input.agent);
  if (!mount.height_state) return;
  const StateKey key = StateKey::Height(input.agent, input.t_ns);
  const size_t n = agent.node_times.size();
  const std::optional<StateKey> previous =
      first ? std::nullopt : std::optional(StateKey::Height(input.agent, agent.node_times[n - 2]));
  double z0 = mount.tag_height_m;
  if (input.fix_z && (!previous || !sliding_)) {
    z0 = *input.fix_z;  // (the batch's previous node is a guess too)
  } else if (previous) {
    // Moved by the odometry's height change where it gives one.
    const bool climbed = input.HasOdometry() && input.vo->dz;
    z0 = graph_.Value(*previous)[0] + (climbed ? *input.vo->dz : 0.0);
  }
  // The floor: the configured one, or the lowest anchor's z where that is lower (an
  // anchor is never under the floor: the frame's floor is not at the configured z).
  for (const rf::RangeObs& r : input.ranges) {
    lowest_anchor_z_ = std::min(lowest_anchor_z_, r.p_w_anchor.z());
  }
  const double floor_z = std::min(options_.height_floor_m, lowest_anchor_z_);
  z0 = std::max(z0, floor_z);
  graph_.AddVariable(key, &z0);
  const auto add = [&](const char* type, ceres::CostFunction* cost, std::vector<StateKey> keys) {
    graph_.AddFactor(type, cost, nullptr, keys);
    ++stats_.factors[type];
  };
  if (mount.height_sigma_m > 0.0) {
    add("height_prior", DiagonalPrior(key, &mount.tag_height_m, {mount.height_sigma_m}), {key});
  } else if (first) {
    add("first_height_prior", DiagonalPrior(key, &z0, {options_.first_position_sigma_m}), {key});
  }
  add("height_floor", factors::HeightFloorFactor::Create(floor_z, kFloorSigmaM), {key});
  if (previous) {
    const double dt = static_cast<double>(input.t_ns - previous->t_ns) * 1e-9;
    add("height_walk", factors::HeightWalkFactor::Create(dt, options_.height_walk_sigma_m),
        {*previous, key});
  }
}

bool GraphCore::AddNode(const NodeInput& input) {
  AgentState& agent = agents_[input.agent];
  if ((agent.started && input.t_ns <= agent.last_t_ns) || !FiniteInput(input) ||
      !std::isfinite(input.weights.a_rf)) {
    ++stats_.rejected_inputs;
    VLOG(1) << "graph: input of " << input.agent << " at " << input.t_ns << " ns rejected";
    return false;
  }
  // A restart (the previous node is past the dead-reckoning horizon) starts the agent
  // afresh, as its first node: from the fix, with the first-pose prior, heading unknown.
  const bool restart = input.restart && agent.started;
  if (restart) {
    agent.initialised = false;
    agent.steered = false;
    agent.newest_cov.reset();
    ++stats_.restarts;
  }
  const bool first = !agent.started || restart;  // (node_times empty exactly when not started)
  const std::array<double, 3> x0 = InitialGuess(input, agent, first);
  const StateKey key = StateKey::Pose(input.agent, input.t_ns);
  predicted_cov_.reset();
  if (agent.newest_cov && !agent.node_times.empty()) {
    predicted_cov_ =
        *agent.newest_cov + PredictionNoise(input, input.t_ns - agent.node_times.back());
  }
  graph_.AddVariable(key, x0.data());
  if (first) agent.first_t_ns = input.t_ns;
  agent.steered = agent.steered || input.HasOdometry() || !input.imu.empty() ||
                  !Mount(input.agent).p_b_tag.head<2>().isZero();
  if (input.fix_xy) agent.fixes.emplace_back(input.t_ns, *input.fix_xy);
  agent.node_times.push_back(input.t_ns);
  agent.last_t_ns = input.t_ns;
  agent.started = true;
  ++stats_.nodes;
  AddHeight(input, agent, first);
  if (first) {
    graph_.AddFactor("first_pose_prior",
                     DiagonalPrior(key, x0.data(),
                                   {options_.first_position_sigma_m,
                                    options_.first_position_sigma_m, options_.first_yaw_sigma_rad}),
                     nullptr, {key});
    ++stats_.factors["first_pose_prior"];
  }
  input_ = &input;
  added_.clear();
  for (auto& [name, builder] : builders_) builder->Build(*this);
  input_ = nullptr;
  return true;
}

void GraphCore::MarginalizeOld(double lag_s,
                               int max_nodes,
                               double init_yaw_sigma_rad,
                               double init_max_s) {
  const int64_t lag_ns = static_cast<int64_t>(std::llround(lag_s * 1e9));
  for (auto& [name, agent] : agents_) {
    if (!agent.initialised && !agent.node_times.empty()) {
      const bool yaw_known =
          agent.newest_cov && (*agent.newest_cov)(2, 2) <= init_yaw_sigma_rad * init_yaw_sigma_rad;
      const bool too_long = agent.node_times.back() - agent.first_t_ns >
                            static_cast<int64_t>(std::llround(init_max_s * 1e9));
      agent.initialised = yaw_known || too_long;
      if (!agent.initialised && agent.steered) continue;  // held until the heading is known
    }
    while (agent.node_times.size() > 1) {
      const int64_t oldest = agent.node_times.front();
      const bool too_old = agent.node_times.back() - oldest > lag_ns;
      const bool too_many = max_nodes > 0 && static_cast<int>(agent.node_times.size()) > max_nodes;
      if (!too_old && !too_many) break;
      graph_.Marginalize(StateKey::Pose(name, oldest));
      for (StateKind kind : kNodeStates) {
        const StateKey state{kind, name, oldest};
        if (graph_.Has(state)) graph_.Marginalize(state);
      }
      agent.node_times.pop_front();
      ++stats_.marginalised;
    }
    while (!agent.fixes.empty() && !agent.node_times.empty() &&
           agent.fixes.front().first < agent.node_times.front()) {
      agent.fixes.pop_front();
    }
  }
}

SolveSummary GraphCore::Solve(const SolveOptions& options) {
  const SolveSummary summary = graph_.Solve(options);
  ++stats_.solves;
  stats_.iterations += summary.iterations;
  if (!summary.usable) {
    ++stats_.unusable_solves;
    LOG_EVERY_N(WARNING, 100) << "graph: solve not usable: " << summary.message;
  }
  // Keep yaws in (-pi, pi].
  for (auto& [name, agent] : agents_) {
    for (int64_t t : agent.node_times) {
      double* x = graph_.MutableValue(StateKey::Pose(name, t));
      x[2] = factors::NormalizeAngle(x[2]);
    }
  }
  return summary;
}

bool GraphCore::Retune() {
  bool changed = false;
  for (auto& [name, builder] : builders_) changed = builder->Retune(*this) || changed;
  return changed;
}

void GraphCore::CountHeld() {
  for (const auto& [name, builder] : builders_) {
    if (const int held = builder->Held(); held > 0) stats_.rejected[name] += held;
  }
}

int GraphCore::RejectOutliers() {
  const std::map<std::string, int> removed = graph_.RemoveOutliers();
  int total = 0;
  for (const auto& [type, n] : removed) {
    stats_.rejected[type] += n;
    stats_.factors[type] -= n;
    total += n;
  }
  return total;
}

void GraphCore::UpdateNewestCovariance(const std::string& agent) {
  AgentState& state = agents_[agent];
  if (state.node_times.empty()) return;
  std::vector<StateKey> keys = {StateKey::Pose(agent, state.node_times.back())};
  if (const std::optional<StateKey> height = Height(keys[0])) keys.push_back(*height);
  const std::optional<Eigen::MatrixXd> cov = graph_.DenseCovariance(keys);
  state.newest_cov.reset();
  if (cov) {
    state.newest_cov = Eigen::Matrix4d::Zero();
    state.newest_cov->topLeftCorner(cov->rows(), cov->cols()) = *cov;
  }
}

NodeEstimate GraphCore::Estimate(const std::string& agent, int64_t t_ns) const {
  const double* x = graph_.Value(StateKey::Pose(agent, t_ns));
  NodeEstimate e;
  e.agent = agent;
  e.t_ns = t_ns;
  e.x = x[0];
  e.y = x[1];
  e.yaw = x[2];
  const std::optional<StateKey> height = Height(StateKey::Pose(agent, t_ns));
  e.z = height ? graph_.Value(*height)[0] : Mount(agent).tag_height_m;
  return e;
}

int GraphCore::AlignInitialGuesses() {
  int aligned = 0;
  for (auto& [name, agent] : agents_) {
    std::vector<Eigen::Vector2d> from, to;
    for (const auto& [t, fix] : agent.fixes) {
      if (!graph_.Has(StateKey::Pose(name, t))) continue;
      const double* x = graph_.Value(StateKey::Pose(name, t));
      from.emplace_back(x[0], x[1]);
      to.push_back(fix);
    }
    if (from.size() < 10) continue;
    Eigen::Vector2d mean_from = Eigen::Vector2d::Zero(), mean_to = Eigen::Vector2d::Zero();
    for (size_t i = 0; i < from.size(); ++i) {
      mean_from += from[i];
      mean_to += to[i];
    }
    mean_from /= static_cast<double>(from.size());
    mean_to /= static_cast<double>(to.size());
    double spread = 0.0, sxx = 0.0, sxy = 0.0;  // 2-D Umeyama without scale
    for (size_t i = 0; i < from.size(); ++i) {
      const Eigen::Vector2d a = from[i] - mean_from, b = to[i] - mean_to;
      spread = std::max(spread, b.norm());
      sxx += a.dot(b);
      sxy += a.x() * b.y() - a.y() * b.x();
    }
    if (spread < 1.0) continue;  // under ~2 m of travel: no heading to fit
    const double theta = std::atan2(sxy, sxx);
    const Eigen::Rotation2Dd R(theta);
    for (int64_t t : agent.node_times) {
      double* x = graph_.MutableValue(StateKey::Pose(name, t));
      const Eigen::Vector2d p = R * (Eigen::Vector2d(x[0], x[1]) - mean_from) + mean_to;
      x[0] = p.x();
      x[1] = p.y();
      x[2] = factors::NormalizeAngle(x[2] + theta);
      if (graph_.Has(StateKey{StateKind::kVelocity, name, t})) {
        double* v = graph_.MutableValue(StateKey{StateKind::kVelocity, name, t});
        const Eigen::Vector2d v_xy = R * Eigen::Vector2d(v[0], v[1]);
        v[0] = v_xy.x();
        v[1] = v_xy.y();
      }
    }
    ++aligned;
  }
  for (const auto& [name, agent] : agents_) {
    if (!agent.node_times.empty() &&
        graph_.Has(StateKey{StateKind::kVelocity, name, agent.node_times.back()})) {
      AlignInertialHeading(name, agent);
    }
  }
  return aligned;
}

void GraphCore::AlignInertialHeading(const std::string& name, const AgentState& agent) {
  // Velocities: central differences of the position guesses over kBaselineS each side.
  constexpr double kBaselineS = 0.25;
  const std::deque<int64_t>& times = agent.node_times;
  const auto position = [&](int64_t t) {
    const double* x = graph_.Value(StateKey::Pose(name, t));
    const std::optional<StateKey> z = Height(StateKey::Pose(name, t));
    return Eigen::Vector3d(x[0], x[1], z ? graph_.Value(*z)[0] : Mount(name).tag_height_m);
  };
  const int64_t half = static_cast<int64_t>(kBaselineS * 1e9);
  for (size_t k = 0; k < times.size(); ++k) {
    const StateKey velocity{StateKind::kVelocity, name, times[k]};
    if (!graph_.Has(velocity)) continue;
    const size_t from =
        std::lower_bound(times.begin(), times.end(), times[k] - half) - times.begin();
    const size_t to =
        std::upper_bound(times.begin(), times.end(), times[k] + half) - times.begin() - 1;
    if (to <= from) continue;
    const Eigen::Vector3d v =
        (position(times[to]) - position(times[from])) / ((times[to] - times[from]) * 1e-9);
    std::copy(v.data(), v.data() + 3, graph_.MutableValue(velocity));
  }
  // The heading: the IMU's is dead-reckoned from an unknown start; the offset of kSteps
  // that costs least.
  constexpr int kSteps = 12;
  const auto turn = [&](double angle) {
    for (int64_t t : times) {
      double* x = graph_.MutableValue(StateKey::Pose(name, t));
      x[2] = factors::NormalizeAngle(x[2] + angle);
    }
  };
  double best_cost = graph_.Cost(), best = 0.0, at = 0.0;
  for (int k = 1; k < kSteps; ++k) {
    const double angle = 2.0 * M_PI * k / kSteps;
    turn(angle - at);
    at = angle;
    const double cost = graph_.Cost();
    if (cost < best_cost) {
      best_cost = cost;
      best = angle;
    }
  }
  turn(best - at);
  LOG(INFO) << "graph: " << name << "'s heading offset " << best * 180.0 / M_PI << " deg (cost "
            << best_cost << ")";
}

bool GraphCore::Initialised(const std::string& agent) const {
  const auto it = agents_.find(agent);
  return it != agents_.end() && it->second.initialised;
}

std::optional<NodeEstimate> GraphCore::Newest(const std::string& agent) const {
  const auto it = agents_.find(agent);
  if (it == agents_.end() || it->second.node_times.empty()) return std::nullopt;
  NodeEstimate e = Estimate(agent, it->second.node_times.back());
  if (it->second.newest_cov) e.cov = it->second.newest_cov->topLeftCorner<3, 3>();
  return e;
}

std::vector<NodeEstimate> GraphCore::AllNodes() const {
  std::vector<NodeEstimate> out;
  for (const auto& [name, agent] : agents_) {
    for (int64_t t : agent.node_times) out.push_back(Estimate(name, t));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const NodeEstimate& a, const NodeEstimate& b) { return a.t_ns < b.t_ns; });
  return out;
}

// --- FactorContext ---------------------------------------------------------

const NodeInput& GraphCore::input() const {
  CHECK(input_ != nullptr) << "GraphCore: input() outside a build";
  return *input_;
}

StateKey GraphCore::node() const { return StateKey::Pose(input().agent, input().t_ns); }

std::vector<StateKey> GraphCore::RecentNodes(const std::string& agent, int count) const {
  std::vector<StateKey> out;
  const auto it = agents_.find(agent);
  if (it == agents_.end()) return out;
  const auto& times = it->second.node_times;
  const int n = static_cast<int>(times.size());
  for (int i = std::max(0, n - count); i < n; ++i) out.push_back(StateKey::Pose(agent, times[i]));
  return out;
}

std::optional<StateKey> GraphCore::NodeNear(const std::string& agent,
                                            int64_t t_ns,
                                            int64_t max_dt_ns) const {
  const auto it = agents_.find(agent);
  if (it == agents_.end()) return std::nullopt;
  // node_times is sorted: the nearest is at or just before the first time >= t_ns.
  const std::deque<int64_t>& times = it->second.node_times;
  const auto after = std::lower_bound(times.begin(), times.end(), t_ns);
  std::optional<StateKey> best;
  int64_t best_dt = max_dt_ns + 1;
  const auto consider = [&](std::deque<int64_t>::const_iterator at) {
    const int64_t dt = *at > t_ns ? *at - t_ns : t_ns - *at;
    if (dt < best_dt) {
      best_dt = dt;
      best = StateKey::Pose(agent, *at);
    }
  };
  if (after != times.begin()) consider(std::prev(after));
  if (after != times.end()) consider(after);
  return best;
}

std::optional<std::pair<StateKey, StateKey>> GraphCore::NodesAround(const std::string& agent,
                                                                    int64_t t_ns) const {
  const auto it = agents_.find(agent);
  if (it == agents_.end()) return std::nullopt;
  const std::deque<int64_t>& times = it->second.node_times;
  const auto after = std::upper_bound(times.begin(), times.end(), t_ns);
  if (after == times.begin() || after == times.end()) return std::nullopt;
  return std::make_pair(StateKey::Pose(agent, *std::prev(after)), StateKey::Pose(agent, *after));
}

const double* GraphCore::Value(const StateKey& key) const { return graph_.Value(key); }

bool GraphCore::Has(const StateKey& key) const { return graph_.Has(key); }

void GraphCore::AddState(const StateKey& key, const double* initial) {
  CHECK(key.PerNode() && key.name == input().agent && key.t_ns == input().t_ns)
      << "GraphCore::AddState: " << key << " is not a state of the new node";
  graph_.AddVariable(key, initial);
}

void GraphCore::SetGuess(const StateKey& key, const double* value) {
  CHECK(key.PerNode() && key.name == input().agent && key.t_ns == input().t_ns)
      << "GraphCore::SetGuess: " << key << " is not a state of the new node";
  double* x = graph_.MutableValue(key);
  std::copy(value, value + key.Size(), x);
  if (key.kind == StateKind::kPose && StartsAtFix(input())) {
    x[0] = input().fix_xy->x();
    x[1] = input().fix_xy->y();
  }
}

std::optional<StateKey> GraphCore::Height(const StateKey& pose) const {
  const StateKey key = StateKey::Height(pose.name, pose.t_ns);
  if (pose.kind != StateKind::kPose || !graph_.Has(key)) return std::nullopt;
  return key;
}

std::optional<Eigen::Matrix4d> GraphCore::PredictedCovariance() const { return predicted_cov_; }

factors::TagMount GraphCore::Mount(const std::string& agent) const {
  auto it = mounts_.find(agent);
  if (it == mounts_.end()) it = mounts_.find(kEveryOtherAgent);
  return it == mounts_.end() ? factors::TagMount{} : it->second;
}

StateKey GraphCore::Bias(const StateKey& key, double prior_sigma_m) {
  CHECK(key.kind == StateKind::kRangeBias || key.kind == StateKind::kPeerBias) << key;
  if (!graph_.Has(key)) {
    const double zero = 0.0;
    const char* type = key.kind == StateKind::kRangeBias ? "range_bias_prior" : "peer_bias_prior";
    graph_.AddVariable(key, &zero);
    graph_.AddFactor(type, DiagonalPrior(key, &zero, {prior_sigma_m}), nullptr, {key});
    ++stats_.factors[type];
  }
  return key;
}

void GraphCore::Add(const std::string& type,
                    ceres::CostFunction* cost,
                    std::shared_ptr<ceres::LossFunction> loss,
                    const std::vector<StateKey>& keys,
                    double outlier_chi2) {
  graph_.AddFactor(type, cost, std::move(loss), keys, outlier_chi2);
  ++stats_.factors[type];
  if (!Added(type)) added_.push_back(type);
}

bool GraphCore::Added(const std::string& type) const {
  return std::find(added_.begin(), added_.end(), type) != added_.end();
}

void GraphCore::CountRejected(const std::string& type) { ++stats_.rejected[type]; }

void GraphCore::ReportTuned(const std::string& name, double value) { stats_.tuned[name] = value; }

std::optional<TuningContext::VarianceComponent> GraphCore::Variance(
    const std::set<std::string>& types) const {
  const std::optional<FactorGraph::Redundancy> r = graph_.RedundancyOf(types);
  if (!r) return std::nullopt;
  return VarianceComponent{r->squared_residuals, r->redundancy};
}

void GraphCore::ForEachFactor(const std::string& type, const FactorVisitor& visit) const {
  graph_.ForEachFactor(type, visit);
}

}  // namespace rovar::graph
