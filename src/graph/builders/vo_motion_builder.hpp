#pragma once
// Builder of the "vo_motion" factors (src/graph/factor_registry.cpp).
// One factor between the agent's previous node and the new one from the VO features of
// that interval (factors::VoMotionFromFeatures: none across a reset), weight a_vo. Where
// the odometry gives heights (VoFeatures::dz) and the agent's height is a state, a
// "vo_height" factor too (factors::HeightChangeFactor): the two nodes' heights change by
// dz, with the translation's std of the VoNoiseModel over the 3-D distance travelled,
// (sigma_xy_min_m + sigma_xy_per_m * |(dx, dy, dz)|) * k(M).
// noise: fixed (the model as configured) or estimated: the batch scales every sigma of
// both by one factor s that the recording's own odometry gets (a wheel, a lidar-inertial
// or a camera odometry differ by 10x and more): s^2 is the two's unit variance at the
// solution in the configured model's units (TuningContext::Variance, which counts the
// part of their errors the solution took up), once that has a redundancy of 1 (a
// residual's worth: a noise stated 10x too tight leaves the odometry ~5 in a batch of
// 500 nodes), by at most 10x a step. The batch solves
// again until s moves by under 1 %; the window re-estimates every kEstimateEvery
// updates from its recent variance components. s is carried by a scaled loss
// (cost / s^2) that the factors share.
// Params (factors.vo_motion): the factors::VoNoiseModel fields by name, noise (fixed |
// estimated, fixed).

#include <ceres/loss_function.h>

#include <algorithm>
#include <cmath>
#include <memory>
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
    if (params.Choice("noise", "fixed", {"fixed", "estimated"}) == "estimated") {
      scale_loss_ = std::make_shared<ceres::LossFunctionWrapper>(
          new ceres::ScaledLoss(nullptr, 1.0, ceres::TAKE_OWNERSHIP), ceres::TAKE_OWNERSHIP);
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
    context.Add("vo_motion", factors::VoMotionFactor::Create(*z), scale_loss_, nodes);
    const std::optional<StateKey> z0 = context.Height(nodes[0]), z1 = context.Height(nodes[1]);
    if (input.vo->dz && z0 && z1) {
      const double travelled = std::hypot(input.vo->r_m, *input.vo->dz);
      const double sigma_m = (model_.sigma_xy_min_m + model_.sigma_xy_per_m * travelled) *
                             model_.Inflation(input.vo->keypoints_min);
      context.Add("vo_height",
                  factors::HeightChangeFactor::Create(*input.vo->dz, sigma_m, input.weights.a_vo),
                  scale_loss_, {*z0, *z1});
    }
  }

  bool Retune(TuningContext& context) override {
    if (scale_loss_ == nullptr) return false;
    if (context.Sliding() && ++since_estimate_ < kEstimateEvery) return false;
    since_estimate_ = 0;
    const std::optional<TuningContext::VarianceComponent> v =
        context.Variance({"vo_motion", "vo_height"});
    if (!v) return false;
    // In the configured model's units (s = 1): the residuals at s are the unscaled ones
    // over s. The window sums its estimates, the older fading.
    const double forget = context.Sliding() ? kForget : 0.0;
    squared_ = forget * squared_ + v->squared_residuals * scale_ * scale_;
    redundancy_ = forget * redundancy_ + v->redundancy;
    if (!(redundancy_ >= kMinRedundancy)) return false;
    // At most 10x a batch round, 1.5x a window estimate (its sums are young at first).
    const double before = scale_, step = context.Sliding() ? 1.5 : 10.0;
    scale_ = std::clamp(std::sqrt(squared_ / redundancy_), std::max(before / step, 1e-3),
                        std::min(before * step, 1e3));
    scale_loss_->Reset(
        new ceres::ScaledLoss(nullptr, 1.0 / (scale_ * scale_), ceres::TAKE_OWNERSHIP),
        ceres::TAKE_OWNERSHIP);
    context.ReportTuned("vo_motion noise_scale", scale_);
    return std::abs(scale_ / before - 1.0) > 0.01;
  }

 private:
  factors::VoNoiseModel model_;
  // noise: estimated: the factors' loss, cost / s^2 (s = scale_); null: fixed.
  std::shared_ptr<ceres::LossFunctionWrapper> scale_loss_;
  double scale_ = 1.0;
  double squared_ = 0.0, redundancy_ = 0.0;  // the variance component, in units of s = 1
  // The window: an estimate every kEstimateEvery updates (a second at 15 Hz; its 2 s
  // lag holds each factor in about two), each weighing kForget of the one before (a
  // memory of ~30 estimates).
  int since_estimate_ = 0;
  static constexpr int kEstimateEvery = 15;
  static constexpr double kForget = 0.97;
  static constexpr double kMinRedundancy = 1.0;
};

}  // namespace rovar::graph
