#pragma once
// Constant-velocity (white-acceleration) prior over three consecutive nodes of one agent:
// the motion model where there is no odometry, and the README's worked example of a
// factor type (one header, one test, one table line).
//
//   v1 = (p1 - p0) / dt1,   v2 = (p2 - p1) / dt2
//   r  = weight * (v2 - v1) / (sigma_acc_mps2 * sqrt((dt1 + dt2) / 2))        (2 residuals)
//
// p_k = (pose_k[0], pose_k[1]) at times t0 < t1 < t2, dt1 = t1 - t0, dt2 = t2 - t1 (s).
// Blocks: pose_0, pose_1, pose_2 [3: x, y, yaw each] (world frame, m, rad; yaw does not
// enter) -> <2, 3, 3, 3>. sigma_acc_mps2 is the white-noise acceleration density
// (m/s^2 per sqrt(Hz)): the velocity change over the mean interval (dt1 + dt2) / 2 has
// std sigma_acc_mps2 * sqrt((dt1 + dt2) / 2) (m/s). No robust loss inside.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "factors/factor_builder.hpp"
#include "factors/pose2.hpp"
#include "rovar/graph/acceleration_estimate.hpp"

namespace rovar::factors {

struct ConstantVelocityPrior {
  double dt1_s = 0.0;           // t1 - t0, s, > 0
  double dt2_s = 0.0;           // t2 - t1, s, > 0
  double sigma_acc_mps2 = 1.0;  // white-acceleration density, > 0
  double weight = 1.0;          // >= 0
};

class ConstantVelocityFactor {
 public:
  explicit ConstantVelocityFactor(const ConstantVelocityPrior& prior)
      : inv_dt1_(1.0 / prior.dt1_s),
        inv_dt2_(1.0 / prior.dt2_s),
        scale_(prior.weight /
               (prior.sigma_acc_mps2 * std::sqrt(0.5 * (prior.dt1_s + prior.dt2_s)))) {}

  template <typename T>
  bool operator()(const T* pose_0, const T* pose_1, const T* pose_2, T* residual) const {
    for (int k = 0; k < 2; ++k) {
      const T v1 = (pose_1[k] - pose_0[k]) * inv_dt1_;
      const T v2 = (pose_2[k] - pose_1[k]) * inv_dt2_;
      residual[k] = scale_ * (v2 - v1);
    }
    return true;
  }

  // Owned by the caller; CHECK-fails unless dt1, dt2, sigma_acc > 0 and weight >= 0
  // (all finite).
  static ceres::CostFunction* Create(const ConstantVelocityPrior& prior) {
    CHECK(std::isfinite(prior.dt1_s) && prior.dt1_s > 0.0) << "dt1_s must be > 0";
    CHECK(std::isfinite(prior.dt2_s) && prior.dt2_s > 0.0) << "dt2_s must be > 0";
    CHECK(std::isfinite(prior.sigma_acc_mps2) && prior.sigma_acc_mps2 > 0.0)
        << "sigma_acc_mps2 must be > 0";
    CHECK(std::isfinite(prior.weight) && prior.weight >= 0.0) << "weight must be >= 0";
    return new ceres::AutoDiffCostFunction<ConstantVelocityFactor, 2, kPoseSize, kPoseSize,
                                           kPoseSize>(new ConstantVelocityFactor(prior));
  }

 private:
  double inv_dt1_, inv_dt2_;
  double scale_;  // weight / (sigma_acc * sqrt((dt1 + dt2) / 2))
};

// ---- builder (factors/registry.hpp: "constant_velocity") ----------------------------
// The motion model of an agent without odometry (and, with_odometry, of every agent):
// over the agent's last three nodes, whenever the newest interval has no odometry
// factor (no VO, or a reset in it) and no imu factor (listed before this one), never
// across a restart. sigma_acc_mps2 > 0 fixes the
// density; 0 (the default) estimates it per agent from its fixes as they arrive
// (graph::AccelerationEstimator), with fallback_sigma_acc_mps2 until there are enough.
// Params (factors.constant_velocity): sigma_acc_mps2 (0), fallback_sigma_acc_mps2 (1),
// with_odometry (false).
class ConstantVelocityBuilder : public FactorBuilder {
 public:
  explicit ConstantVelocityBuilder(const FactorParams& params)
      : sigma_acc_mps2_(params.Positive("sigma_acc_mps2", 0.0, true)),
        fallback_sigma_acc_mps2_(params.Positive("fallback_sigma_acc_mps2", 1.0)),
        with_odometry_(params.Flag("with_odometry", false)) {}

  void Build(FactorContext& context) override {
    const graph::NodeInput& input = context.input();
    Agent& agent = agents_[input.agent];
    if (input.restart) agent.restart_ns = input.t_ns;
    if (input.fix_xy) agent.estimator.Add(input.t_ns, *input.fix_xy);
    const bool odometry = (input.vo && input.vo->valid && !input.vo->reset) || context.Added("imu");
    if (odometry && !with_odometry_) return;
    const std::vector<graph::StateKey> nodes = context.RecentNodes(input.agent, 3);
    if (nodes.size() != 3 || nodes[0].t_ns < agent.restart_ns) return;
    ConstantVelocityPrior prior;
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
    context.Add("constant_velocity", ConstantVelocityFactor::Create(prior), nullptr, nodes);
  }

 private:
  struct Agent {
    graph::AccelerationEstimator estimator;
    int64_t restart_ns = std::numeric_limits<int64_t>::min();
    double reported = 0.0;  // the density last reported (0: none yet)
  };
  double sigma_acc_mps2_;
  double fallback_sigma_acc_mps2_;
  bool with_odometry_;
  std::map<std::string, Agent> agents_;
};

}  // namespace rovar::factors
