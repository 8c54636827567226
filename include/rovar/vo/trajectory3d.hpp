#pragma once
// Timed SE(3) trajectories of external VO/SLAM estimates and their ground truths, read
// from the formats of evo's test data (../shared/data/MichaelGrupp+evo/test/data):
//
//   TUM     `t tx ty tz qx qy qz qw` (seconds; rovar::ReadTum's rules, see trajectory.hpp)
//   KITTI   12 numbers per line: the 3x4 [R | t] of T_w_b, row-major, no times; the
//           times come from a second file with one time in seconds per line
//           (KITTI_00_gt_times.txt), line k timing pose line k
//   EuRoC   ASL ground-truth csv: a '#timestamp...' header line, then
//           `t_ns, px, py, pz, qw, qx, qy, qz[, vx, vy, vz, bgx, bgy, bgz, bax, bay, baz]`
//           (8 or 17 columns as the header says; times in integer ns; q w first)
//
// Frames: each pose is T_w_b, the file's body frame b in the file's world frame w, as
// the file defines them (ORB-SLAM: the camera's OpenCV optical frame in the first
// camera frame; KITTI GT: the left camera in the first camera frame; EuRoC GT: the IMU
// in the Vicon world, z up). Positions in metres.
//
// Every reader is strict: a bad line throws rovar::DataError naming file, line (1-based)
// and column (1-based field index); rotations must be proper (KITTI: |R^T R - I| <= 1e-3
// and det > 0, then re-orthonormalised; quaternions within 1e-3 of unit norm, then
// normalised); times must strictly increase. Nothing is dropped silently: the only
// recovery is TumReadOptions::drop_repeated_times for TUM files, which reports each row.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "rovar/trajectory.hpp"
#include "rovar/types.hpp"

namespace rovar::vo {

struct TimedPose {
  int64_t t_ns = 0;
  Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
};

struct Trajectory3d {
  std::string source;            // the file it came from (for messages)
  std::vector<TimedPose> poses;  // strictly increasing t_ns

  bool empty() const { return poses.empty(); }
  size_t size() const { return poses.size(); }
  // Summed distance between consecutive positions, metres.
  double PathLengthM() const;
  // Last time minus first time, seconds (0 for fewer than two poses).
  double DurationS() const;
};

// TUM file -> Trajectory3d (through rovar::ReadTum with the given options).
Trajectory3d ReadTum3d(const std::string& path,
                       const TumReadOptions& options = {},
                       TumReadReport* report = nullptr);

// A rovar::Trajectory (quaternion + position per point) as a Trajectory3d.
Trajectory3d FromTrajectory(const Trajectory& trajectory, const std::string& source);

// KITTI poses file + its times file. The two must have the same number of data lines
// (blank lines at the end are ignored; '#' lines are not allowed in KITTI files).
Trajectory3d ReadKittiPoses(const std::string& poses_path, const std::string& times_path);

// EuRoC ASL ground-truth csv (state_groundtruth_estimate0/data.csv or a Vicon data.csv).
Trajectory3d ReadEurocGroundTruth(const std::string& path);

}  // namespace rovar::vo
