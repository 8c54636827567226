#pragma once
// Plain measurement and state types shared by every rovar module.
//
// Conventions (see DESIGN.md): world frame x-y(-z) right-handed, lengths in metres,
// angles in radians, times as int64 nanoseconds (`t_ns`). CSV files carry times in
// seconds; io converts exactly (decimal string <-> integer ns, no float rounding).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

namespace rovar {

constexpr int64_t kNsPerSecond = 1'000'000'000;

inline double NsToSeconds(int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }
inline int64_t SecondsToNs(double t_s) {
  return static_cast<int64_t>(t_s * 1e9 + (t_s >= 0 ? 0.5 : -0.5));
}

// A fixed UWB anchor at a known position in the world frame.
struct Anchor {
  std::string id;
  Eigen::Vector3d p_w_anchor = Eigen::Vector3d::Zero();
};

// One two-way-ranging measurement between an agent's tag and an anchor (uwb.csv).
// The DW1000 diagnostics are optional; rx_power_dbm is derived from cir_power (C) and
// preamble_count (N) by the reader when the file leaves it empty (rx_power_derived).
struct UwbRange {
  int64_t t_ns = 0;
  std::string agent;
  std::string anchor;
  double range_m = 0.0;
  std::optional<double> cir_power;       // C, DW1000 CIR_PWR register (unitless)
  std::optional<double> preamble_count;  // N, DW1000 RXPACC (unitless)
  std::optional<double> rx_power_dbm;    // total received power
  std::optional<double> fp_power_dbm;    // first-path power
  bool rx_power_derived = false;         // true when computed from C and N on read
};

// Ground truth about one UwbRange (uwb_truth.csv, simulator only): same key (t, agent,
// anchor), whether the direct path was blocked, and how many walls the ray crossed.
struct UwbRangeTruth {
  int64_t t_ns = 0;
  std::string agent;
  std::string anchor;
  bool nlos = false;
  int walls_crossed = 0;
  double true_range_m = 0.0;
};

// The VO's own 2-D pose in the agent's VO frame (vo.csv), as ORB-SLAM3 outputs it, with
// the number of matched keypoints that survived outlier rejection (the paper's M).
// After a tracking loss the VO re-initialises at a new origin; `keypoints` then falls
// under the loss threshold for a stretch and the pose jumps. Odometry that is not visual
// (wheels; an empty keypoints field in vo.csv) has keypoints = kNotVisual: it is never
// "lost" and its noise is not inflated by a keypoint count.
struct VoSample {
  static constexpr int kNotVisual = -1;

  int64_t t_ns = 0;
  std::string agent;
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  int keypoints = 0;
  // The odometry's height in its own frame (vo.csv's optional z column: a drone's
  // lidar- or visual-inertial odometry), when it gives one.
  std::optional<double> z;

  bool visual() const { return keypoints != kNotVisual; }
};

// Raw IMU sample in the body frame (imu.csv, optional).
struct ImuSample {
  int64_t t_ns = 0;
  std::string agent;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();   // m/s^2
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();  // rad/s
};

// UWB range between two agents' tags (inter_agent_uwb.csv, optional).
struct InterAgentRange {
  int64_t t_ns = 0;
  std::string agent;
  std::string peer;
  double range_m = 0.0;
};

// Ground-truth position in the world frame (gt.csv); z optional.
struct GtSample {
  int64_t t_ns = 0;
  std::string agent;
  double x = 0.0;
  double y = 0.0;
  std::optional<double> z;
};

}  // namespace rovar
