#pragma once
// VO drift measured against ground truth, with evo's relative pose error (RPE) and a
// heading drift per minute. Used on the real ORB-SLAM / S-PTAM / EuRoC estimates of
// evo's test data and on simulated recordings (vo.csv vs gt.csv), so that the
// simulator's VO drift model (config/sim/vo_model.yaml) can be set from real figures.
//
// Definitions (P = estimate, Q = GT, poses T_w_b as 4x4 SE(3); i < j two associated
// poses):
//   Association: for each estimate pose, the GT pose nearest in time, accepted when
//     |t_gt - t_est| <= max_time_diff_s (evo's --t_max_diff, default 0.01 s; evo
//     iterates the shorter trajectory, which is the estimate here). No interpolation.
//   Alignment: kNone, or kSim3 (Umeyama with scale of the associated estimate positions
//     onto the GT's, evo -as): RPE is invariant to a rigid alignment, so only the scale
//     s matters; every estimate translation is multiplied by s before anything else.
//     Monocular trajectories are scale-free and need it; the result says which was used.
//   RPE pairs (evo --delta 1 --delta_unit m, consecutive pairs, evo's
//     filter_pairs_by_path): walking the associated estimate poses, the path length
//     accumulates |p_k - p_{k-1}|; each time it reaches delta_m the pose index is kept
//     and the accumulator reset; pairs are consecutive kept indices. With all_pairs
//     (evo --all_pairs), every start index i pairs with the first j whose estimate path
//     from i reaches delta_m, kept when that path is within delta_m (1 + delta_rel_tol).
//   RPE error: E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j); rpe_m = |translation(E)| (metres, what
//     evo prints for delta 1 m); rpe_ratio = rpe_m / L, L the estimate's path length
//     from i to j (m per m; x 100 for %); rpe_rot_deg = the rotation angle of E.
//   Heading drift: windows (i, j) start every window_step_s (the first pose, then the
//     first pose at least window_step_s after the previous start), j is the first pose
//     with t_j - t_i >= window_s, kept when t_j - t_i <= window_s (1 + window_rel_tol).
//     The relative rotation error R_E = rotation(E) acts in the GT body frame j; its
//     yaw part is phi = log(R_E) . u_j with u_j = R_Qj^T up_w the GT world's up axis in
//     that frame (so for planar poses phi = wrap((yaw_Pj - yaw_Pi) - (yaw_Qj - yaw_Qi))).
//     heading_deg_per_min = |phi| (180 / pi) 60 / (t_j - t_i). Windows overlap (a 99 s
//     trajectory gives ~40 of them), so they are not independent samples.
//   Segments: pairs and windows never span two segments (the planar VO's
//     re-initialisations); the real trajectories are one segment.
// Statistics are eval::ComputeStats (median, p90 interpolated as numpy's 'linear').

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rovar/eval/metrics.hpp"
#include "rovar/recording.hpp"
#include "rovar/vo/trajectory3d.hpp"

namespace rovar::vo {

enum class DriftAlignment { kNone, kSim3 };
// "none" | "sim3"; ParseDriftAlignment throws DataError listing the valid values.
DriftAlignment ParseDriftAlignment(const std::string& text);
std::string DriftAlignmentName(DriftAlignment alignment);

struct DriftOptions {
  double max_time_diff_s = 0.01;  // association tolerance (evo --t_max_diff)
  DriftAlignment alignment = DriftAlignment::kNone;
  double delta_m = 1.0;         // RPE pair spacing, path length on the (scaled) estimate
  bool all_pairs = false;       // evo --all_pairs
  double delta_rel_tol = 0.1;   // all_pairs only: path at most delta_m (1 + tol)
  double window_s = 60.0;       // heading drift window
  double window_step_s = 1.0;   // spacing of window starts
  double window_rel_tol = 0.1;  // a window lasts at most window_s (1 + tol)
  // The GT world's up axis (unit after normalisation): +z for TUM mocap and EuRoC
  // Vicon; -y for KITTI, whose world is the first camera's optical frame (y down).
  Eigen::Vector3d up_w = Eigen::Vector3d::UnitZ();

  bool IsValid(std::string* error) const;
};

struct DriftResult {
  int n_estimate = 0;    // estimate poses given
  int n_gt = 0;          // GT poses given
  int n_associated = 0;  // estimate poses with a GT pose within max_time_diff_s
  DriftAlignment alignment = DriftAlignment::kNone;
  double scale = 1.0;          // Sim(3) scale applied to the estimate (1 for kNone)
  double path_length_m = 0.0;  // associated (scaled) estimate path, summed over segments
  double gt_path_length_m = 0.0;
  double duration_s = 0.0;  // associated span, summed over segments

  std::vector<double> rpe_m, rpe_ratio, rpe_rot_deg;  // one per RPE pair
  std::vector<double> heading_deg_per_min;            // one per heading window
  eval::ErrorStats rpe_m_stats, rpe_ratio_stats, rpe_rot_deg_stats, heading_stats;
};

// Drift of a 3-D estimate against its GT. Throws DataError on invalid options and when
// fewer than two poses associate (with the time spans of both, to spot a time offset).
DriftResult ComputeDrift(const Trajectory3d& estimate,
                         const Trajectory3d& gt,
                         const DriftOptions& options = {});

// ---- the planar VO of a recording (vo.csv vs gt.csv) ----------------------------

struct PlanarDriftOptions {
  DriftOptions drift;  // max_time_diff_s unused (GT is interpolated), alignment kNone
  // GT position linearly interpolated at each VO time (eval::InterpolateGt), refused
  // beyond this from the nearest GT sample.
  double gt_max_gap_s = 0.1;
  // GT heading: the direction of travel (the simulator's yaw is the path tangent),
  // atan2 of p(t + h) - p(t - h) with h = heading_half_window_s; undefined (the VO pose
  // is not associated) below min_speed_mps, e.g. while turning on the spot.
  double heading_half_window_s = 0.1;
  double min_speed_mps = 0.2;
  // VO samples with fewer keypoints (tracking lost) are left out, and the stream is
  // split into segments there and at every jump to a new VO origin: a step faster than
  // max_speed_mps or a gap longer than max_gap_s (the rule of vo_deltas.hpp).
  int min_keypoints = 100;
  double max_speed_mps = 8.0;
  double max_gap_s = 0.5;

  bool IsValid(std::string* error) const;
};

// One agent's VO (time-ordered) against its GT (eval::GtOfAgent).
DriftResult ComputePlanarDrift(const std::vector<VoSample>& vo,
                               const std::vector<GtSample>& gt,
                               const PlanarDriftOptions& options = {});

// Every agent of a recording, pooled: the per-pair values are concatenated and the
// statistics recomputed; counts and lengths are summed; scale stays 1.
DriftResult ComputeRecordingDrift(const Recording& recording,
                                  const PlanarDriftOptions& options = {});

// Concatenates results (the same as ComputeRecordingDrift's pooling).
DriftResult PoolDrift(const std::vector<DriftResult>& results);

// ---- the real estimators of evo's test data ---------------------------------------

enum class TrajectoryFormat { kTum, kKitti, kEuroc };

// One estimate against its GT in ../shared/data/MichaelGrupp+evo/test/data.
struct RealDriftCase {
  std::string name;      // e.g. "fr2_desk ORB-SLAM2 RGB-D"
  std::string estimate;  // file name in the folder
  TrajectoryFormat estimate_format = TrajectoryFormat::kTum;
  std::string gt;  // file name in the folder
  TrajectoryFormat gt_format = TrajectoryFormat::kTum;
  std::string times;     // KITTI: the times file of both
  bool indoor = true;    // the simulator's drift model is fitted to indoor rows only
  bool fitted = false;   // one of the rows the VO model is set from
  DriftOptions options;  // alignment (Sim(3) for monocular), up axis
  std::string note;
};

// The cases measured (fr2_desk ORB-SLAM2 RGB-D and mono keyframes, fr1_xyz rgbdslam,
// KITTI 00 ORB-SLAM2 and S-PTAM, EuRoC V1_02). TUM files are read with
// drop_repeated_times (V102.txt and fr2_desk_groundtruth.txt repeat one time each).
std::vector<RealDriftCase> EvoDriftCases();

struct RealDriftRow {
  RealDriftCase drift_case;
  DriftResult result;
  int rows_dropped = 0;               // TUM rows dropped (repeated times), both files
  std::vector<std::string> messages;  // which rows, file:line
};

// Reads and measures every case in `evo_data_dir` (the folder with the files). Throws
// DataError when a file is missing or malformed.
std::vector<RealDriftRow> MeasureEvoDrift(
    const std::string& evo_data_dir, const std::vector<RealDriftCase>& cases = EvoDriftCases());

// A fixed-width table of the rows: estimator, alignment (scale), poses associated,
// pairs, RPE per metre median / p90 [%], evo RPE median [m], windows, heading drift
// median / p90 [deg/min], and the dropped rows as notes.
std::string FormatDriftTable(const std::vector<RealDriftRow>& rows);

}  // namespace rovar::vo
