#pragma once
// Importers: real UWB datasets (../shared/data, each with its NOTES.md) -> rovar::Recording,
// so that `rovar inspect`, the trackers and `rovar eval` run on them. Write the result
// with rovar::WriteRecording; it passes rovar::ReadRecording (strict) unchanged.
//
// Common rules (every importer):
// - Times become int64 ns exactly (decimal strings are never rounded through a double,
//   except where the source itself writes times as a float, said below). t = 0 is the
//   earliest time of any UWB, GT or VO row of the run on the common clock (after any
//   clock offset), so no row is lost to a negative time; ImportReport::origin_ns keeps
//   the source time of t = 0.
// - Lengths in metres, powers in dBm, world frame = the dataset's own (mocap or local
//   metric) frame, x-y-z right-handed, z up.
// - Every stream is sorted by time (stable, file order kept for equal times). A row
//   exactly equal to an earlier one with the same key is a duplicate and is dropped; a
//   row with the same key (t[, anchor]) but other values is dropped too, the first kept.
//   Both are counted in ImportReport, as is every other skipped row or value (missing
//   range, range <= 0 or > max_range_m, GT filter). Nothing is dropped silently.
// - A parse problem (bad number, bad date, wrong column count, bad header, missing
//   file, inconsistent anchor) throws rovar::DataError naming file, line and column.
//
// Datasets (kinds):
//   "rcv"         cjhhalla/RCV_uwb_dataset sequenceN: one drone, 4 anchors a1..a4,
//                 range + Rxpower [dBm] (no CIR power / preamble count), Qualisys GT
//                 x,y,z. Times are local date-time strings without a timezone; both
//                 anchor_K.csv and gt.csv are taken to be on the same wall clock (read
//                 as naive time, no DST change inside a sequence).
//   "lias"        LIAS-CUHKSZ planar trolley, Planar_Dataset/Dynamic, run fast | mid
//                 (the slow UWB file is not in the snapshot): 8 anchors a0..a7, 3 tags ->
//                 agents t0, t1, t2, GT per tag = mocap centroid + R(yaw) * lever arm;
//                 meta tag_height_m = the median GT tag z (flat floor).
//   "cucudasluv"  cucudasluv/UWB-dataset Dynamic_measurements run (e.g.
//                 LOS/Trajectory_A/Case_1): one tag, 4 anchors A3 A5 A9 A12 (ids from
//                 the A<id>.csv names), range + rssi / rssi_fp [dBm], RTK GT with the tag
//                 1 m above the GT point.
//   "librsf"      TUC-ProAut/libRSF datasets/Indoor_UWB: a 30 s planar robot run, agent
//                 "a0", 4 anchors (module ids 105, 107, 108, 109, z = 0), ranges only,
//                 vo.csv = the differential-drive wheel odometry integrated into a pose
//                 in its own frame (not VO: keypoints = kOdometryKeypoints), 2-D GT,
//                 tag_height_m 0 (the data are planar; src/io/import_librsf.cpp).
//   "ntuviral"    NTU VIRAL via ntdathp/slam-uwb-calibration + ntu-aris/ntuviral_gt,
//                 run = sequence (eee_01, ...): a drone, agent "drone" = one UWB antenna,
//                 3 anchors in the SLAM frame of the site's sequence _01, vo.csv = SLICT
//                 lidar-inertial odometry at that antenna with its z (keypoints =
//                 kOdometryKeypoints), no tag_height_m (the height is a state),
//                 GT = the Leica prism track brought into the anchor frame by fitted
//                 rigid transforms (no published one exists; src/io/import_ntuviral.cpp).
//   "isas"        KIT-ISAS/SFUISE dataset/csv, run ISAS-Walk1 (the default): a pedestrian
//                 with a UWB tag and an IMU (no camera), agent "a0", 5 anchors by id,
//                 the valid and renewed ranges (no powers: undocumented units), imu.csv,
//                 GT = the Vive tracker brought into the anchor frame by a rigid 6-DoF
//                 fit of the ranges, turned to z up (its anchor frame has z down), no tag
//                 height (0.8-1.8 m); baseline "device" = the UWB device's own fix
//                 (src/io/import_isas.cpp).
//
// Odometry that is not VO (librsf, ntuviral) has no keypoint count: vo.csv carries
// kOdometryKeypoints on every row, so the VO consumers treat it as always tracked.

#include <map>
#include <string>
#include <vector>

#include "rovar/recording.hpp"
#include "rovar/trajectory.hpp"

namespace rovar::io {

// keypoints written for odometry that is not VO (well above vo::VoFeaturesOptions'
// loss_keypoints of 100).
constexpr int kOdometryKeypoints = 500;

struct ImportOptions {
  // Which run of the dataset. rcv: optional sequence folder under the source folder
  // (e.g. "sequence3"; empty: the source folder is the sequence). lias: "fast" | "mid"
  // (required). cucudasluv: path of the case folder relative to the source folder
  // (e.g. "LOS/Trajectory_A/Case_1"; empty: the source folder is the case folder).
  // librsf: empty (one run). ntuviral: the sequence, e.g. "eee_01" (empty: the first
  // sequence in data/distance, eee_01). isas: the walk (empty: ISAS-Walk1).
  std::string run;
  // Ranges longer than this [m] are skipped and counted (ReadOptions::max_range_m, so
  // the written recording reads back). Ranges <= 0 are always skipped (no measurement).
  double max_range_m = limits::kDefaultMaxRangeM;

  // lias: added to the UWB times to put them on the mocap clock [s]: t_mocap = t_uwb +
  // offset. NOTES.md suggests -0.2 s, but that was found with the quaternion order
  // unresolved; with the orientation below, the tag range residuals (per-link bias
  // removed) are tightest at ~0 s on run fast and ~-0.1 s (a flat minimum, 1.5% below
  // 0 s) on the slower run mid, while -0.2 s widens them by ~45% on run fast
  // (importers_test, OrientationAndClockOffsetFromData). Default 0: no correction.
  double lias_uwb_clock_offset_s = 0.0;
  // lias: how the 4 quaternion numbers c0..c3 of motion_capture_*.csv give the trolley
  // orientation. "yaw" (default): yaw = 2 atan2(c2, c1), i.e. qw = c1, qz = c2, found
  // from the data (tag range residuals 4x tighter than with the README order, and the
  // direction of travel; src/io/import_lias.cpp); c0 and c3 are a tilt under 2.2 degrees
  // whose x/y assignment the data cannot tell, ignored (< 1 cm at the tags).
  // "readme_wxyz": the README's order qw,qx,qy,qz (contradicted by the data, kept for
  // the check). "none": tags at centroid + lever arm, unrotated.
  std::string lias_orientation = "yaw";

  // cucudasluv: the tag is this far above the GT point [m] (authors' evaluation code):
  // gt z = trajectory z + offset, and meta tag_height_m = offset (ground at z ~ 0).
  double cucudasluv_tag_above_gt_m = 1.0;
  // cucudasluv: GT rows with |trajectory z| >= this [m] are dropped, as the authors do.
  double cucudasluv_max_abs_gt_z_m = 0.5;

  // ntuviral: the Leica GT folder (<dir>/<run>/ground_truth.csv); empty: the sibling
  // folder ntu-aris+ntuviral_gt of the source folder.
  std::string ntuviral_gt_dir;
  // ntuviral: the UWB antenna that is the agent, "TAG.ANTENNA": 200.0 | 200.1 | 201.0 |
  // 201.1 (anchor_estimator_params.yaml antenna_offset). 200.0: the smallest range
  // residual spread on eee_01 (MAD 0.14 m against the odometry; others 0.15..0.22 m).
  std::string ntuviral_antenna = "200.0";
  // ntuviral: "slant" (default): the ranges as measured (minus the ranging bias of
  // anchor_estimator_params.yaml), the tag's height a state (no meta tag_height_m);
  // "reduced": each range re-projected to the tag flying at tag_height_m (the median GT
  // antenna z, written to meta.yaml: a planar projection that reads the GT), using the
  // tag's altitude from the SLAM odometry at the range time: r' = sqrt(r^2 - (z_tag -
  // z_a)^2 + (tag_height_m - z_a)^2) (ranges shorter than |z_tag - z_a| skipped, counted).
  std::string ntuviral_ranges = "slant";
  // ntuviral: fit the run's SLAM frame to the anchor frame from the UWB ranges on _01
  // too (else the README's frame is taken as is there; on _02/_03 it is always fitted).
  bool ntuviral_fit_anchor_frame = false;

  bool IsValid(std::string* error) const;
};

// What one source file gave. Counts are rows, except for the lias UWB file where one
// row carries 24 ranges: there `kept` and `skipped` count range values.
struct ImportFileReport {
  int rows_read = 0;                    // data rows parsed
  int kept = 0;                         // measurements / samples imported from it
  std::map<std::string, int> skipped;   // reason -> count
  std::map<std::string, int> adjusted;  // kept, but a field changed or left empty: reason -> count
};

struct ImportReport {
  std::string kind;
  std::string source;                             // meta.source of the recording
  std::map<std::string, ImportFileReport> files;  // file path relative to the run folder
  std::vector<std::string> notes;                 // conversions and assumptions applied
  int64_t origin_ns = 0;  // source time of t = 0 (ns since 1970 on the source clock)

  int TotalSkipped() const;
  int TotalKept() const;
};

// One readable line per file and note, deterministic.
std::string FormatImportReport(const ImportReport& report);

// src_dir: a sequenceN folder (or the dataset root with options.run = "sequenceN").
Recording ImportRcv(const std::string& src_dir,
                    const ImportOptions& options = {},
                    ImportReport* report = nullptr);

// src_dir: .../Planar_Dataset/Dynamic; options.run "fast" | "mid".
Recording ImportLias(const std::string& src_dir,
                     const ImportOptions& options,
                     ImportReport* report = nullptr);

// src_dir: .../Dynamic_measurements with options.run "LOS/Trajectory_A/Case_1" (or the
// case folder itself with an empty run).
Recording ImportCucudasluv(const std::string& src_dir,
                           const ImportOptions& options,
                           ImportReport* report = nullptr);

// The authors' own estimates of a cucudasluv run (LS.csv, ESKF.csv: timestamp[ns],x,y,z)
// as trajectories keyed "LS" and "ESKF", each for agent "tag", on the same clock and
// t = 0 as ImportCucudasluv of that run (so they evaluate against its GT directly).
// Positions as the authors give them (ESKF z is 0 in some runs: compare in x-y);
// orientation identity. Points before t = 0 are skipped and counted.
Trajectories ImportCucudasluvBaselines(const std::string& src_dir,
                                       const std::string& run,
                                       ImportReport* report = nullptr);

// src_dir: .../TUC-ProAut+libRSF/datasets/Indoor_UWB (Indoor_UWB_Input.txt,
// Indoor_UWB_GT.txt); options.run empty.
Recording ImportLibrsf(const std::string& src_dir,
                       const ImportOptions& options,
                       ImportReport* report = nullptr);

// src_dir: .../ntdathp+slam-uwb-calibration (data/distance, data/opt_odom, param/);
// options.run the sequence; GT from options.ntuviral_gt_dir.
Recording ImportNtuviral(const std::string& src_dir,
                         const ImportOptions& options,
                         ImportReport* report = nullptr);

// src_dir: .../KIT-ISAS+SFUISE/dataset/csv with options.run the walk ("ISAS-Walk1" when
// empty), or the walk's folder itself. *baselines (when given): "device", the UWB
// device's own fix on the recording's clock.
Recording ImportIsas(const std::string& src_dir,
                     const ImportOptions& options,
                     ImportReport* report = nullptr,
                     Trajectories* baselines = nullptr);

// The registry: kind in ImportKinds(), else DataError listing the kinds. Throws
// DataError for invalid options too. src_dir may also be the datasets root (e.g.
// ../shared/data): when src_dir/DefaultImportFolder(kind) is a folder, that is used.
// *baselines (when given): the dataset's own estimates of the run on the recording's
// clock, keyed by name (cucudasluv: LS, ESKF; isas: device; none for the others).
Recording ImportDataset(const std::string& kind,
                        const std::string& src_dir,
                        const ImportOptions& options,
                        ImportReport* report = nullptr,
                        Trajectories* baselines = nullptr);
// {"rcv", "lias", "cucudasluv", "librsf", "ntuviral", "isas"}
std::vector<std::string> ImportKinds();
// The kind's folder relative to the datasets root ("TUC-ProAut+libRSF/datasets/Indoor_UWB").
std::string DefaultImportFolder(const std::string& kind);

}  // namespace rovar::io
