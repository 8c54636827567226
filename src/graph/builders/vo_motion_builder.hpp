#pragma once
// Builder of the "vo_motion" factors (src/graph/factor_registry.cpp).
// One factor between the agent's previous node and the new one from the VO features of
// that interval (factors::VoMotionFromFeatures: none across a reset), weight a_vo. Where
// the odometry gives heights (VoFeatures::dz) and the agent's height is a state, a
// "vo_height" factor too (factors::HeightChangeFactor): the two nodes' heights change by
// dz, with the translation's std of the VoNoiseModel over the 3-D distance travelled,
// (sigma_xy_min_m + sigma_xy_per_m * |(dx, dy, dz)|) * k(M).
// Params (factors.vo_motion): the factors::VoNoiseModel fields by name.

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "factors/height_walk_factor.hpp"
#include "factors/vo_motion_factor.hpp"
#include "rovar/error.hpp"
#include "rovar/graph/factor_builder.hpp"

namespace rovar::graph {

class VoMotionBuilder : public FactorBuilder {
 public:
  explicit VoMotionBuilder(const FactorParams& params) {
    model_.sigma_xy_min_m = params.Positive("sigma_xy_min_m", model_.sigma_xy_min_m);
    model_.sigma_xy_per_m = params.Positive("sigma_xy_per_m", model_.sigma_xy_per_m, true);
    model_.sigma_yaw_min_rad = params.Positive("sigma_yaw_min_rad", model_.sigma_yaw_min_rad);
    model_.sigma_yaw_per_rad = params.Positive("sigma_yaw_per_rad", model_.sigma_yaw_per_rad, true);
    model_.sigma_yaw_per_m = params.Positive("sigma_yaw_per_m", model_.sigma_yaw_per_m, true);
    model_.ref_keypoints = params.Positive("ref_keypoints", model_.ref_keypoints);
    model_.keypoint_power = params.Positive("keypoint_power", model_.keypoint_power, true);
    model_.max_inflation = params.Positive("max_inflation", model_.max_inflation);
    std::string error;
    if (!model_.IsValid(&error)) {
      throw DataError("factors.vo_motion: " + error);
    }
  }

  void Build(FactorContext& context) override {
    const NodeInput& input = context.input();
    if (!input.vo || !(input.weights.a_vo > 0.0)) return;
    const std::optional<factors::VoMotionMeasurement> z =
        factors::VoMotionFromFeatures(*input.vo, model_, input.weights.a_vo);
    if (!z) return;
    const std::vector<StateKey> nodes = context.RecentNodes(input.agent, 2);
    if (nodes.size() != 2 || nodes[0].t_ns != input.vo->t0_ns) {
      context.CountRejected("vo_motion");  // the interval does not start at the previous node
      return;
    }
    context.Add("vo_motion", factors::VoMotionFactor::Create(*z), nullptr, nodes);
    const std::optional<StateKey> z0 = context.Height(nodes[0]), z1 = context.Height(nodes[1]);
    if (input.vo->dz && z0 && z1) {
      const double travelled = std::hypot(input.vo->r_m, *input.vo->dz);
      const double sigma_m = (model_.sigma_xy_min_m + model_.sigma_xy_per_m * travelled) *
                             model_.Inflation(input.vo->keypoints_min);
      context.Add("vo_height",
                  factors::HeightChangeFactor::Create(*input.vo->dz, sigma_m, input.weights.a_vo),
                  nullptr, {*z0, *z1});
    }
  }

 private:
  factors::VoNoiseModel model_;
};

}  // namespace rovar::graph
