#pragma once
// External VO import: a 3-D TUM trajectory from any VO/SLAM system (ORB-SLAM3, S-PTAM,
// rgbdslam, ...) -> the planar VoSample stream of vo.csv (x, y, yaw, keypoints), as
// `rovar import-vo` writes it.
//
// Conventions of the input (VoImportOptions::convention):
//   kCamera  poses are T_v_c of the camera's OpenCV optical frame (z forward, x right,
//            y down), ORB-SLAM's default. The VO world is the first camera frame: every
//            pose is first re-expressed relative to the first one (T_c0_ck =
//            T_v_c0^-1 T_v_ck, so a file in any world gives the same output), then
//            turned into the body frame of rovar/vo/camera.hpp (x forward, y left, z up;
//            camera at the body origin, no pitch or roll):
//              T_b0_bk = R_bc T_c0_ck R_bc^T,  R_bc = RotationBodyFromCamera().
//            The planar VO frame is therefore the first body pose (origin 0, yaw 0),
//            and its ground plane is the first camera's level (x-z optical) plane: the
//            camera is assumed level at the start, as camera.hpp mounts it.
//   kBody    poses are T_v_b of a body frame x forward, y left, z up, in a VO world
//            whose z is up (e.g. a VIO with gravity); used as they are.
// Projection onto the ground plane: x, y = the body position's world x, y (z dropped);
// yaw = atan2(R(1,0), R(0,0)), the heading of the body x axis projected onto the
// ground (the ZYX yaw). Units: metres, radians in (-pi, pi], times ns.
//
// Keypoints (the paper's M): from an optional text file, one `t keypoints` per line
// (time in seconds, a non-negative integer; spaces, tabs or a comma between; '#'
// comment and blank lines ignored; times strictly increasing). Each pose takes the row
// with the nearest time, which must be within keypoints_max_dt_s, else a DataError
// names the pose time and the nearest row. Without a file every pose gets
// kDefaultKeypoints, and ImportReport says so.

#include <string>
#include <vector>

#include "rovar/trajectory.hpp"
#include "rovar/types.hpp"
#include "rovar/vo/trajectory3d.hpp"

namespace rovar::vo {

// M given to every pose when there is no keypoints file: the paper's median of matched
// keypoints in a bright room (Fig. 5a, ~570), well above the ~100 tracking-loss level,
// so downstream code treats every imported pose as well tracked.
constexpr int kDefaultKeypoints = 570;

enum class VoConvention { kCamera, kBody };
// "camera" | "body"; ParseVoConvention throws DataError listing the valid values.
VoConvention ParseVoConvention(const std::string& text);
std::string VoConventionName(VoConvention convention);

struct VoImportOptions {
  std::string agent;  // agent id for every sample (io::IsValidId)
  VoConvention convention = VoConvention::kCamera;
  // Nearest keypoints row accepted within this of the pose time, seconds (0 = exact).
  double keypoints_max_dt_s = 0.01;
  // TUM reading; drop_repeated_times recovers files that repeat a timestamp.
  TumReadOptions tum;

  bool IsValid(std::string* error) const;
};

struct KeypointRow {
  int64_t t_ns = 0;
  int keypoints = 0;
  int line = 0;  // 1-based line in the file
};

// Reads a keypoints file (format above); throws DataError with file, line, column.
std::vector<KeypointRow> ReadKeypoints(const std::string& path);

struct ImportReport {
  int poses = 0;
  TumReadReport tum;             // rows read and dropped from the TUM file
  std::string keypoints_source;  // the file, or "default constant 570 (no keypoints file)"
  int keypoints_exact = 0;       // poses whose keypoints row has the same time
  int keypoints_nearest = 0;     // poses matched to a row within keypoints_max_dt_s
  double path_length_m = 0.0;    // planar path of the output
  double duration_s = 0.0;
};

// The planar samples of a 3-D trajectory (convention and projection above); keypoints
// from `keypoints` (nullptr: kDefaultKeypoints). `source` names the trajectory in
// errors.
std::vector<VoSample> ProjectToVoSamples(const Trajectory3d& trajectory,
                                         const std::vector<KeypointRow>* keypoints,
                                         const std::string& keypoints_path,
                                         const VoImportOptions& options,
                                         ImportReport* report = nullptr);

// Reads the TUM file (and the keypoints file when keypoints_path is not empty) and
// returns the VoSample stream. Throws DataError on invalid options or bad input.
std::vector<VoSample> ImportVo(const std::string& tum_path,
                               const std::string& keypoints_path,
                               const VoImportOptions& options,
                               ImportReport* report = nullptr);

}  // namespace rovar::vo
