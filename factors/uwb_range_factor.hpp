#pragma once
// UWB range between the agent's tag and a fixed, known anchor.
//
//   r = weight * (|p_w_tag(pose_w_b, z_tag) - p_w_anchor| + bias_m - range_m) / sigma_m
//                                                                           (1 residual)
//
// p_w_tag as in factors/pose2.hpp (TagPosition: tag height and rotated horizontal lever
// arm). Blocks:
//   Create:          pose_w_b [3: x, y, yaw]                               -> <1, 3>
//   CreateWithBias:  pose_w_b [3], bias_m [1: metres]                      -> <1, 3, 1>
//   CreateWithHeight: pose_w_b [3], z_tag [1: metres] (, bias_m [1])       -> <1, 3, 1(, 1)>
// z_tag is the node's tag height state (graph::StateKind::kHeight); without it the tag
// sits at the mount's fixed height. bias_m is a per-anchor constant range bias state
// (the real datasets have +0.1..0.75 m, ranges read long); without it the bias is 0.
// World frame, metres, radians, no manifold. Whitened by 1/sigma_m; weight (>= 0,
// default 1) is the learned per-epoch factor weight a_rf. No robust loss inside: pass one
// to AddResidualBlock. The evaluation fails (returns false) when the tag sits on the
// anchor, |p_w_tag - p_w_anchor|^2 < 1e-12, where the range has no derivative.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <glog/logging.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "factors/factor_builder.hpp"
#include "factors/pose2.hpp"

namespace rovar::factors {

struct UwbRangeMeasurement {
  Eigen::Vector3d p_w_anchor = Eigen::Vector3d::Zero();  // anchor position, world, m
  double range_m = 0.0;                                  // measured range, m
  double sigma_m = 0.1;                                  // range noise std, m
  double weight = 1.0;                                   // factor weight a_rf, >= 0
};

class UwbRangeFactor {
 public:
  // Squared tag-anchor distances below this fail the evaluation (m^2).
  static constexpr double kMinDistanceSq = 1e-12;

  // height_block: the second block is the tag height state (else the bias, if any).
  UwbRangeFactor(const UwbRangeMeasurement& z, const TagMount& mount, bool height_block = false)
      : p_w_anchor_(z.p_w_anchor),
        mount_(mount),
        range_m_(z.range_m),
        scale_(z.weight / z.sigma_m),
        height_block_(height_block) {}

  // At the mount's height, without a bias state.
  template <typename T>
  bool operator()(const T* pose_w_b, T* residual) const {
    return Compute(pose_w_b, T(mount_.tag_height_m), T(0.0), residual);
  }

  // With one more block: the height state z_tag[1] (height_block) or the per-anchor bias
  // state bias_m[1] (metres).
  template <typename T>
  bool operator()(const T* pose_w_b, const T* block, T* residual) const {
    if (height_block_) return Compute(pose_w_b, block[0], T(0.0), residual);
    return Compute(pose_w_b, T(mount_.tag_height_m), block[0], residual);
  }

  // With the height state z_tag[1] and the bias state bias_m[1].
  template <typename T>
  bool operator()(const T* pose_w_b, const T* z_tag, const T* bias_m, T* residual) const {
    return Compute(pose_w_b, z_tag[0], bias_m[0], residual);
  }

  // Finite numbers, sigma_m > 0, weight >= 0, range_m >= 0.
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
    }
    if (problem != nullptr && error != nullptr) *error = problem;
    return problem == nullptr;
  }

  // Cost functions owned by the caller (normally handed to a ceres::Problem). CHECK-fail
  // on an invalid measurement or mount.
  static ceres::CostFunction* Create(const UwbRangeMeasurement& z, const TagMount& mount) {
    CheckInputs(z, mount);
    return new ceres::AutoDiffCostFunction<UwbRangeFactor, 1, kPoseSize>(
        new UwbRangeFactor(z, mount));
  }
  static ceres::CostFunction* CreateWithBias(const UwbRangeMeasurement& z, const TagMount& mount) {
    CheckInputs(z, mount);
    return new ceres::AutoDiffCostFunction<UwbRangeFactor, 1, kPoseSize, 1>(
        new UwbRangeFactor(z, mount));
  }
  static ceres::CostFunction* CreateWithHeight(const UwbRangeMeasurement& z,
                                               const TagMount& mount,
                                               bool with_bias) {
    CheckInputs(z, mount);
    if (with_bias) {
      return new ceres::AutoDiffCostFunction<UwbRangeFactor, 1, kPoseSize, 1, 1>(
          new UwbRangeFactor(z, mount, true));
    }
    return new ceres::AutoDiffCostFunction<UwbRangeFactor, 1, kPoseSize, 1>(
        new UwbRangeFactor(z, mount, true));
  }

 private:
  static void CheckInputs(const UwbRangeMeasurement& z, const TagMount& mount) {
    std::string error;
    CHECK(IsValid(z, &error)) << error;
    CHECK(mount.IsValid(&error)) << error;
  }

  template <typename T>
  bool Compute(const T* pose_w_b, const T& z_tag, const T& bias_m, T* residual) const {
    using std::sqrt;
    T p_w_tag[3];
    TagPosition(pose_w_b, z_tag, mount_, p_w_tag);
    const T d[3] = {p_w_tag[0] - p_w_anchor_.x(), p_w_tag[1] - p_w_anchor_.y(),
                    p_w_tag[2] - p_w_anchor_.z()};
    const T d_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (d_sq < kMinDistanceSq) return false;
    residual[0] = scale_ * (sqrt(d_sq) + bias_m - range_m_);
    return true;
  }

  Eigen::Vector3d p_w_anchor_;
  TagMount mount_;
  double range_m_;
  double scale_;  // weight / sigma_m
  bool height_block_;
};

// ---- builder (factors/registry.hpp: "uwb_range") ------------------------------------
// One factor per selected range of the node's epoch: the anchor moved by the tag's
// motion offset between the range time and the node time (|p_tag + o - a| =
// |p_tag - (a - o)|), weight a_rf (per anchor where known; 0: no factor), a robust loss,
// and a chi-square gate against the predicted pose when the smoother has a prediction.
// The gate can lock an estimate out: once it has drifted off (a drone far from the tag
// height the planar state assumes, a long NLoS stretch), every range is gated and
// nothing brings it back (while the other anchors' ranges may still pass). So when
// every range of one anchor has failed the gate for gate_reset_s, that anchor's ranges
// go in ungated (under the robust loss) until one passes again: the window re-acquires.
// Params (config/tracker.yaml factors.uwb_range): sigma_m (0.1), loss (huber | cauchy |
// none, huber), loss_scale (in sigmas, 2), gate_chi2 (0: off, 25), gate_reset_s (0: never,
// 2), anchor_bias (false: a per-anchor constant bias state), bias_prior_sigma_m (0.5).
class UwbRangeBuilder : public FactorBuilder {
 public:
  explicit UwbRangeBuilder(const FactorParams& params)
      : sigma_m_(params.Positive("sigma_m", 0.1)),
        loss_(MakeLoss(params.Choice("loss", "huber", {"none", "huber", "cauchy"}),
                       params.Positive("loss_scale", 2.0))),
        gate_chi2_(params.Positive("gate_chi2", 25.0, true)),
        gate_reset_ns_(
            static_cast<int64_t>(std::llround(1e9 * params.Positive("gate_reset_s", 2.0, true)))),
        anchor_bias_(params.Flag("anchor_bias", false)),
        bias_prior_sigma_m_(params.Positive("bias_prior_sigma_m", 0.5)) {}

  void Build(FactorContext& context) override {
    const graph::NodeInput& input = context.input();
    const graph::StateKey node = context.node();
    const std::optional<graph::StateKey> height = context.Height(node);
    const TagMount mount = context.Mount(input.agent);
    const std::optional<Eigen::Matrix4d> predicted = context.PredictedCovariance();
    const double* x = context.Value(node);
    const double z_tag = height ? context.Value(*height)[0] : mount.tag_height_m;
    for (const rf::RangeObs& r : input.ranges) {
      UwbRangeMeasurement z;
      z.p_w_anchor = r.p_w_anchor - r.offset_w;
      z.range_m = r.range_m;
      z.sigma_m = r.sigma_m > 0.0 ? r.sigma_m : sigma_m_;
      z.weight = input.weights.RangeWeight(r.anchor);
      if (!(z.weight > 0.0) || !UwbRangeFactor::IsValid(z, nullptr)) continue;
      // Lockout: this anchor's ranges all gated for gate_reset_s; then none gated until
      // one passes.
      GateState& gate = gate_[{input.agent, r.anchor}];
      if (gate_reset_ns_ > 0 && gate.gated_since_ns >= 0 &&
          input.t_ns - gate.gated_since_ns >= gate_reset_ns_) {
        gate.reacquiring = true;
      }
      const bool passes = gate_chi2_ <= 0.0 || !predicted || Passes(z, mount, x, z_tag, *predicted);
      if (passes) {
        gate.gated_since_ns = -1;
        gate.reacquiring = false;
      } else if (!gate.reacquiring) {
        context.CountRejected("uwb_range");
        if (gate.gated_since_ns < 0) gate.gated_since_ns = input.t_ns;
        continue;
      }
      std::vector<graph::StateKey> keys = {node};
      if (height) keys.push_back(*height);
      if (anchor_bias_) keys.push_back(context.RangeBias(r.anchor, bias_prior_sigma_m_));
      ceres::CostFunction* cost = height ? UwbRangeFactor::CreateWithHeight(z, mount, anchor_bias_)
                                  : anchor_bias_ ? UwbRangeFactor::CreateWithBias(z, mount)
                                                 : UwbRangeFactor::Create(z, mount);
      context.Add("uwb_range", cost, loss_, keys, Gate(z));
    }
  }

 private:
  // The innovation nu = range - |p_tag - a| against the prediction, S = h P h^T + sigma^2,
  // P over (x, y, yaw, z_tag). Whitened (weight 1) by the factor itself, with its autodiff
  // Jacobian J = d r / d (x, y, yaw, z_tag): r^2 / (J P J^T + 1) is the innovation's
  // chi-square nu^2 / (h P h^T + sigma^2).
  bool Passes(const UwbRangeMeasurement& z,
              const TagMount& mount,
              const double* x,
              double z_tag,
              const Eigen::Matrix4d& P) const {
    using Jet = ceres::Jet<double, 4>;
    UwbRangeMeasurement unweighted = z;
    unweighted.weight = 1.0;
    const Jet pose[kPoseSize] = {Jet(x[0], 0), Jet(x[1], 1), Jet(x[2], 2)};
    const Jet height(z_tag, 3);
    Jet r;
    if (!UwbRangeFactor(unweighted, mount, true)(pose, &height, &r)) return true;  // on the anchor
    return r.a * r.a / (r.v.dot(P * r.v) + 1.0) <= gate_chi2_;
  }

  // The outlier gate on the whitened residual (weight / sigma scales it).
  double Gate(const UwbRangeMeasurement& z) const { return gate_chi2_ * z.weight * z.weight; }

  struct GateState {
    int64_t gated_since_ns = -1;  // first gated range since the last passing one; -1: none
    bool reacquiring = false;     // locked out: ranges go in ungated until one passes
  };

  double sigma_m_;
  std::shared_ptr<ceres::LossFunction> loss_;
  double gate_chi2_;
  int64_t gate_reset_ns_;
  std::map<std::pair<std::string, std::string>, GateState> gate_;  // per (agent, anchor)
  bool anchor_bias_;
  double bias_prior_sigma_m_;
};

}  // namespace rovar::factors
