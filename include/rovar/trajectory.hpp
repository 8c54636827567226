#pragma once
// Estimated trajectories, one per agent, and their TUM text form
// (`t x y z qx qy qz qw`, times in seconds), which evo and the TUM tools read.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rovar {

struct TrajectoryPoint {
  int64_t t_ns = 0;
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  // Optional 2x2 (x, y) position covariance, for trackers that produce one.
  std::optional<Eigen::Matrix2d> cov_xy;

  double Yaw() const;  // heading about world z
};

struct Trajectory {
  std::string agent;
  std::vector<TrajectoryPoint> points;  // strictly increasing t_ns
};

// Several agents' trajectories, keyed by agent id.
using Trajectories = std::map<std::string, Trajectory>;

// Builds a planar point at height z with heading yaw.
TrajectoryPoint MakePlanarPoint(int64_t t_ns, double x, double y, double z, double yaw);

// Reads a TUM trajectory. Lines starting with '#' and blank lines are ignored; commas
// are accepted as separators as well as spaces. Validates 8 numeric columns, finite
// values, a unit quaternion (normalised if within 1e-3 of unit norm, else an error) and
// strictly increasing times. Throws DataError naming file, line and column.
Trajectory ReadTum(const std::string& path, const std::string& agent);

// A documented recovery for TUM files that repeat a timestamp (two of evo's real files
// do: V102.txt line 433, fr2_desk_groundtruth.txt line 10863). The default is strict.
struct TumReadOptions {
  // When true, a row whose time equals the previous kept row's time is dropped (the
  // first row of a run of equal times is kept, whatever its pose) instead of being an
  // error; each drop is counted and described in TumReadReport. Times that go
  // backwards stay an error.
  bool drop_repeated_times = false;
};
struct TumReadReport {
  int rows_read = 0;                  // rows kept
  int rows_dropped = 0;               // rows dropped by drop_repeated_times
  std::vector<std::string> messages;  // one "FILE:LINE:1 (t): ..." per dropped row
};
// ReadTum with options; `report` (optional) receives the counts and messages. With
// default options it behaves exactly as ReadTum(path, agent).
Trajectory ReadTum(const std::string& path,
                   const std::string& agent,
                   const TumReadOptions& options,
                   TumReadReport* report = nullptr);

// Writes `t x y z qx qy qz qw` with 9 decimals for time, 6 for the rest.
void WriteTum(const Trajectory& trajectory, const std::string& path);

// Writes DIR/<agent>.tum for every agent; reads them back (every *.tum in DIR).
void WriteTrajectories(const Trajectories& trajectories, const std::string& dir);
Trajectories ReadTrajectories(const std::string& dir);

}  // namespace rovar
