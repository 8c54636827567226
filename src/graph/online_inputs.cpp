#include "rovar/graph/online_inputs.hpp"

// The batch path (graph_inputs.cpp) per agent, as a state machine: the epoch grouping of
// rf::GroupEpochs (its rf::EpochGrouper, one range at a time, with the graph's
// NodeEpochs), the epoch node of EpochNodes (graph_inputs.cpp) when an epoch closes, the
// fixed-rate nodes of WithFillNodes decided as soon as the next epoch is known to be far
// enough away, the VO features of ComputeVoFeatures on the agent's samples since its
// previous node, and the inter-agent ranges of the interval.
//
// Why the result equals the batch path in a time-ordered replay: every later push has a
// time >= the clock, so (a) an epoch closed by the clock (clock - first > max_span) could
// not have been joined by a later range either; (b) a fixed-rate node at t decided by
// "the next epoch comes after t + step / 2" uses a lower bound on that epoch's time (the
// open epoch's last range, or the clock); (c) vo::ComputeVoFeatures of an interval
// (t0, t1] depends only on the samples from the last one at or before t0 to the first one
// at or after t1 (interpolation, BodyDeltas steps, keypoint statistics), all held once VO
// has reached t1; the buffer keeps the last sample at or before the previous node, so its
// first sample is at or before t0 (or the stream's first), and the coverage check of
// ComputeVoFeatures against the stream's ends gives the same answer; (d) the IMU samples
// of an interval are all pushed once the IMU has reached its end.

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <set>
#include <utility>

#include "rovar/error.hpp"
#include "rovar/rf/rf_features.hpp"
#include "rovar/vo/vo_features.hpp"

namespace rovar::graph {

OnlineInputSettings OnlineInputSettings::FromMeta(const RecordingMeta& meta) {
  OnlineInputSettings settings;
  settings.tag_height_m = meta.tag_height_m;
  settings.prf_mhz = meta.prf_mhz;
  settings.vo_rate_hz = meta.vo_rate_hz;
  settings.uwb_rate_hz = meta.uwb_rate_hz;
  return settings;
}

bool OnlineInputOptions::IsValid(std::string* error) const {
  const char* why = nullptr;
  if (!std::isfinite(vo_wait_s) || vo_wait_s < 0.0 || vo_wait_s > 60.0) {
    why = "vo_wait_s must be in [0, 60]";
  } else if (!std::isfinite(max_range_m) || !(max_range_m > 0.0)) {
    why = "max_range_m must be finite and > 0";
  } else if (max_messages < 0) {
    why = "max_messages must be >= 0";
  } else if (!std::isfinite(max_ahead_s) || !(max_ahead_s > 0.0) || max_ahead_s > 1e6) {
    why = "max_ahead_s must be in (0, 1e6]";
  } else if (jump_confirmations < 1) {
    why = "jump_confirmations must be >= 1";
  } else if (max_agents < 1) {
    why = "max_agents must be >= 1";
  }
  if (why == nullptr) return true;
  if (error) *error = std::string("OnlineInputOptions: ") + why;
  return false;
}

// The time order of one stream of an agent: its last time and the keys (anchors, peers;
// "" for a stream without keys) seen at that time.
struct OnlineInputs::StreamOrder {
  std::optional<int64_t> last_ns;
  std::set<std::string> keys_at_last;

  void Note(int64_t t_ns, const std::string& key) {
    if (!last_ns || t_ns > *last_ns) keys_at_last.clear();
    last_ns = t_ns;
    keys_at_last.insert(key);
  }
};

struct OnlineInputs::AgentState {
  explicit AgentState(const rf::EpochOptions& epochs) : grouper(epochs), propagator(epochs) {}

  std::string id;
  int index = 0;
  // UWB: the stream's order (the anchors at its last time: duplicates), the open epoch.
  StreamOrder uwb_order;
  rf::EpochGrouper grouper;
  rf::MotionPropagator propagator;
  std::optional<int64_t> last_epoch_ns;  // the last epoch node made (released or not)
  std::deque<NodeInput> epochs;          // closed epoch nodes not yet released
  // VO: the samples from the last one at or before the previous node (or the first).
  StreamOrder vo_order;
  std::vector<VoSample> vo;
  int vo_total = 0;
  int64_t vo_first_ns = 0;
  // IMU: the samples not yet given to a node (with_imu).
  StreamOrder imu_order;
  std::deque<ImuSample> imu;
  // Inter-agent ranges not yet given to a node.
  StreamOrder peer_order;
  std::deque<InterAgentRange> peers;
  // Released nodes.
  std::optional<int64_t> last_node_ns;
  std::optional<int64_t> last_released_epoch_ns;
  int64_t fill_k = 1;         // the next fixed-rate node: last released epoch + fill_k steps
  bool fill_stopped = false;  // at the horizon, until the next epoch
};

OnlineInputs::OnlineInputs(std::vector<Anchor> anchors,
                           const OnlineInputSettings& settings,
                           const GraphInputOptions& options,
                           const OnlineInputOptions& online)
    : options_(options), online_(online), prf_mhz_(settings.prf_mhz) {
  std::string error;
  if (!options_.IsValid(&error) || !online_.IsValid(&error)) throw DataError(error);
  if (anchors.empty()) throw DataError("online inputs: no anchors");
  std::set<std::string> ids;
  for (const Anchor& anchor : anchors) {
    if (!ids.insert(anchor.id).second) {
      throw DataError("online inputs: anchor '" + anchor.id + "' is listed twice");
    }
    if (!anchor.p_w_anchor.allFinite()) {
      throw DataError("online inputs: anchor '" + anchor.id + "' has a non-finite position");
    }
  }
  anchors_.anchors = std::move(anchors);
  multilateration_ = options_.multilateration;
  if (!multilateration_.tag_height_m) multilateration_.tag_height_m = settings.tag_height_m;
  options_.epochs = rf::AtStreamRate(NodeEpochs(options_.epochs), settings.uwb_rate_hz, {},
                                     static_cast<int>(anchors_.anchors.size()));
  vo_wait_ns_ = SecondsToNs(online_.vo_wait_s);
  max_ahead_ns_ = SecondsToNs(online_.max_ahead_s);
  horizon_ns_ = SecondsToNs(options_.horizon_s);
  options_.vo = vo::AtStreamRate(options_.vo, settings.vo_rate_hz);
  vo_gap_ns_ = SecondsToNs(options_.vo.deltas.MaxGapS());
  if (options_.fill_rate_hz > 0.0) {
    fill_step_ns_ = static_cast<int64_t>(std::llround(1e9 / options_.fill_rate_hz));
  }
}

OnlineInputs::~OnlineInputs() = default;

OnlineInputs::AgentState& OnlineInputs::Agent(const std::string& id) {
  auto it = agents_.find(id);
  if (it == agents_.end()) {
    auto state = std::make_unique<AgentState>(options_.epochs);
    state->id = id;
    state->index = static_cast<int>(agent_order_.size());
    agent_order_.push_back(state.get());
    it = agents_.emplace(id, std::move(state)).first;
  }
  return *it->second;
}

bool OnlineInputs::Reject(int* counter, const std::string& message, std::string* why) {
  ++*counter;
  if (static_cast<int>(report_.messages.size()) < online_.max_messages) {
    report_.messages.push_back(message);
  }
  VLOG(1) << "online inputs: " << message;
  if (why) *why = message;
  return false;
}

namespace {

std::string Seconds(int64_t t_ns) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.9f s", NsToSeconds(t_ns));
  return buffer;
}

bool UsableId(const std::string& id) { return !id.empty() && id.size() <= 64; }

bool UsableRange(double range_m, double max_range_m) {
  return std::isfinite(range_m) && range_m > 0.0 && range_m <= max_range_m;
}

bool UsableCoordinate(double value) {
  return std::isfinite(value) && std::abs(value) <= limits::kMaxCoordinateM;
}

bool UsablePositive(const std::optional<double>& value) {
  return !value || (std::isfinite(*value) && *value > 0.0 && *value <= limits::kMaxCirPower);
}

bool UsablePower(const std::optional<double>& value) {
  return !value || (std::isfinite(*value) && *value >= limits::kMinPowerDbm &&
                    *value <= limits::kMaxPowerDbm);
}

bool UsableImu(const ImuSample& s) {
  return s.acc.allFinite() && s.gyro.allFinite() &&
         s.acc.cwiseAbs().maxCoeff() <= limits::kMaxAccelerationMps2 &&
         s.gyro.cwiseAbs().maxCoeff() <= limits::kMaxAngularRateRadps;
}

}  // namespace

bool OnlineInputs::Push(const UwbRange& range, std::string* why) {
  const std::string what =
      "uwb range of '" + range.agent + "' to '" + range.anchor + "' at " + Seconds(range.t_ns);
  if (finished_) return Reject(&report_.invalid, what + ": pushed after Finish()", why);
  if (!UsableId(range.agent) || !UsableId(range.anchor)) {
    return Reject(&report_.invalid, what + ": empty or overlong id", why);
  }
  if (!UsableRange(range.range_m, online_.max_range_m) || !UsablePositive(range.cir_power) ||
      !UsablePositive(range.preamble_count) || !UsablePower(range.rx_power_dbm) ||
      !UsablePower(range.fp_power_dbm)) {
    return Reject(&report_.invalid, what + ": range not in (0, max_range_m] or a bad power", why);
  }
  if (anchors_.FindAnchor(range.anchor) == nullptr) {
    return Reject(&report_.unknown_anchor,
                  what + ": unknown anchor '" + range.anchor + "' (not in the anchor list)", why);
  }
  if (!Admit(range.agent, range.t_ns, what, why)) return false;
  AgentState& agent = Agent(range.agent);
  if (!InOrder(agent.uwb_order, range.t_ns, range.anchor, what, why)) return false;
  agent.uwb_order.Note(range.t_ns, range.anchor);
  ++report_.uwb;
  UwbRange r = range;
  if (!r.rx_power_dbm && r.cir_power && r.preamble_count) {  // as the uwb.csv reader
    r.rx_power_dbm = RxPowerDbm(*r.cir_power, *r.preamble_count, prf_mhz_);
    r.rx_power_derived = true;
  }
  if (std::optional<rf::RangeEpoch> closed = agent.grouper.Add(std::move(r))) {
    CloseEpoch(&agent, std::move(*closed));
  }
  return Accept(range.t_ns);
}

bool OnlineInputs::Push(const VoSample& sample, std::string* why) {
  const std::string what = "vo sample of '" + sample.agent + "' at " + Seconds(sample.t_ns);
  if (finished_) return Reject(&report_.invalid, what + ": pushed after Finish()", why);
  if (!UsableId(sample.agent)) return Reject(&report_.invalid, what + ": empty agent id", why);
  if (!UsableCoordinate(sample.x) || !UsableCoordinate(sample.y) || !std::isfinite(sample.yaw) ||
      std::abs(sample.yaw) > limits::kMaxYawRad || (sample.keypoints < 0 && sample.visual())) {
    return Reject(
        &report_.invalid,
        what + ": pose outside the physical bounds (rovar/limits.hpp) or negative keypoints", why);
  }
  if (!Admit(sample.agent, sample.t_ns, what, why)) return false;
  AgentState& agent = Agent(sample.agent);
  if (!InOrder(agent.vo_order, sample.t_ns, "", what, why)) return false;
  agent.vo_order.Note(sample.t_ns, "");
  if (agent.vo_total == 0) agent.vo_first_ns = sample.t_ns;
  ++agent.vo_total;
  agent.vo.push_back(sample);
  ++report_.vo;
  return Accept(sample.t_ns);
}

bool OnlineInputs::Push(const ImuSample& sample, std::string* why) {
  const std::string what = "imu sample of '" + sample.agent + "' at " + Seconds(sample.t_ns);
  if (finished_) return Reject(&report_.invalid, what + ": pushed after Finish()", why);
  if (!UsableId(sample.agent)) return Reject(&report_.invalid, what + ": empty agent id", why);
  if (!UsableImu(sample)) {
    return Reject(&report_.invalid,
                  what + ": acceleration or rate outside the physical bounds (rovar/limits.hpp)",
                  why);
  }
  if (!Admit(sample.agent, sample.t_ns, what, why)) return false;
  AgentState& agent = Agent(sample.agent);
  if (!InOrder(agent.imu_order, sample.t_ns, "", what, why)) return false;
  if (options_.with_imu && !AfterLastNode(agent, sample.t_ns, what, why)) return false;
  agent.imu_order.Note(sample.t_ns, "");
  if (options_.with_imu) {
    agent.imu.push_back(sample);
    ++report_.inputs.imu_samples;
  }
  ++report_.imu;
  return Accept(sample.t_ns);
}

bool OnlineInputs::Push(const InterAgentRange& range, std::string* why) {
  const std::string what = "inter-agent range of '" + range.agent + "' to '" + range.peer +
                           "' at " + Seconds(range.t_ns);
  if (finished_) return Reject(&report_.invalid, what + ": pushed after Finish()", why);
  if (!UsableId(range.agent) || !UsableId(range.peer) || range.agent == range.peer) {
    return Reject(&report_.invalid, what + ": empty id or peer equals agent", why);
  }
  if (!UsableRange(range.range_m, online_.max_range_m)) {
    return Reject(&report_.invalid, what + ": range not in (0, max_range_m]", why);
  }
  if (!Admit(range.agent, range.t_ns, what, why)) return false;
  AgentState& agent = Agent(range.agent);
  if (!InOrder(agent.peer_order, range.t_ns, range.peer, what, why) ||
      !AfterLastNode(agent, range.t_ns, what, why)) {
    return false;
  }
  agent.peer_order.Note(range.t_ns, range.peer);
  agent.peers.push_back(range);
  ++report_.peer;
  ++report_.inputs.peer_ranges;
  return Accept(range.t_ns);
}

bool OnlineInputs::InOrder(const StreamOrder& order,
                           int64_t t_ns,
                           const std::string& key,
                           const std::string& what,
                           std::string* why) {
  if (!order.last_ns || t_ns > *order.last_ns) return true;
  if (t_ns < *order.last_ns) {
    return Reject(&report_.late, what + ": late (the stream is at " + Seconds(*order.last_ns) + ")",
                  why);
  }
  if (order.keys_at_last.count(key) == 0) return true;
  return Reject(&report_.duplicate, what + ": duplicate", why);
}

bool OnlineInputs::AfterLastNode(const AgentState& agent,
                                 int64_t t_ns,
                                 const std::string& what,
                                 std::string* why) {
  if (!agent.last_node_ns || t_ns > *agent.last_node_ns) return true;
  return Reject(&report_.late,
                what + ": late (the agent's node at " + Seconds(*agent.last_node_ns) + " is out)",
                why);
}

bool OnlineInputs::Accept(int64_t t_ns) {
  clock_ns_ = clock_set_ ? std::max(clock_ns_, t_ns) : t_ns;
  clock_set_ = true;
  Advance();
  return true;
}

bool OnlineInputs::Admit(const std::string& agent,
                         int64_t t_ns,
                         const std::string& what,
                         std::string* why) {
  if (agents_.count(agent) == 0 && static_cast<int>(agents_.size()) >= online_.max_agents) {
    return Reject(&report_.over_agent_cap,
                  what + ": a further agent than max_agents " + std::to_string(online_.max_agents),
                  why);
  }
  if (!clock_set_ || t_ns - clock_ns_ <= max_ahead_ns_) {
    jump_count_ = 0;
    return true;
  }
  // Far ahead: a bad timestamp, or every stream resumed later (a pause, a clock reset).
  if (jump_count_ > 0 && t_ns >= jump_first_ns_ && t_ns - jump_first_ns_ <= max_ahead_ns_) {
    ++jump_count_;
  } else {
    jump_first_ns_ = t_ns;
    jump_count_ = 1;
  }
  if (jump_count_ >= online_.jump_confirmations) {
    jump_count_ = 0;
    ++report_.clock_jumps;
    LOG(WARNING) << "online inputs: the clock jumps from " << Seconds(clock_ns_) << " to "
                 << Seconds(t_ns) << " (" << online_.jump_confirmations
                 << " measurements in a row that far ahead)";
    return true;
  }
  return Reject(&report_.ahead,
                what + ": " + Seconds(t_ns - clock_ns_) + " ahead of the clock at " +
                    Seconds(clock_ns_) + " (more than max_ahead_s)",
                why);
}

// The epoch node of graph_inputs.cpp's EpochNodes.
void OnlineInputs::CloseEpoch(AgentState* agent, rf::RangeEpoch epoch) {
  if (agent->last_epoch_ns && epoch.t_ns <= *agent->last_epoch_ns) return;  // repeated time
  if (agent->last_node_ns && epoch.t_ns <= *agent->last_node_ns) {
    ++report_.late_epochs;
    VLOG(1) << "online inputs: epoch of '" << agent->id << "' at " << Seconds(epoch.t_ns)
            << " is not after its last node; dropped";
    return;
  }
  NodeInput node = MakeEpochNode(anchors_, epoch, options_, multilateration_, &agent->propagator,
                                 &report_.inputs);
  agent->last_epoch_ns = epoch.t_ns;
  agent->epochs.push_back(std::move(node));
}

void OnlineInputs::Advance() {
  for (AgentState* agent : agent_order_) {
    std::optional<rf::RangeEpoch> closed =
        finished_ ? agent->grouper.Close() : agent->grouper.CloseBefore(clock_ns_);
    if (closed) CloseEpoch(agent, std::move(*closed));
    Release(agent);
    Trim(agent);
  }
}

// Releases the agent's complete nodes in time order: fixed-rate nodes while the next
// epoch is far enough away (WithFillNodes), then the next epoch node once VO (and the IMU)
// is there.
void OnlineInputs::Release(AgentState* agent) {
  bool fills = fill_step_ns_ > 0 && !agent->fill_stopped;
  while (true) {
    if (fills && agent->last_released_epoch_ns) {
      int64_t t = 0;
      const Fill fill = NextFill(agent, &t);
      if (fill == Fill::kWait) return;
      if (fill == Fill::kSkip) continue;
      if (fill == Fill::kEmit) {
        NodeInput node;
        node.agent = agent->id;
        node.t_ns = t;
        Emit(agent, std::move(node));
        continue;
      }
      fills = false;
    }
    if (agent->epochs.empty()) break;
    const int64_t t = agent->epochs.front().t_ns;
    if (Waits(agent, t, /*vo=*/true)) return;
    NodeInput node = std::move(agent->epochs.front());
    agent->epochs.pop_front();
    agent->last_released_epoch_ns = t;
    agent->fill_k = 1;
    agent->fill_stopped = false;
    fills = fill_step_ns_ > 0;
    Emit(agent, std::move(node));
  }
}

// The fixed-rate node at the last released epoch + fill_k steps, as far as the streams
// decide it (WithFillNodes' rules).
OnlineInputs::Fill OnlineInputs::NextFill(AgentState* agent, int64_t* t_out) {
  const int64_t step = fill_step_ns_;
  const int64_t from = *agent->last_released_epoch_ns;
  const int64_t t = from + agent->fill_k * step;
  // Is the next epoch node after t + step / 2 (the batch condition `to - t > step / 2`)?
  // Without an epoch any more (finished) it is: the trailing fill of the batch path.
  if (!agent->epochs.empty()) {
    if (agent->epochs.front().t_ns - t <= step / 2) return Fill::kNone;
  } else if (!finished_) {
    // A lower bound on the next epoch's time: the open epoch ends at or after its last
    // range; without one, every later range comes at or after the clock.
    const auto& open = agent->grouper.open();
    if ((open ? open->t_ns : clock_ns_) - t <= step / 2) return Fill::kWait;
  }
  if (t - from > horizon_ns_) {  // dead reckoning too long: none until the next epoch
    ++report_.inputs.fill_horizon_stops;
    agent->fill_stopped = true;
    return Fill::kNone;
  }
  if (agent->vo_total == 0 || t < agent->vo_first_ns) {  // before VO starts: none
    ++agent->fill_k;
    return agent->vo_total == 0 && agent->epochs.empty() && finished_ ? Fill::kNone : Fill::kSkip;
  }
  // VO must cover t (batch: t <= the stream's end); with no later epoch known, also run on
  // past the last epoch + 1.5 steps (the batch rule after the last epoch).
  const int64_t need = agent->epochs.empty() ? std::max(t, from + step + step / 2 + 1) : t;
  if (agent->vo.back().t_ns >= need) {
    if (vo::VoResumeTime(agent->vo, t, vo_gap_ns_) > t) {  // in a VO gap: none
      ++agent->fill_k;
      return Fill::kSkip;
    }
    if (Waits(agent, t, /*vo=*/false)) return Fill::kWait;  // for the IMU
    ++report_.inputs.fill_nodes;
    ++agent->fill_k;
    *t_out = t;
    return Fill::kEmit;
  }
  if (finished_) {  // VO ended before t: no more fixed-rate nodes before the next epoch
    if (agent->epochs.empty()) return Fill::kNone;
    ++agent->fill_k;
    return Fill::kSkip;
  }
  if (clock_ns_ - need > vo_wait_ns_) {  // VO stopped: give this node up
    ++report_.fill_skipped;
    ++agent->fill_k;
    return Fill::kSkip;
  }
  return Fill::kWait;  // for VO
}

bool OnlineInputs::Waits(AgentState* agent, int64_t t, bool vo) {
  const bool vo_short = vo && agent->vo_total > 0 && agent->vo.back().t_ns < t;
  const bool imu_short =
      options_.with_imu && agent->imu_order.last_ns && *agent->imu_order.last_ns < t;
  if (!vo_short && !imu_short) return false;
  if (!finished_ && clock_ns_ - t <= vo_wait_ns_) return true;
  report_.vo_timeouts += vo_short;
  report_.imu_timeouts += imu_short;
  return false;
}

// A complete node: its VO interval from the agent's previous node, its inter-agent ranges.
void OnlineInputs::Emit(AgentState* agent, NodeInput node) {
  if (agent->last_node_ns && node.t_ns <= *agent->last_node_ns) {
    // Not reachable by the rules above; never an abort on data: dropped and counted.
    ++report_.late_epochs;
    LOG(ERROR) << "online inputs: node of " << agent->id << " at " << Seconds(node.t_ns)
               << " not after its last at " << Seconds(*agent->last_node_ns) << "; dropped";
    return;
  }
  if (agent->last_node_ns && node.t_ns - *agent->last_node_ns > horizon_ns_) {
    node.restart = true;  // as MarkRestarts (graph_inputs.cpp)
    ++report_.inputs.restarts;
  }
  if (agent->last_node_ns && agent->vo_total > 0) {
    const std::vector<vo::VoFeatures> features =
        vo::ComputeVoFeatures(agent->vo, {*agent->last_node_ns, node.t_ns}, options_.vo);
    if (features.size() == 1 && features[0].valid) {
      node.vo = features[0];
      ++report_.inputs.vo_intervals;
      report_.inputs.vo_resets += features[0].reset;
    }
  }
  // IMU samples in (previous node, node]; before the agent's first node: to it.
  while (!agent->imu.empty() && agent->imu.front().t_ns <= node.t_ns) {
    node.imu.push_back(std::move(agent->imu.front()));
    agent->imu.pop_front();
  }
  // Inter-agent ranges in (previous node, node]; before the agent's first node: unused.
  while (!agent->peers.empty() && agent->peers.front().t_ns <= node.t_ns) {
    const InterAgentRange& r = agent->peers.front();
    if (!agent->last_node_ns && r.t_ns < node.t_ns) {
      ++report_.inputs.peer_ranges_unused;
    } else {
      node.peer_ranges.push_back({r.peer, r.t_ns, r.range_m});
    }
    agent->peers.pop_front();
  }
  agent->last_node_ns = node.t_ns;
  ready_order_.push_back(agent->index);
  ready_.push_back(std::move(node));
}

// Drops the VO samples no later interval needs: those before the last one at or before
// the next interval's start (the last node, or before the agent's first node a lower bound
// on its time), and the inter-agent ranges that can only be unused.
void OnlineInputs::Trim(AgentState* agent) {
  int64_t keep_from;
  if (agent->last_node_ns) {
    keep_from = *agent->last_node_ns;
  } else if (!agent->epochs.empty()) {
    keep_from = agent->epochs.front().t_ns;
  } else if (agent->grouper.open()) {
    keep_from = agent->grouper.open()->FirstNs();
  } else if (finished_) {
    keep_from = std::numeric_limits<int64_t>::max();
  } else {
    keep_from = clock_ns_;
  }
  if (agent->vo.size() > 1) {
    const auto it = std::upper_bound(agent->vo.begin(), agent->vo.end(), keep_from,
                                     [](int64_t t, const VoSample& s) { return t < s.t_ns; });
    const long last_at_or_before = static_cast<long>(it - agent->vo.begin()) - 1;
    if (last_at_or_before > 0) {
      agent->vo.erase(agent->vo.begin(), agent->vo.begin() + last_at_or_before);
    }
  }
  // IMU samples no node takes within the dead-reckoning horizon (memory stays bounded).
  while (!agent->imu.empty() && clock_ns_ - agent->imu.front().t_ns > horizon_ns_) {
    ++report_.inputs.imu_samples_unused;
    agent->imu.pop_front();
  }
  if (!agent->last_node_ns) {
    while (!agent->peers.empty() && agent->peers.front().t_ns < keep_from) {
      ++report_.inputs.peer_ranges_unused;
      agent->peers.pop_front();
    }
  }
}

std::vector<NodeInput> OnlineInputs::Pop() {
  std::vector<size_t> order(ready_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [this](size_t a, size_t b) {
    if (ready_[a].t_ns != ready_[b].t_ns) return ready_[a].t_ns < ready_[b].t_ns;
    return ready_order_[a] < ready_order_[b];
  });
  std::vector<NodeInput> out;
  out.reserve(ready_.size());
  for (size_t i : order) out.push_back(std::move(ready_[i]));
  ready_.clear();
  ready_order_.clear();
  return out;
}

void OnlineInputs::Finish() {
  if (finished_) return;
  finished_ = true;
  Advance();
  for (AgentState* agent : agent_order_) {
    report_.inputs.peer_ranges_unused += static_cast<int>(agent->peers.size());
    agent->peers.clear();
    report_.inputs.imu_samples_unused +=
        static_cast<int>(agent->imu.size());  // after the last node
    agent->imu.clear();
  }
  LOG(INFO) << "online inputs: " << report_.inputs.epochs << " epochs, "
            << report_.inputs.fill_nodes << " fixed-rate nodes, " << report_.inputs.vo_intervals
            << " VO intervals (" << report_.inputs.vo_resets << " resets), " << report_.Rejected()
            << " measurements rejected, " << report_.vo_timeouts << " nodes without VO in time, "
            << report_.imu_timeouts << " without the IMU in time";
}

}  // namespace rovar::graph
