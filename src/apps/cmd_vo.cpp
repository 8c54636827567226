// rovar import-vo, rovar vo-drift
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "rovar/error.hpp"
#include "rovar/recording.hpp"
#include "rovar/vo/drift.hpp"
#include "rovar/vo/vo_import.hpp"

namespace rovar::app {
namespace {

namespace fs = std::filesystem;

vo::TrajectoryFormat ParseFormat(const std::string& text, bool allow_euroc) {
  if (text == "tum") return vo::TrajectoryFormat::kTum;
  if (text == "kitti") return vo::TrajectoryFormat::kKitti;
  if (allow_euroc && text == "euroc") return vo::TrajectoryFormat::kEuroc;
  throw DataError("unknown trajectory format '" + text + "' (valid: tum, kitti" +
                  (allow_euroc ? ", euroc)" : ")"));
}

// "+z", "z", "-y", ... -> a unit axis.
Eigen::Vector3d ParseAxis(const std::string& text) {
  std::string t = text;
  double sign = 1.0;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
    sign = t[0] == '-' ? -1.0 : 1.0;
    t = t.substr(1);
  }
  if (t == "x") return sign * Eigen::Vector3d::UnitX();
  if (t == "y") return sign * Eigen::Vector3d::UnitY();
  if (t == "z") return sign * Eigen::Vector3d::UnitZ();
  throw DataError("--up: expected an axis such as +z or -y, got '" + text + "'");
}

vo::Trajectory3d ReadAny(const std::string& path,
                         vo::TrajectoryFormat format,
                         const std::string& times,
                         const TumReadOptions& tum,
                         TumReadReport* report) {
  switch (format) {
    case vo::TrajectoryFormat::kKitti:
      if (times.empty()) throw DataError("a KITTI trajectory needs --times FILE");
      return vo::ReadKittiPoses(path, times);
    case vo::TrajectoryFormat::kEuroc:
      return vo::ReadEurocGroundTruth(path);
    case vo::TrajectoryFormat::kTum:
      break;
  }
  return vo::ReadTum3d(path, tum, report);
}

void PrintDrift(const std::string& title, const vo::DriftResult& r) {
  char line[512];
  std::printf("%s\n", title.c_str());
  std::snprintf(line, sizeof(line),
                "  poses: %d estimate, %d GT, %d associated; alignment %s (scale %.4f); estimate "
                "path %.2f m (GT %.2f m) over %.1f s\n",
                r.n_estimate, r.n_gt, r.n_associated, vo::DriftAlignmentName(r.alignment).c_str(),
                r.scale, r.path_length_m, r.gt_path_length_m, r.duration_s);
  std::cout << line;
  if (r.rpe_ratio_stats.count > 0) {
    std::snprintf(line, sizeof(line),
                  "  RPE per metre: median %.2f %%, p90 %.2f %% (%d pairs); evo RPE median %.4f m, "
                  "rotation median %.3f deg\n",
                  100.0 * r.rpe_ratio_stats.median, 100.0 * r.rpe_ratio_stats.p90,
                  r.rpe_ratio_stats.count, r.rpe_m_stats.median, r.rpe_rot_deg_stats.median);
  } else {
    std::snprintf(line, sizeof(line), "  RPE per metre: no pair (path too short)\n");
  }
  std::cout << line;
  if (r.heading_stats.count > 0) {
    std::snprintf(line, sizeof(line),
                  "  heading drift: median %.2f deg/min, p90 %.2f deg/min (%d overlapping 60 s "
                  "windows)\n",
                  r.heading_stats.median, r.heading_stats.p90, r.heading_stats.count);
  } else {
    std::snprintf(line, sizeof(line), "  heading drift: no window (shorter than 60 s)\n");
  }
  std::cout << line;
}

}  // namespace

int RunImportVo(const Flags& flags) {
  vo::VoImportOptions options;
  options.agent = flags.Get("agent");
  options.convention = vo::ParseVoConvention(flags.Get("convention"));
  options.keypoints_max_dt_s = flags.GetDouble("keypoints-max-dt");
  options.tum.drop_repeated_times = flags.Has("drop-repeated-times");
  const std::string keypoints = flags.GetOr("keypoints", "");
  const std::string out = flags.Get("out");
  vo::ImportReport report;
  std::vector<VoSample> samples;
  if (flags.Has("kitti") == flags.Has("tum")) {
    throw DataError("import-vo: give exactly one of --tum FILE and --kitti FILE --times FILE");
  }
  if (flags.Has("tum")) {
    samples = vo::ImportVo(flags.Get("tum"), keypoints, options, &report);
  } else {
    const vo::Trajectory3d trajectory = vo::ReadKittiPoses(flags.Get("kitti"), flags.Get("times"));
    if (keypoints.empty()) {
      samples = vo::ProjectToVoSamples(trajectory, nullptr, "", options, &report);
    } else {
      const std::vector<vo::KeypointRow> rows = vo::ReadKeypoints(keypoints);
      samples = vo::ProjectToVoSamples(trajectory, &rows, keypoints, options, &report);
    }
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) {
    throw DataError(out, 0, 0, "", "cannot create folder: " + ec.message());
  }
  const std::string path = (fs::path(out) / "vo.csv").string();
  WriteVoCsv(samples, path);
  char line[256];
  std::snprintf(line, sizeof(line), "%zu poses of agent %s, %.2f m over %.1f s", samples.size(),
                options.agent.c_str(), report.path_length_m, report.duration_s);
  std::cout << "wrote " << path << ": " << line << "\n"
            << "convention: " << vo::VoConventionName(options.convention)
            << (options.convention == vo::VoConvention::kCamera
                    ? " (OpenCV optical frame; planar frame = the first body pose)"
                    : " (x forward, y left, z up; the file's world)")
            << "\n"
            << "keypoints: " << report.keypoints_source;
  if (!keypoints.empty()) {
    std::cout << " (" << report.keypoints_exact << " exact, " << report.keypoints_nearest
              << " nearest within " << options.keypoints_max_dt_s << " s)";
  }
  std::cout << "\n";
  if (report.tum.rows_dropped > 0) {
    std::cout << "dropped " << report.tum.rows_dropped << " TUM row(s) repeating a time:\n";
    for (const std::string& m : report.tum.messages) std::cout << "  " << m << "\n";
  }
  return 0;
}

int RunVoDrift(const Flags& flags) {
  vo::DriftOptions options;
  options.alignment = vo::ParseDriftAlignment(flags.Get("align"));
  options.max_time_diff_s = flags.GetDouble("max-time-diff");
  options.delta_m = flags.GetDouble("delta");
  options.window_s = flags.GetDouble("window");
  options.all_pairs = flags.Has("all-pairs");
  options.up_w = ParseAxis(flags.Get("up"));
  if (flags.Has("recording")) {
    const std::string dir = flags.Get("recording");
    vo::PlanarDriftOptions planar;
    planar.drift = options;
    planar.drift.alignment = vo::DriftAlignment::kNone;
    const Recording recording = ReadRecording(dir);
    if (recording.vo.empty() || recording.gt.empty()) {
      throw DataError(dir, 0, 0, "", "vo-drift --recording needs vo.csv and gt.csv");
    }
    PrintDrift("planar VO drift of " + dir + " (vo.csv vs gt.csv, all agents pooled):",
               vo::ComputeRecordingDrift(recording, planar));
    return 0;
  }
  if (flags.Has("est") || flags.Has("gt")) {
    TumReadOptions tum;
    tum.drop_repeated_times = flags.Has("drop-repeated-times");
    TumReadReport est_report, gt_report;
    const std::string times = flags.GetOr("times", "");
    const vo::Trajectory3d est = ReadAny(
        flags.Get("est"), ParseFormat(flags.Get("est-format"), false), times, tum, &est_report);
    const vo::Trajectory3d gt =
        ReadAny(flags.Get("gt"), ParseFormat(flags.Get("gt-format"), true), times, tum, &gt_report);
    PrintDrift("VO drift of " + flags.Get("est") + " against " + flags.Get("gt") + ":",
               vo::ComputeDrift(est, gt, options));
    for (const TumReadReport* r : {&est_report, &gt_report}) {
      for (const std::string& m : r->messages) std::cout << "  " << m << "\n";
    }
    return 0;
  }
  const std::string dir = ResolvePath(flags.Get("evo"));
  std::cout << "VO drift of the real estimators in " << dir << " (evo's RPE, delta 1 m):\n"
            << vo::FormatDriftTable(vo::MeasureEvoDrift(dir));
  return 0;
}

}  // namespace rovar::app
