#pragma once
// UWB range between the agent's tag and a fixed, known anchor.
//
//   e = |p_w_tag(pose_w_b, z_tag) - p_w_anchor| + bias_m - range_m      (the range error)
//   fixed noise:   r = weight * e / sigma_m                                   (1 residual)
//   one Gaussian or a Student-t:  r = weight * model.WhitenOne(e)   (1 residual)
//   a mixture:     r = weight * model.Whiten(e)       (2 residuals; range_noise_model.hpp)
//
// p_w_tag as in factors/pose2.hpp (TagPosition: tag height and rotated horizontal lever
// arm). Blocks:
//   Create:          pose_w_b [3: x, y, yaw]                               -> <1, 3>
//   CreateWithBias:  pose_w_b [3], bias_m [1: metres]                      -> <1, 3, 1>
//   CreateWithHeight: pose_w_b [3], z_tag [1: metres] (, bias_m [1])       -> <1, 3, 1(, 1)>
//   CreateWithModel: as RangeBlocks says (previous: a second pose), 1 residual for the
//                    fixed noise, one Gaussian or a Student-t, 2 for a mixture
//                    -> <1|2, 3(, 3)(, 1)(, 1)>
// With a second pose (the node before, pose_before) the range is at its own time between
// the two: the body is at (x, y) + s ((x, y)_before - (x, y)) with the later node's yaw,
// s = UwbRangeMeasurement::previous_share. z_tag is the node's tag height state
// (graph::StateKind::kHeight); without it the tag sits at the mount's fixed height.
// bias_m is a per-anchor constant range bias state (the real datasets have +0.1..0.75 m,
// ranges read long); without it the bias is 0. World frame, metres, radians, no
// manifold. weight (>= 0, default 1) is the learned per-epoch factor weight a_rf. No
// robust loss inside: pass one to AddResidualBlock. The model is read at every
// evaluation (not copied), so a builder that re-estimates it (graph/mixture_em.hpp)
// changes its factors' cost; it must outlive them. ErrorOf reads e back from a cost
// function made here. The evaluation fails (returns false) when the tag sits on the
// anchor, |p_w_tag - p_w_anchor|^2 < 1e-12, where the range has no derivative.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <glog/logging.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "factors/pose2.hpp"
#include "factors/range_noise_model.hpp"

namespace rovar::factors {

struct UwbRangeMeasurement {
  Eigen::Vector3d p_w_anchor = Eigen::Vector3d::Zero();  // anchor position, world, m
  double range_m = 0.0;                                  // measured range, m
  double sigma_m = 0.1;                                  // range noise std, m (fixed noise)
  double weight = 1.0;                                   // factor weight a_rf, >= 0
  // With RangeBlocks::previous: where the range time lies between the two nodes, the
  // share of the earlier one in [0, 1] ((t_after - t_range) / (t_after - t_before)).
  double previous_share = 0.0;
};

// The blocks after the pose: the earlier node's pose (the range at its own time between
// the two), the tag height state, then the anchor's bias state.
struct RangeBlocks {
  bool height = false;
  bool bias = false;
  bool previous = false;
};

// The functor: kResiduals 1 for the fixed noise, one Gaussian or a Student-t, 2 for a
// mixture (UwbRangeFactor makes them); kBetween: the second block is the pose before
// (RangeBlocks::previous).
template <int kResiduals, bool kBetween = false>
class UwbRangeFunctor {
 public:
  static_assert(kResiduals == 1 || kResiduals == 2, "1 (fixed noise) or 2 (a model)");
  // Squared tag-anchor distances below this fail the evaluation (m^2).
  static constexpr double kMinDistanceSq = 1e-12;

  UwbRangeFunctor(const UwbRangeMeasurement& z,
                  const TagMount& mount,
                  RangeBlocks blocks = {},
                  const RangeNoiseModel* model = nullptr)
      : p_w_anchor_(z.p_w_anchor),
        mount_(mount),
        range_m_(z.range_m),
        weight_(z.weight),
        scale_(z.weight / z.sigma_m),
        share_(z.previous_share),
        blocks_(blocks),
        model_(model) {}

  // (pose_w_b, [pose_before], [z_tag], [bias_m], residual), as RangeBlocks says.
  template <typename T, typename... Rest>
  bool operator()(const T* pose_w_b, Rest... rest) const {
    static_assert(sizeof...(Rest) >= 1 && sizeof...(Rest) <= 4, "1 to 4 blocks and a residual");
    const T* const blocks[] = {pose_w_b, rest...};  // the residual last
    T* residual = std::get<sizeof...(Rest) - 1>(std::tie(rest...));
    T e;
    if (!ErrorAt(blocks, &e)) return false;
    if constexpr (kResiduals == 1) {
      if (model_ == nullptr) {
        residual[0] = scale_ * e;
      } else {
        residual[0] = weight_ * model_->WhitenOne(e);
      }
    } else {
      model_->Whiten(e, residual);
      residual[0] *= weight_;
      residual[1] *= weight_;
    }
    return true;
  }

  // The range error e at the blocks' values (in the factor's block order).
  bool Error(const double* const* values, double* error_m) const {
    return ErrorAt(values, error_m);
  }

 private:
  // The error from the blocks in the layout kBetween and blocks_ say.
  template <typename T>
  bool ErrorAt(const T* const* blocks, T* error_m) const {
    using std::sqrt;
    const T* pose = blocks[0];
    T at[kPoseSize] = {pose[0], pose[1], pose[2]};  // the body at the range time
    int next = 1;
    if constexpr (kBetween) {
      const T* before = blocks[next++];
      at[0] += share_ * (before[0] - pose[0]);
      at[1] += share_ * (before[1] - pose[1]);
    }
    const T z_tag = blocks_.height ? blocks[next++][0] : T(mount_.tag_height_m);
    const T bias_m = blocks_.bias ? blocks[next][0] : T(0.0);
    T p_w_tag[3];
    TagPosition(at, z_tag, mount_, p_w_tag);
    const T d[3] = {p_w_tag[0] - p_w_anchor_.x(), p_w_tag[1] - p_w_anchor_.y(),
                    p_w_tag[2] - p_w_anchor_.z()};
    const T d_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (d_sq < kMinDistanceSq) return false;
    *error_m = sqrt(d_sq) + bias_m - range_m_;
    return true;
  }

  Eigen::Vector3d p_w_anchor_;
  TagMount mount_;
  double range_m_;
  double weight_;
  double scale_;  // weight / sigma_m (fixed noise)
  double share_;  // previous_share
  RangeBlocks blocks_;
  const RangeNoiseModel* model_;  // null: sigma_m; else model_->Residuals()
};

class UwbRangeFactor : public UwbRangeFunctor<1> {
 public:
  using UwbRangeFunctor<1>::UwbRangeFunctor;

  // The range error e of a cost function made here, at the blocks' values; false for
  // another cost function or where e has no value (the tag on the anchor).
  static bool ErrorOf(const ceres::CostFunction& cost, const double* const* values, double* e) {
    return cost.num_residuals() == 1 ? ErrorOfLayout<1>(cost, values, e)
                                     : ErrorOfLayout<2>(cost, values, e);
  }

  // Finite numbers, sigma_m > 0, weight >= 0, range_m >= 0, previous_share in [0, 1].
  static bool IsValid(const UwbRangeMeasurement& z, std::string* error) {
    const char* problem = nullptr;
    if (!z.p_w_anchor.allFinite() || !std::isfinite(z.range_m) || !std::isfinite(z.sigma_m) ||
        !std::isfinite(z.weight)) {
      problem = "UwbRangeMeasurement: every field must be finite";
    } else if (!(z.sigma_m > 0.0)) {
      problem = "UwbRangeMeasurement: sigma_m must be > 0";
    } else if (!(z.weight >= 0.0)) {
      problem = "UwbRangeMeasurement: weight must be >= 0";
    } else if (!(z.range_m >= 0.0)) {
      problem = "UwbRangeMeasurement: range_m must be >= 0";
    } else if (!(z.previous_share >= 0.0 && z.previous_share <= 1.0)) {
      problem = "UwbRangeMeasurement: previous_share must be in [0, 1]";
    }
    if (problem != nullptr && error != nullptr) *error = problem;
    return problem == nullptr;
  }

  // Cost functions owned by the caller (normally handed to a ceres::Problem). CHECK-fail
  // on an invalid measurement, mount or model.
  static ceres::CostFunction* Create(const UwbRangeMeasurement& z, const TagMount& mount) {
    return CreateWithModel(z, mount, {}, nullptr);
  }
  static ceres::CostFunction* CreateWithBias(const UwbRangeMeasurement& z, const TagMount& mount) {
    return CreateWithModel(z, mount, {false, true}, nullptr);
  }
  static ceres::CostFunction* CreateWithHeight(const UwbRangeMeasurement& z,
                                               const TagMount& mount,
                                               bool with_bias) {
    return CreateWithModel(z, mount, {true, with_bias}, nullptr);
  }
  // model null: the fixed noise sigma_m (1 residual); else model->Residuals().
  static ceres::CostFunction* CreateWithModel(const UwbRangeMeasurement& z,
                                              const TagMount& mount,
                                              RangeBlocks blocks,
                                              const RangeNoiseModel* model) {
    std::string error;
    CHECK(IsValid(z, &error)) << error;
    CHECK(mount.IsValid(&error)) << error;
    CHECK(model == nullptr || model->IsValid(&error)) << error;
    if (model == nullptr || model->Residuals() == 1) {
      return blocks.previous ? Make<1, true>(z, mount, blocks, model)
                             : Make<1, false>(z, mount, blocks, model);
    }
    return blocks.previous ? Make<2, true>(z, mount, blocks, model)
                           : Make<2, false>(z, mount, blocks, model);
  }

 private:
  template <int kResiduals, bool kBetween, int... kBlocks>
  using Cost =
      ceres::AutoDiffCostFunction<UwbRangeFunctor<kResiduals, kBetween>, kResiduals, kBlocks...>;

  template <int kResiduals, bool kBetween>
  static ceres::CostFunction* Make(const UwbRangeMeasurement& z,
                                   const TagMount& mount,
                                   RangeBlocks blocks,
                                   const RangeNoiseModel* model) {
    auto* f = new UwbRangeFunctor<kResiduals, kBetween>(z, mount, blocks, model);
    const int scalars = blocks.height + blocks.bias;
    if constexpr (kBetween) {
      if (scalars == 2) return new Cost<kResiduals, true, kPoseSize, kPoseSize, 1, 1>(f);
      if (scalars == 1) return new Cost<kResiduals, true, kPoseSize, kPoseSize, 1>(f);
      return new Cost<kResiduals, true, kPoseSize, kPoseSize>(f);
    } else {
      if (scalars == 2) return new Cost<kResiduals, false, kPoseSize, 1, 1>(f);
      if (scalars == 1) return new Cost<kResiduals, false, kPoseSize, 1>(f);
      return new Cost<kResiduals, false, kPoseSize>(f);
    }
  }

  // The layout from the block sizes, then one cast to check it is ours.
  template <int kResiduals>
  static bool ErrorOfLayout(const ceres::CostFunction& cost,
                            const double* const* values,
                            double* e) {
    const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
    if (sizes.empty() || sizes.size() > 4 || sizes[0] != kPoseSize) return false;
    const bool previous = sizes.size() > 1 && sizes[1] == kPoseSize;
    switch (sizes.size() - (previous ? 2 : 1)) {
      case 0:
        return previous ? ErrorIf<kResiduals, true, kPoseSize, kPoseSize>(cost, values, e)
                        : ErrorIf<kResiduals, false, kPoseSize>(cost, values, e);
      case 1:
        return previous ? ErrorIf<kResiduals, true, kPoseSize, kPoseSize, 1>(cost, values, e)
                        : ErrorIf<kResiduals, false, kPoseSize, 1>(cost, values, e);
      case 2:
        return previous ? ErrorIf<kResiduals, true, kPoseSize, kPoseSize, 1, 1>(cost, values, e)
                        : ErrorIf<kResiduals, false, kPoseSize, 1, 1>(cost, values, e);
    }
    return false;
  }

  template <int kResiduals, bool kBetween, int... kBlocks>
  static bool ErrorIf(const ceres::CostFunction& cost, const double* const* values, double* e) {
    const auto* typed = dynamic_cast<const Cost<kResiduals, kBetween, kBlocks...>*>(&cost);
    return typed != nullptr && typed->functor().Error(values, e);
  }
};

}  // namespace rovar::factors
