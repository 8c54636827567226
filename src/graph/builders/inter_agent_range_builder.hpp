#pragma once
// Builder of the "inter_agent_range" factors (src/graph/factor_registry.cpp). One factor
// per inter-agent range, at the range's own time on each side: on that agent's node when
// one is within kSameTimeNs of it, else between its two nodes around that time when both
// are within max_dt_s of it (interpolated, as the uwb_range builder places a range older
// than the node). The agents' nodes come at their own epochs, so the peer's node after
// the range time is often not yet in the graph when the range arrives: the range then
// waits (in the builder) for later nodes. Where a side has no node after the range time
// once max_dt_s has passed (a gap, the end of a window's input), or no node before it,
// the range goes on that side's node nearest its time within max_dt_s, as before; else
// it is not used (counted; so are those still held when the input ends, Held: the batch
// counts them at its solve, a window at WindowSmoother::Finish). A tag height that is a
// state enters at the (later) node's current estimate, held fixed in the factor (the
// range does not move it). The batch drops a factor whose whitened squared residual at
// the solution exceeds gate_chi2 (0: never), counted as rejected: a range through walls
// or bodies reads long, by metres at times. Each pair of agents has a constant range
// bias state (peer_bias; the two tags' antenna delays, which nothing else calibrates),
// with a zero-mean prior of bias_prior_sigma_m: without it a pair whose ranges read
// 0.25-0.6 m long bends both agents' trajectories (see tests/graph/).
// Params (factors.inter_agent_range): sigma_m (0.1), max_dt_s (0.1), loss (huber),
// loss_scale (2), gate_chi2 (16), peer_bias (true), bias_prior_sigma_m (0.5).

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "factors/inter_agent_range_factor.hpp"
#include "factors/pose2.hpp"
#include "rovar/graph/factor_builder.hpp"

namespace rovar::graph {

class InterAgentRangeBuilder : public FactorBuilder {
 public:
  explicit InterAgentRangeBuilder(const FactorParams& params)
      : sigma_m_(params.Positive("sigma_m", 0.1)),
        max_dt_ns_(static_cast<int64_t>(params.Positive("max_dt_s", 0.1) * 1e9)),
        loss_(MakeLoss(params.Choice("loss", "huber", {"none", "huber", "cauchy"}),
                       params.Positive("loss_scale", 2.0))),
        gate_chi2_(params.Positive("gate_chi2", 16.0, true)),
        peer_bias_(params.Flag("peer_bias", true)),
        bias_prior_sigma_m_(params.Positive("bias_prior_sigma_m", 0.5)) {}

  void Build(FactorContext& context) override {
    const NodeInput& input = context.input();
    for (const PeerRange& r : input.peer_ranges) pending_.push_back({input.agent, r});
    // Every waiting range, oldest first; those still waiting stay in order.
    const size_t waiting = pending_.size();
    for (size_t k = 0; k < waiting; ++k) {
      Waiting w = std::move(pending_.front());
      pending_.pop_front();
      if (!Place(context, w)) pending_.push_back(std::move(w));
    }
  }

  // Reports each pair's bias estimate ("inter_agent_range bias_m a|b"); tunes nothing.
  bool Retune(TuningContext& context) override {
    for (const auto& [key, name] : biases_) {
      if (context.Has(key)) context.ReportTuned(name, context.Value(key)[0]);
    }
    return false;
  }

  int Held() const override { return static_cast<int>(pending_.size()); }

 private:
  // A range seen by `agent`, not yet in the graph.
  struct Waiting {
    std::string agent;
    PeerRange range;
  };
  // Where one side of a range goes: on `node`, or between `before` and `node`.
  struct Side {
    StateKey node;
    std::optional<StateKey> before;
    double share = 0.0;  // InterAgentRangeMeasurement::share_a / share_b
  };
  // A node within this of the range time takes the range as it is (the simulator stamps
  // a peer range at an epoch of the agents).
  static constexpr int64_t kSameTimeNs = 1'000'000;

  // Adds the range's factor, or counts it as unused; false while it waits.
  bool Place(FactorContext& context, const Waiting& w) {
    const int64_t t = w.range.t_ns;
    const bool late = context.input().t_ns - t > max_dt_ns_;
    const std::optional<Side> own = SideOf(context, w.agent, t, late);
    const std::optional<Side> peer = SideOf(context, w.range.peer, t, late);
    if ((!own || !peer) && !late) return false;
    factors::InterAgentRangeMeasurement z;
    z.range_m = w.range.range_m;
    z.sigma_m = sigma_m_;
    if (own) z.share_a = own->share;
    if (peer) z.share_b = peer->share;
    if (!own || !peer || !factors::InterAgentRangeFactor::IsValid(z, nullptr)) {
      context.CountRejected("inter_agent_range");
      return true;
    }
    std::vector<StateKey> keys = {own->node};
    if (own->before) keys.push_back(*own->before);
    keys.push_back(peer->node);
    if (peer->before) keys.push_back(*peer->before);
    if (peer_bias_) {
      const StateKey bias = StateKey::PeerBias(w.agent, w.range.peer);
      keys.push_back(context.Bias(bias, bias_prior_sigma_m_));
      if (biases_.count(bias) == 0) biases_[bias] = "inter_agent_range bias_m " + bias.name;
    }
    const factors::PeerBlocks blocks{own->before.has_value(), peer->before.has_value(), peer_bias_};
    context.Add("inter_agent_range",
                factors::InterAgentRangeFactor::Create(z, MountAt(context, own->node),
                                                       MountAt(context, peer->node), blocks),
                loss_, keys, gate_chi2_);
    return true;
  }

  // The side of `agent` at time t: a node at t, the two around it, or (late: no node
  // after t will come in time) the nearest within max_dt_s.
  std::optional<Side> SideOf(const FactorContext& context,
                             const std::string& agent,
                             int64_t t,
                             bool late) const {
    if (const std::optional<StateKey> at = context.NodeNear(agent, t, kSameTimeNs)) {
      return Side{*at, std::nullopt, 0.0};
    }
    // Interpolated only between nodes within max_dt_s of the range (not across a gap in
    // the agent's nodes, an outage without odometry, where the motion is unknown).
    const auto around = context.NodesAround(agent, t);
    if (around && t - around->first.t_ns <= max_dt_ns_ && around->second.t_ns - t <= max_dt_ns_) {
      const double span = static_cast<double>(around->second.t_ns - around->first.t_ns);
      return Side{around->second, around->first,
                  static_cast<double>(around->second.t_ns - t) / span};
    }
    if (!late) return std::nullopt;
    if (const std::optional<StateKey> near = context.NodeNear(agent, t, max_dt_ns_)) {
      return Side{*near, std::nullopt, 0.0};
    }
    return std::nullopt;
  }

  // The node's mount, at its height state's estimate when it has one.
  static factors::TagMount MountAt(const FactorContext& context, const StateKey& node) {
    factors::TagMount mount = context.Mount(node.name);
    if (const std::optional<StateKey> height = context.Height(node)) {
      mount.tag_height_m = context.Value(*height)[0];
    }
    return mount;
  }

  double sigma_m_;
  int64_t max_dt_ns_;
  std::shared_ptr<ceres::LossFunction> loss_;
  double gate_chi2_;
  bool peer_bias_;
  double bias_prior_sigma_m_;
  std::deque<Waiting> pending_;
  // The pairs' bias states added so far, with the name each is reported by (made once:
  // a window reports after every update).
  std::map<StateKey, std::string> biases_;
};

}  // namespace rovar::graph
