#pragma once
// Typed keys of the factor graph's variables (STYLE.md section 2: GTSAM's LabeledSymbol
// "xB7", pose 7 of robot B). Outside the Ceres adapter (src/graph/factor_graph.cpp) a
// variable is named by its key, never by a raw double*.

#include <cstdint>
#include <ostream>
#include <string>
#include <tuple>

namespace rovar::graph {

enum class StateKind {
  kPose,       // x, y (world, m), yaw (rad): one agent at one node time
  kRangeBias,  // constant range bias of one anchor (m), shared by every agent
  kPeerBias,   // constant range bias of one pair of agents' tags (m)
  kHeight,     // tag height (world z, m) of one agent at one node time
  // An inertial agent's IMU states at one node time (factors/imu_factor.hpp):
  kTilt,      // roll, pitch (rad) of the body under the pose's yaw: R = Rz Ry Rx
  kVelocity,  // v_w_b (world frame, m/s)
  kGyroBias,  // gyroscope bias (rad/s)
  kAccBias,   // accelerometer bias (m/s^2)
};

struct StateKey {
  StateKind kind = StateKind::kPose;
  std::string name;  // kRangeBias: the anchor; kPeerBias: "a|b" (the two agents in
                     // order); every other kind: the agent
  int64_t t_ns = 0;  // the biases: 0; every other kind: the node time

  static StateKey Pose(const std::string& agent, int64_t t_ns) {
    return {StateKind::kPose, agent, t_ns};
  }
  static StateKey RangeBias(const std::string& anchor) {
    return {StateKind::kRangeBias, anchor, 0};
  }
  static StateKey PeerBias(const std::string& a, const std::string& b) {
    return {StateKind::kPeerBias, a < b ? a + "|" + b : b + "|" + a, 0};
  }
  static StateKey Height(const std::string& agent, int64_t t_ns) {
    return {StateKind::kHeight, agent, t_ns};
  }
  // A state of `kind` of the pose node `pose` (same agent and time).
  static StateKey Of(StateKind kind, const StateKey& pose) { return {kind, pose.name, pose.t_ns}; }
  int Size() const {
    switch (kind) {
      case StateKind::kPose:
      case StateKind::kVelocity:
      case StateKind::kGyroBias:
      case StateKind::kAccBias:
        return 3;
      case StateKind::kTilt:
        return 2;
      case StateKind::kRangeBias:
      case StateKind::kPeerBias:
      case StateKind::kHeight:
        return 1;
    }
    return 1;
  }
  // Which entries are angles (wrapped in differences): the pose's yaw, the tilt's two.
  bool IsAngle(int i) const {
    return (kind == StateKind::kPose && i == 2) || kind == StateKind::kTilt;
  }
  // A state of one agent at one node time (marginalised with its pose).
  bool PerNode() const { return kind != StateKind::kRangeBias && kind != StateKind::kPeerBias; }

  bool operator<(const StateKey& o) const {
    return std::tie(kind, name, t_ns) < std::tie(o.kind, o.name, o.t_ns);
  }
  bool operator==(const StateKey& o) const {
    return kind == o.kind && name == o.name && t_ns == o.t_ns;
  }
  bool operator!=(const StateKey& o) const { return !(*this == o); }
};

inline const char* KindName(StateKind kind) {
  switch (kind) {
    case StateKind::kPose:
      return "pose";
    case StateKind::kRangeBias:
      return "bias";
    case StateKind::kPeerBias:
      return "peer_bias";
    case StateKind::kHeight:
      return "height";
    case StateKind::kTilt:
      return "tilt";
    case StateKind::kVelocity:
      return "velocity";
    case StateKind::kGyroBias:
      return "gyro_bias";
    case StateKind::kAccBias:
      return "acc_bias";
  }
  return "?";
}

inline std::ostream& operator<<(std::ostream& out, const StateKey& key) {
  out << KindName(key.kind) << "(" << key.name;
  if (key.PerNode()) out << ", " << key.t_ns << " ns";
  return out << ")";
}

}  // namespace rovar::graph
