#pragma once
// 2-D pose helpers shared by every factor (STYLE.md section 3).
//
// A pose block is double[kPoseSize] = {x, y, yaw}: the body frame b in the world frame w
// (metres, radians). The world frame is the anchors' frame, z up, the floor at z = 0.
// There is no manifold: yaw is a plain number and every angle difference inside a
// residual goes through NormalizeAngle, so yaw may leave (-pi, pi] during a solve without
// changing any residual.
//
// The UWB tag on the body (TagMount):
//   p_w_tag = (x, y, z_tag) + (R(yaw) * (p_b_tag.x, p_b_tag.y), 0)
// z_tag is the tag's height above the floor: tag_height_m (a recording's
// meta.tag_height_m) for a planar agent, or the node's height state (graph::StateKind::
// kHeight, a block of its own) when TagMount::height_state. The lever arm's horizontal
// part rotates with yaw; its z is already inside z_tag and is ignored.

#include <ceres/jet.h>

#include <Eigen/Core>
#include <cmath>
#include <string>

namespace rovar::factors {

constexpr int kPoseSize = 3;  // {x, y, yaw}
constexpr double kPi = 3.14159265358979323846;

struct TagMount {
  // The tag height above the floor (world z): fixed (planar), or with height_state the
  // height prior's mean and the first node's guess.
  double tag_height_m = 0.0;
  Eigen::Vector3d p_b_tag = Eigen::Vector3d::Zero();  // lever arm in the body frame; z unused
  // The height is a state of every node: held by a prior of height_sigma_m around
  // tag_height_m (> 0), or free (0; its first node gets a weak start prior).
  bool height_state = false;
  double height_sigma_m = 0.0;

  // Finite numbers, height_sigma_m >= 0.
  bool IsValid(std::string* error) const {
    if (std::isfinite(tag_height_m) && p_b_tag.allFinite() && std::isfinite(height_sigma_m) &&
        height_sigma_m >= 0.0) {
      return true;
    }
    if (error != nullptr) {
      *error = "TagMount: tag_height_m and p_b_tag must be finite, height_sigma_m >= 0";
    }
    return false;
  }
};

// a wrapped to (-pi, pi]. Works for double and ceres::Jet: the floor term is a constant
// step, so the derivative is 1 everywhere (the wrap is a jump, not a kink).
template <typename T>
T NormalizeAngle(const T& a) {
  using std::floor;
  const double two_pi = 2.0 * kPi;
  T out = a + two_pi * floor((kPi - a) / two_pi);
  // Rounding can leave the result one ulp outside the interval; fold it back.
  if (out > kPi) out -= two_pi;
  if (out <= -kPi) out += two_pi;
  return out;
}

// out = R(yaw) * in, R(yaw) = [cos -sin; sin cos]. in and out must not alias.
template <typename T>
void RotateYaw(const T& yaw, const T in[2], T out[2]) {
  using std::cos;
  using std::sin;
  const T c = cos(yaw), s = sin(yaw);
  out[0] = c * in[0] - s * in[1];
  out[1] = s * in[0] + c * in[1];
}

// World position of the tag (metres) for the pose {x, y, yaw} at tag height z_tag; see
// the file comment.
template <typename T>
void TagPosition(const T* pose_w_b, const T& z_tag, const TagMount& mount, T p_w_tag[3]) {
  const T lever_b[2] = {T(mount.p_b_tag.x()), T(mount.p_b_tag.y())};
  T lever_w[2];
  RotateYaw(pose_w_b[2], lever_b, lever_w);
  p_w_tag[0] = pose_w_b[0] + lever_w[0];
  p_w_tag[1] = pose_w_b[1] + lever_w[1];
  p_w_tag[2] = z_tag;
}

// The same at the mount's fixed height.
template <typename T>
void TagPosition(const T* pose_w_b, const TagMount& mount, T p_w_tag[3]) {
  TagPosition(pose_w_b, T(mount.tag_height_m), mount, p_w_tag);
}

}  // namespace rovar::factors
