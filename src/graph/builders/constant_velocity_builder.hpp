#pragma once
// Builder of the "constant_velocity" factors (src/graph/factor_registry.cpp).
// The motion model of an agent without odometry (and, with_odometry, of every agent):
// over the agent's last three nodes, whenever the newest interval has no odometry
// factor (no VO, or a reset in it) and no imu factor (listed before this one), never
// across a restart. sigma_acc_mps2 > 0 fixes the
// density; 0 (the default) estimates it per agent from its fixes as they arrive
// (AccelerationEstimator), with fallback_sigma_acc_mps2 until there are enough.
// Params (factors.constant_velocity): sigma_acc_mps2 (0), fallback_sigma_acc_mps2 (1),
// with_odometry (false).

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "factors/constant_velocity_factor.hpp"
#include "rovar/graph/acceleration_estimate.hpp"
#include "rovar/graph/factor_builder.hpp"

namespace rovar::graph {

class ConstantVelocityBuilder : public FactorBuilder {
 public:
  explicit ConstantVelocityBuilder(const FactorParams& params)
      : sigma_acc_mps2_(params.Positive("sigma_acc_mps2", 0.0, true)),
        fallback_sigma_acc_mps2_(params.Positive("fallback_sigma_acc_mps2", 1.0)),
        with_odometry_(params.Flag("with_odometry", false)) {}

  void Build(FactorContext& context) override {
    const NodeInput& input = context.input();
    Agent& agent = agents_[input.agent];
    if (input.restart) agent.restart_ns = input.t_ns;
    if (input.fix_xy) agent.estimator.Add(input.t_ns, *input.fix_xy);
    const bool odometry = input.HasOdometry() || context.Added("imu");
    if (odometry && !with_odometry_) return;
    const std::vector<StateKey> nodes = context.RecentNodes(input.agent, 3);
    if (nodes.size() != 3 || nodes[0].t_ns < agent.restart_ns) return;
    factors::ConstantVelocityPrior prior;
    prior.dt1_s = static_cast<double>(nodes[1].t_ns - nodes[0].t_ns) * 1e-9;
    prior.dt2_s = static_cast<double>(nodes[2].t_ns - nodes[1].t_ns) * 1e-9;
    prior.sigma_acc_mps2 = sigma_acc_mps2_ > 0.0
                               ? sigma_acc_mps2_
                               : agent.estimator.q().value_or(fallback_sigma_acc_mps2_);
    // Reported when it changes (every AccelerationEstimateOptions::refresh fixes at most),
    // not with every node: no string built on the window's update path.
    if (sigma_acc_mps2_ == 0.0 && prior.sigma_acc_mps2 != agent.reported) {
      agent.reported = prior.sigma_acc_mps2;
      context.ReportTuned("constant_velocity sigma_acc_mps2 " + input.agent, agent.reported);
    }
    context.Add("constant_velocity", factors::ConstantVelocityFactor::Create(prior), nullptr,
                nodes);
  }

 private:
  struct Agent {
    AccelerationEstimator estimator;
    int64_t restart_ns = std::numeric_limits<int64_t>::min();
    double reported = 0.0;  // the density last reported (0: none yet)
  };
  double sigma_acc_mps2_;
  double fallback_sigma_acc_mps2_;
  bool with_odometry_;
  std::map<std::string, Agent> agents_;
};

}  // namespace rovar::graph
