#pragma once
// Builder of the "inter_agent_range" factors (src/graph/factor_registry.cpp).
// One factor per inter-agent range of the node: between this agent's node nearest the
// range time and the peer's, each within max_dt_s (else not used, counted). A tag height
// that is a state enters at its current estimate, held fixed in the factor (the range
// does not move it).
// Params (factors.inter_agent_range): sigma_m (0.1), max_dt_s (0.1), loss (huber),
// loss_scale (2).

#include <cstdint>
#include <memory>
#include <optional>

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
                       params.Positive("loss_scale", 2.0))) {}

  void Build(FactorContext& context) override {
    const NodeInput& input = context.input();
    for (const PeerRange& r : input.peer_ranges) {
      const std::optional<StateKey> own = context.NodeNear(input.agent, r.t_ns, max_dt_ns_);
      const std::optional<StateKey> peer = context.NodeNear(r.peer, r.t_ns, max_dt_ns_);
      factors::InterAgentRangeMeasurement z;
      z.range_m = r.range_m;
      z.sigma_m = sigma_m_;
      if (!own || !peer || !factors::InterAgentRangeFactor::IsValid(z, nullptr)) {
        context.CountRejected("inter_agent_range");
        continue;
      }
      context.Add("inter_agent_range",
                  factors::InterAgentRangeFactor::Create(z, MountAt(context, *own),
                                                         MountAt(context, *peer)),
                  loss_, {*own, *peer});
    }
  }

 private:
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
};

}  // namespace rovar::graph
