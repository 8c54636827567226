#pragma once
// UWB range between the tags of two agents a and b (beyond the paper).
//
//   r = weight * (|p_w_tag(pose_a; mount_a) - p_w_tag(pose_b; mount_b)| + bias_m - range_m)
//       / sigma_m                                                            (1 residual)
//
// p_w_tag as in factors/pose2.hpp (each agent's own tag height and lever arm). Blocks:
// pose_a [3: x, y, yaw], pose_b [3: x, y, yaw] (world frame, m, rad) -> <1, 3, 3>. With
// PeerBlocks::before_a (before_b) the range is at its own time between two nodes of a
// (b): the later node's pose, then the earlier one's, and the body at
// (x, y) + s ((x, y)_before - (x, y)) with the later node's yaw, s = share_a (share_b) ->
// <1, 3, 3(, 3)(, 3)> in the order pose_a, [pose_a_before], pose_b, [pose_b_before].
// With PeerBlocks::bias the pair's constant range bias bias_m [1: metres] is the last
// block (a tag's antenna delay reads every range of its links long or short; without
// it the bias is 0).
// Whitened by 1/sigma_m; weight >= 0 (default 1). No robust loss inside. The evaluation
// fails (returns false) when the two tags coincide, |d|^2 < 1e-12 m^2, where the range
// has no derivative.

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <cmath>
#include <string>
#include <tuple>

#include "factors/pose2.hpp"

namespace rovar::factors {

struct InterAgentRangeMeasurement {
  double range_m = 0.0;  // measured tag-to-tag range, m
  double sigma_m = 0.1;  // range noise std, m
  double weight = 1.0;   // >= 0
  // With PeerBlocks::before_a / before_b: where the range time lies between that agent's
  // two nodes, the share of the earlier one in [0, 1] ((t_after - t) / (t_after - t_before)).
  double share_a = 0.0;
  double share_b = 0.0;
};

// Which side's range time lies between two of its nodes (an earlier pose block follows
// that side's pose), and whether the pair's bias state is the last block.
struct PeerBlocks {
  bool before_a = false;
  bool before_b = false;
  bool bias = false;
};

template <bool kBeforeA, bool kBeforeB, bool kBias = false>
class InterAgentRangeFunctor {
 public:
  static constexpr double kMinDistanceSq = 1e-12;  // m^2

  InterAgentRangeFunctor(const InterAgentRangeMeasurement& z,
                         const TagMount& mount_a,
                         const TagMount& mount_b)
      : mount_a_(mount_a),
        mount_b_(mount_b),
        range_m_(z.range_m),
        scale_(z.weight / z.sigma_m),
        share_a_(z.share_a),
        share_b_(z.share_b) {}

  // (pose_a, [pose_a_before], pose_b, [pose_b_before], [bias_m], residual).
  template <typename T, typename... Rest>
  bool operator()(const T* pose_a, Rest... rest) const {
    static_assert(sizeof...(Rest) == 2 + kBeforeA + kBeforeB + kBias, "the blocks, a residual");
    const T* const blocks[] = {pose_a, rest...};  // the residual last
    T* residual = std::get<sizeof...(Rest) - 1>(std::tie(rest...));
    using std::sqrt;
    T p_w_a[3], p_w_b[3];
    Tag<kBeforeA>(blocks, 0, share_a_, mount_a_, p_w_a);
    Tag<kBeforeB>(blocks, 1 + kBeforeA, share_b_, mount_b_, p_w_b);
    const T d[3] = {p_w_a[0] - p_w_b[0], p_w_a[1] - p_w_b[1], p_w_a[2] - p_w_b[2]};
    const T d_sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (d_sq < kMinDistanceSq) return false;
    T bias_m(0.0);
    if constexpr (kBias) bias_m = blocks[2 + kBeforeA + kBeforeB][0];
    residual[0] = scale_ * (sqrt(d_sq) + bias_m - range_m_);
    return true;
  }

 private:
  // One side's tag: the body at blocks[at] (moved towards blocks[at + 1] by share when
  // kBefore).
  template <bool kBefore, typename T>
  static void Tag(const T* const* blocks, int at, double share, const TagMount& mount, T* p_w_tag) {
    const T* pose = blocks[at];
    T body[kPoseSize] = {pose[0], pose[1], pose[2]};
    if constexpr (kBefore) {
      const T* before = blocks[at + 1];
      body[0] += share * (before[0] - pose[0]);
      body[1] += share * (before[1] - pose[1]);
    }
    TagPosition(body, mount, p_w_tag);
  }

  TagMount mount_a_, mount_b_;
  double range_m_;
  double scale_;  // weight / sigma_m
  double share_a_, share_b_;
};

class InterAgentRangeFactor : public InterAgentRangeFunctor<false, false> {
 public:
  using InterAgentRangeFunctor<false, false>::InterAgentRangeFunctor;

  // Finite numbers, sigma_m > 0, weight >= 0, range_m >= 0, the shares in [0, 1].
  static bool IsValid(const InterAgentRangeMeasurement& z, std::string* error) {
    const char* problem = nullptr;
    if (!std::isfinite(z.range_m) || !std::isfinite(z.sigma_m) || !std::isfinite(z.weight) ||
        !std::isfinite(z.share_a) || !std::isfinite(z.share_b)) {
      problem = "InterAgentRangeMeasurement: every field must be finite";
    } else if (!(z.sigma_m > 0.0)) {
      problem = "InterAgentRangeMeasurement: sigma_m must be > 0";
    } else if (!(z.weight >= 0.0)) {
      problem = "InterAgentRangeMeasurement: weight must be >= 0";
    } else if (!(z.range_m >= 0.0)) {
      problem = "InterAgentRangeMeasurement: range_m must be >= 0";
    } else if (!(z.share_a >= 0.0 && z.share_a <= 1.0 && z.share_b >= 0.0 && z.share_b <= 1.0)) {
      problem = "InterAgentRangeMeasurement: share_a and share_b must be in [0, 1]";
    }
    if (problem != nullptr && error != nullptr) *error = problem;
    return problem == nullptr;
  }

  // Owned by the caller; CHECK-fails on an invalid measurement or mount.
  static ceres::CostFunction* Create(const InterAgentRangeMeasurement& z,
                                     const TagMount& mount_a,
                                     const TagMount& mount_b,
                                     PeerBlocks blocks = {}) {
    std::string error;
    CHECK(IsValid(z, &error)) << error;
    CHECK(mount_a.IsValid(&error)) << error;
    CHECK(mount_b.IsValid(&error)) << error;
    if (blocks.bias) return WithBeforeBlocks<true>(z, mount_a, mount_b, blocks);
    return WithBeforeBlocks<false>(z, mount_a, mount_b, blocks);
  }

 private:
  template <bool kBias>
  static ceres::CostFunction* WithBeforeBlocks(const InterAgentRangeMeasurement& z,
                                               const TagMount& mount_a,
                                               const TagMount& mount_b,
                                               PeerBlocks blocks) {
    if (blocks.before_a && blocks.before_b) return Make<true, true, kBias>(z, mount_a, mount_b);
    if (blocks.before_a) return Make<true, false, kBias>(z, mount_a, mount_b);
    if (blocks.before_b) return Make<false, true, kBias>(z, mount_a, mount_b);
    return Make<false, false, kBias>(z, mount_a, mount_b);
  }

  template <bool kBeforeA, bool kBeforeB, bool kBias>
  static ceres::CostFunction* Make(const InterAgentRangeMeasurement& z,
                                   const TagMount& mount_a,
                                   const TagMount& mount_b) {
    using F = InterAgentRangeFunctor<kBeforeA, kBeforeB, kBias>;
    auto* f = new F(z, mount_a, mount_b);
    if constexpr (kBias) {
      return Sized<F, kBeforeA + kBeforeB, 1>(f);
    } else {
      return Sized<F, kBeforeA + kBeforeB>(f);
    }
  }

  // The cost with kBefore earlier pose blocks among the poses, then the blocks kTail.
  template <typename F, int kBefore, int... kTail>
  static ceres::CostFunction* Sized(F* f) {
    if constexpr (kBefore == 2) {
      return new ceres::AutoDiffCostFunction<F, 1, kPoseSize, kPoseSize, kPoseSize, kPoseSize,
                                             kTail...>(f);
    } else if constexpr (kBefore == 1) {
      return new ceres::AutoDiffCostFunction<F, 1, kPoseSize, kPoseSize, kPoseSize, kTail...>(f);
    } else {
      return new ceres::AutoDiffCostFunction<F, 1, kPoseSize, kPoseSize, kTail...>(f);
    }
  }
};

}  // namespace rovar::factors
