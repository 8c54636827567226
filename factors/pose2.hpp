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
//   p_w_tag = (x, y, tag_height_m) + (R(yaw) * (p_b_tag.x, p_b_tag.y), 0)
// tag_height_m is the tag's height above the floor (a recording's meta.tag_height_m);
// the lever arm's horizontal part rotates with yaw; its z is already inside tag_height_m
// and is ignored.

#include <ceres/jet.h>

#include <Eigen/Core>
#include <cmath>
#include <string>

namespace rovar::factors {

constexpr int kPoseSize = 3;  // {x, y, yaw}
constexpr double kPi = 3.14159265358979323846;

struct TagMount {
  double tag_height_m = 0.0;                          // tag height above the floor (world z)
  Eigen::Vector3d p_b_tag = Eigen::Vector3d::Zero();  // lever arm in the body frame; z unused

  // Finite numbers only.
  bool IsValid(std::string* error) const {
    if (std::isfinite(tag_height_m) && p_b_tag.allFinite()) return true;
    if (error != nullptr) *error = "TagMount: tag_height_m and p_b_tag must be finite";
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

// World position of the tag (metres) for the pose {x, y, yaw}; see the file comment.
template <typename T>
void TagPosition(const T* pose_w_b, const TagMount& mount, T p_w_tag[3]) {
  const T lever_b[2] = {T(mount.p_b_tag.x()), T(mount.p_b_tag.y())};
  T lever_w[2];
  RotateYaw(pose_w_b[2], lever_b, lever_w);
  p_w_tag[0] = pose_w_b[0] + lever_w[0];
  p_w_tag[1] = pose_w_b[1] + lever_w[1];
  p_w_tag[2] = T(mount.tag_height_m);
}

}  // namespace rovar::factors
