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
  kHeight,     // tag height (world z, m) of one agent at one node time
};

struct StateKey {
  StateKind kind = StateKind::kPose;
  std::string name;  // kPose, kHeight: the agent; kRangeBias: the anchor
  int64_t t_ns = 0;  // kPose, kHeight: the node time; kRangeBias: 0

  static StateKey Pose(const std::string& agent, int64_t t_ns) {
    return {StateKind::kPose, agent, t_ns};
  }
  static StateKey RangeBias(const std::string& anchor) {
    return {StateKind::kRangeBias, anchor, 0};
  }
  static StateKey Height(const std::string& agent, int64_t t_ns) {
    return {StateKind::kHeight, agent, t_ns};
  }
  int Size() const { return kind == StateKind::kPose ? 3 : 1; }
  // Which entries are angles (wrapped in differences): the pose's yaw.
  bool IsAngle(int i) const { return kind == StateKind::kPose && i == 2; }

  bool operator<(const StateKey& o) const {
    return std::tie(kind, name, t_ns) < std::tie(o.kind, o.name, o.t_ns);
  }
  bool operator==(const StateKey& o) const {
    return kind == o.kind && name == o.name && t_ns == o.t_ns;
  }
  bool operator!=(const StateKey& o) const { return !(*this == o); }
};

inline std::ostream& operator<<(std::ostream& out, const StateKey& key) {
  if (key.kind == StateKind::kPose) return out << "pose(" << key.name << ", " << key.t_ns << " ns)";
  if (key.kind == StateKind::kHeight) {
    return out << "height(" << key.name << ", " << key.t_ns << " ns)";
  }
  return out << "bias(" << key.name << ")";
}

}  // namespace rovar::graph
