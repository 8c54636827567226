// VO drift against GT: evo's RPE and the heading drift per minute (definitions in
// rovar/vo/drift.hpp).

#include "rovar/vo/drift.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

#include "io/csv.hpp"
#include "rovar/error.hpp"

namespace rovar::vo {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

// One associated pose pair.
struct Associated {
  int64_t t_ns = 0;
  Eigen::Isometry3d P = Eigen::Isometry3d::Identity();  // estimate
  Eigen::Isometry3d Q = Eigen::Isometry3d::Identity();  // GT
};
using Segment = std::vector<Associated>;

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

// E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j).
Eigen::Isometry3d RelativeError(const Associated& i, const Associated& j) {
  return (i.Q.inverse() * j.Q).inverse() * (i.P.inverse() * j.P);
}

// Path lengths along the estimate from index 0 (cumulative).
std::vector<double> CumulativePath(const Segment& segment) {
  std::vector<double> path(segment.size(), 0.0);
  for (size_t k = 1; k < segment.size(); ++k) {
    path[k] = path[k - 1] + (segment[k].P.translation() - segment[k - 1].P.translation()).norm();
  }
  return path;
}

// RPE pairs of one segment (evo's filter_pairs_by_path).
std::vector<std::pair<size_t, size_t>> RpePairs(const Segment& segment,
                                                const DriftOptions& options) {
  std::vector<std::pair<size_t, size_t>> pairs;
  if (segment.size() < 2) return pairs;
  const std::vector<double> path = CumulativePath(segment);
  if (options.all_pairs) {
    const double upper = options.delta_m * (1.0 + options.delta_rel_tol);
    for (size_t i = 0; i + 1 < segment.size(); ++i) {
      const auto it = std::lower_bound(path.begin() + i + 1, path.end(), path[i] + options.delta_m);
      if (it == path.end()) break;
      const size_t j = static_cast<size_t>(it - path.begin());
      if (path[j] - path[i] <= upper) pairs.emplace_back(i, j);
    }
    return pairs;
  }
  std::vector<size_t> ids;
  double current = 0.0;
  for (size_t k = 1; k < segment.size(); ++k) {
    current += path[k] - path[k - 1];
    if (current >= options.delta_m) {
      ids.push_back(k);
      current = 0.0;
    }
  }
  for (size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

void AddSegment(const Segment& segment, const DriftOptions& options, DriftResult* result) {
  if (segment.size() < 2) return;
  const std::vector<double> path = CumulativePath(segment);
  result->path_length_m += path.back();
  for (size_t k = 1; k < segment.size(); ++k) {
    result->gt_path_length_m +=
        (segment[k].Q.translation() - segment[k - 1].Q.translation()).norm();
  }
  result->duration_s += NsToSeconds(segment.back().t_ns - segment.front().t_ns);

  for (const auto& [i, j] : RpePairs(segment, options)) {
    const Eigen::Isometry3d e = RelativeError(segment[i], segment[j]);
    const double length = path[j] - path[i];
    const double rpe = e.translation().norm();
    result->rpe_m.push_back(rpe);
    result->rpe_ratio.push_back(length > 0.0 ? rpe / length : 0.0);
    result->rpe_rot_deg.push_back(Eigen::AngleAxisd(e.linear()).angle() * kRadToDeg);
  }

  // Heading windows.
  const Eigen::Vector3d up_w = options.up_w.normalized();
  const int64_t window_ns = SecondsToNs(options.window_s);
  const int64_t max_window_ns = SecondsToNs(options.window_s * (1.0 + options.window_rel_tol));
  const int64_t step_ns = SecondsToNs(options.window_step_s);
  size_t j = 0;
  int64_t next_start_ns = segment.front().t_ns;
  for (size_t i = 0; i < segment.size(); ++i) {
    if (segment[i].t_ns < next_start_ns) continue;
    next_start_ns = segment[i].t_ns + step_ns;
    j = std::max(j, i + 1);
    while (j < segment.size() && segment[j].t_ns - segment[i].t_ns < window_ns) ++j;
    if (j >= segment.size()) break;
    const int64_t span_ns = segment[j].t_ns - segment[i].t_ns;
    if (span_ns > max_window_ns) continue;
    const Eigen::Isometry3d e = RelativeError(segment[i], segment[j]);
    const Eigen::AngleAxisd aa(e.linear());
    const Eigen::Vector3d u_j = segment[j].Q.linear().transpose() * up_w;
    const double phi = aa.angle() * aa.axis().dot(u_j);
    result->heading_deg_per_min.push_back(std::abs(phi) * kRadToDeg * 60.0 / NsToSeconds(span_ns));
  }
}

void FinishStats(DriftResult* result) {
  result->rpe_m_stats = eval::ComputeStats(result->rpe_m);
  result->rpe_ratio_stats = eval::ComputeStats(result->rpe_ratio);
  result->rpe_rot_deg_stats = eval::ComputeStats(result->rpe_rot_deg);
  result->heading_stats = eval::ComputeStats(result->heading_deg_per_min);
}

std::string Span(const std::vector<TimedPose>& poses) {
  if (poses.empty()) return "empty";
  return io::FormatSecondsNs(poses.front().t_ns) + " .. " + io::FormatSecondsNs(poses.back().t_ns) +
         " s";
}

}  // namespace

DriftAlignment ParseDriftAlignment(const std::string& text) {
  if (text == "none") return DriftAlignment::kNone;
  if (text == "sim3") return DriftAlignment::kSim3;
  throw DataError("unknown drift alignment '" + text + "' (valid: none, sim3)");
}

std::string DriftAlignmentName(DriftAlignment alignment) {
  return alignment == DriftAlignment::kSim3 ? "sim3" : "none";
}

bool DriftOptions::IsValid(std::string* error) const {
  if (!(max_time_diff_s >= 0.0) || !std::isfinite(max_time_diff_s)) {
    return Fail(error, "DriftOptions: max_time_diff_s must be finite and >= 0");
  }
  if (!(delta_m > 0.0) || !std::isfinite(delta_m)) {
    return Fail(error, "DriftOptions: delta_m must be finite and > 0");
  }
  if (!(delta_rel_tol >= 0.0) || !std::isfinite(delta_rel_tol)) {
    return Fail(error, "DriftOptions: delta_rel_tol must be finite and >= 0");
  }
  if (!(window_s > 0.0) || !std::isfinite(window_s) || !(window_step_s > 0.0) ||
      !std::isfinite(window_step_s)) {
    return Fail(error, "DriftOptions: window_s and window_step_s must be finite and > 0");
  }
  if (!(window_rel_tol >= 0.0) || !std::isfinite(window_rel_tol)) {
    return Fail(error, "DriftOptions: window_rel_tol must be finite and >= 0");
  }
  if (!up_w.allFinite() || up_w.norm() < 1e-9) {
    return Fail(error, "DriftOptions: up_w must be a finite non-zero vector");
  }
  return true;
}

bool PlanarDriftOptions::IsValid(std::string* error) const {
  if (!drift.IsValid(error)) return false;
  if (drift.alignment != DriftAlignment::kNone) {
    return Fail(error, "PlanarDriftOptions: the planar VO is metric, alignment must be none");
  }
  if (!(gt_max_gap_s >= 0.0) || !(heading_half_window_s > 0.0) || !(min_speed_mps >= 0.0) ||
      !std::isfinite(gt_max_gap_s) || !std::isfinite(heading_half_window_s) ||
      !std::isfinite(min_speed_mps)) {
    return Fail(error,
                "PlanarDriftOptions: gt_max_gap_s >= 0, heading_half_window_s > 0 and "
                "min_speed_mps >= 0 (finite) required");
  }
  if (min_keypoints < 0) return Fail(error, "PlanarDriftOptions: min_keypoints must be >= 0");
  if (!(max_speed_mps > 0.0) || !(max_gap_s > 0.0)) {
    return Fail(error, "PlanarDriftOptions: max_speed_mps and max_gap_s must be > 0");
  }
  return true;
}

DriftResult ComputeDrift(const Trajectory3d& estimate,
                         const Trajectory3d& gt,
                         const DriftOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  DriftResult result;
  result.n_estimate = static_cast<int>(estimate.size());
  result.n_gt = static_cast<int>(gt.size());
  result.alignment = options.alignment;

  // Associate: nearest GT time within max_time_diff_s.
  const int64_t max_diff_ns = SecondsToNs(options.max_time_diff_s);
  Segment segment;
  for (const TimedPose& p : estimate.poses) {
    const auto it = std::lower_bound(gt.poses.begin(), gt.poses.end(), p.t_ns,
                                     [](const TimedPose& g, int64_t t) { return g.t_ns < t; });
    const TimedPose* best = nullptr;
    if (it != gt.poses.end()) best = &*it;
    if (it != gt.poses.begin()) {
      const TimedPose* before = &*(it - 1);
      if (best == nullptr || p.t_ns - before->t_ns <= best->t_ns - p.t_ns) best = before;
    }
    if (best == nullptr || std::abs(best->t_ns - p.t_ns) > max_diff_ns) continue;
    segment.push_back({p.t_ns, p.T_w_b, best->T_w_b});
  }
  result.n_associated = static_cast<int>(segment.size());
  if (segment.size() < 2) {
    throw DataError("drift: " + std::to_string(segment.size()) + " of " +
                    std::to_string(estimate.size()) + " estimate poses (" + estimate.source + ", " +
                    Span(estimate.poses) + ") have a GT pose (" + gt.source + ", " +
                    Span(gt.poses) + ") within " + io::FormatFixed(options.max_time_diff_s, 3) +
                    " s; need at least 2");
  }

  if (options.alignment == DriftAlignment::kSim3) {
    Eigen::Matrix3Xd src(3, segment.size()), dst(3, segment.size());
    for (size_t k = 0; k < segment.size(); ++k) {
      src.col(k) = segment[k].P.translation();
      dst.col(k) = segment[k].Q.translation();
    }
    const Eigen::Matrix4d sim3 = Eigen::umeyama(src, dst, true);
    const double scale = sim3.block<3, 3>(0, 0).determinant();
    result.scale = std::cbrt(scale);
    if (!std::isfinite(result.scale) || !(result.scale > 0.0)) {
      throw DataError("drift: the Sim(3) alignment of " + estimate.source +
                      " is degenerate (positions collinear or constant)");
    }
    for (Associated& a : segment) a.P.translation() *= result.scale;
  }
  AddSegment(segment, options, &result);
  FinishStats(&result);
  return result;
}

DriftResult ComputePlanarDrift(const std::vector<VoSample>& vo,
                               const std::vector<GtSample>& gt,
                               const PlanarDriftOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  DriftResult result;
  result.n_estimate = static_cast<int>(vo.size());
  result.n_gt = static_cast<int>(gt.size());

  auto planar = [](double x, double y, double yaw) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t.translation() = Eigen::Vector3d(x, y, 0.0);
    return t;
  };
  const int64_t h_ns = SecondsToNs(options.heading_half_window_s);
  Segment segment;
  for (size_t k = 0; k < vo.size(); ++k) {
    const VoSample& s = vo[k];
    bool split = s.visual() && s.keypoints < options.min_keypoints;
    if (k > 0) {
      // A re-initialisation or a gap: the VO frame changes (vo_deltas.hpp's rule).
      const VoSample& a = vo[k - 1];
      const double dt_s = NsToSeconds(s.t_ns - a.t_ns);
      split = split || dt_s <= 0.0 || dt_s > options.max_gap_s ||
              std::hypot(s.x - a.x, s.y - a.y) > options.max_speed_mps * dt_s;
    }
    if (split) {
      AddSegment(segment, options.drift, &result);
      segment.clear();
      if (s.visual() && s.keypoints < options.min_keypoints) continue;
    }
    Eigen::Vector2d p, before, after;
    std::optional<double> z;
    if (!eval::InterpolateGt(gt, s.t_ns, options.gt_max_gap_s, &p, &z) ||
        !eval::InterpolateGt(gt, s.t_ns - h_ns, options.gt_max_gap_s, &before, &z) ||
        !eval::InterpolateGt(gt, s.t_ns + h_ns, options.gt_max_gap_s, &after, &z)) {
      continue;
    }
    const Eigen::Vector2d d = after - before;
    if (d.norm() < options.min_speed_mps * 2.0 * options.heading_half_window_s || d.norm() == 0.0) {
      continue;  // heading undefined (standing or turning on the spot)
    }
    segment.push_back(
        {s.t_ns, planar(s.x, s.y, s.yaw), planar(p.x(), p.y(), std::atan2(d.y(), d.x()))});
    ++result.n_associated;
  }
  AddSegment(segment, options.drift, &result);
  FinishStats(&result);
  return result;
}

DriftResult PoolDrift(const std::vector<DriftResult>& results) {
  DriftResult out;
  for (const DriftResult& r : results) {
    out.n_estimate += r.n_estimate;
    out.n_gt += r.n_gt;
    out.n_associated += r.n_associated;
    out.path_length_m += r.path_length_m;
    out.gt_path_length_m += r.gt_path_length_m;
    out.duration_s += r.duration_s;
    out.rpe_m.insert(out.rpe_m.end(), r.rpe_m.begin(), r.rpe_m.end());
    out.rpe_ratio.insert(out.rpe_ratio.end(), r.rpe_ratio.begin(), r.rpe_ratio.end());
    out.rpe_rot_deg.insert(out.rpe_rot_deg.end(), r.rpe_rot_deg.begin(), r.rpe_rot_deg.end());
    out.heading_deg_per_min.insert(out.heading_deg_per_min.end(), r.heading_deg_per_min.begin(),
                                   r.heading_deg_per_min.end());
  }
  FinishStats(&out);
  return out;
}

DriftResult ComputeRecordingDrift(const Recording& recording, const PlanarDriftOptions& options) {
  std::vector<DriftResult> results;
  for (const std::string& agent : recording.Agents()) {
    std::vector<VoSample> vo;
    for (const VoSample& s : recording.vo) {
      if (s.agent == agent) vo.push_back(s);
    }
    std::stable_sort(vo.begin(), vo.end(),
                     [](const VoSample& a, const VoSample& b) { return a.t_ns < b.t_ns; });
    const std::vector<GtSample> gt = eval::GtOfAgent(recording, agent);
    if (vo.size() < 2 || gt.size() < 2) continue;
    results.push_back(ComputePlanarDrift(vo, gt, options));
  }
  return PoolDrift(results);
}

std::vector<RealDriftCase> EvoDriftCases() {
  std::vector<RealDriftCase> cases;
  auto add = [&cases](std::string name, std::string estimate, TrajectoryFormat estimate_format,
                      std::string gt, TrajectoryFormat gt_format, std::string times, bool indoor,
                      bool fitted, DriftAlignment alignment, Eigen::Vector3d up_w,
                      std::string note) {
    RealDriftCase c;
    c.name = std::move(name);
    c.estimate = std::move(estimate);
    c.estimate_format = estimate_format;
    c.gt = std::move(gt);
    c.gt_format = gt_format;
    c.times = std::move(times);
    c.indoor = indoor;
    c.fitted = fitted;
    c.options.alignment = alignment;
    c.options.up_w = up_w;
    c.note = std::move(note);
    cases.push_back(std::move(c));
  };
  const Eigen::Vector3d z_up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d kitti_up(0.0, -1.0, 0.0);  // first camera frame, y down
  using F = TrajectoryFormat;
  add("fr2_desk ORB-SLAM2 RGB-D", "fr2_desk_ORB.txt", F::kTum, "fr2_desk_groundtruth.txt", F::kTum,
      "", true, true, DriftAlignment::kNone, z_up, "TUM RGB-D, handheld, 30 Hz");
  add("fr2_desk ORB-SLAM mono keyframes", "fr2_desk_ORB_kf_mono.txt", F::kTum,
      "fr2_desk_groundtruth.txt", F::kTum, "", true, false, DriftAlignment::kSim3, z_up,
      "monocular: scale-free, Sim(3)-aligned");
  add("fr1_xyz rgbdslam", "freiburg1_xyz-rgbdslam.txt", F::kTum, "freiburg1_xyz-groundtruth.txt",
      F::kTum, "", true, false, DriftAlignment::kNone, z_up,
      "30 s of small motion: no 60 s window");
  add("V1_02 estimate (evo's V102.txt)", "V102.txt", F::kTum, "V102_groundtruth.csv", F::kEuroc, "",
      true, true, DriftAlignment::kNone, z_up, "EuRoC MAV, Vicon room, 10 Hz");
  add("KITTI 00 ORB-SLAM2 stereo", "KITTI_00_ORB.txt", F::kKitti, "KITTI_00_gt.txt", F::kKitti,
      "KITTI_00_gt_times.txt", false, false, DriftAlignment::kNone, kitti_up,
      "outdoor car, 10 Hz: reported, not fitted");
  add("KITTI 00 S-PTAM stereo", "KITTI_00_SPTAM.txt", F::kKitti, "KITTI_00_gt.txt", F::kKitti,
      "KITTI_00_gt_times.txt", false, false, DriftAlignment::kNone, kitti_up,
      "outdoor car, 10 Hz: reported, not fitted");
  return cases;
}

std::vector<RealDriftRow> MeasureEvoDrift(const std::string& evo_data_dir,
                                          const std::vector<RealDriftCase>& cases) {
  std::vector<RealDriftRow> rows;
  TumReadOptions tum_options;
  tum_options.drop_repeated_times = true;
  for (const RealDriftCase& c : cases) {
    RealDriftRow row;
    row.drift_case = c;
    auto read = [&](const std::string& name, TrajectoryFormat format) {
      const std::string path = evo_data_dir + "/" + name;
      switch (format) {
        case TrajectoryFormat::kKitti:
          return ReadKittiPoses(path, evo_data_dir + "/" + c.times);
        case TrajectoryFormat::kEuroc:
          return ReadEurocGroundTruth(path);
        case TrajectoryFormat::kTum:
          break;
      }
      TumReadReport report;
      Trajectory3d t = ReadTum3d(path, tum_options, &report);
      row.rows_dropped += report.rows_dropped;
      row.messages.insert(row.messages.end(), report.messages.begin(), report.messages.end());
      return t;
    };
    const Trajectory3d estimate = read(c.estimate, c.estimate_format);
    const Trajectory3d gt = read(c.gt, c.gt_format);
    row.result = ComputeDrift(estimate, gt, c.options);
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string FormatDriftTable(const std::vector<RealDriftRow>& rows) {
  std::string out;
  char line[400];
  std::snprintf(line, sizeof(line), "%-34s %-11s %6s %6s %7s %7s %8s %6s %8s %8s  %s\n",
                "estimator", "align", "assoc", "pairs", "RPE%med", "RPE%p90", "evoRPEm", "windw",
                "hdg med", "hdg p90", "note");
  out += line;
  std::snprintf(line, sizeof(line), "%-34s %-11s %6s %6s %7s %7s %8s %6s %8s %8s\n", "", "",
                "poses", "", "[m/m]", "[m/m]", "[m]", "", "[deg/min]", "[deg/min]");
  out += line;
  for (const RealDriftRow& row : rows) {
    const DriftResult& r = row.result;
    char align[32];
    if (r.alignment == DriftAlignment::kSim3) {
      std::snprintf(align, sizeof(align), "sim3 s=%.3g", r.scale);
    } else {
      std::snprintf(align, sizeof(align), "none");
    }
    const bool has_rpe = r.rpe_ratio_stats.count > 0;
    const bool has_heading = r.heading_stats.count > 0;
    char rpe_med[16] = "-", rpe_p90[16] = "-", evo[16] = "-", hdg_med[16] = "-", hdg_p90[16] = "-";
    if (has_rpe) {
      std::snprintf(rpe_med, sizeof(rpe_med), "%.2f", 100.0 * r.rpe_ratio_stats.median);
      std::snprintf(rpe_p90, sizeof(rpe_p90), "%.2f", 100.0 * r.rpe_ratio_stats.p90);
      std::snprintf(evo, sizeof(evo), "%.4f", r.rpe_m_stats.median);
    }
    if (has_heading) {
      std::snprintf(hdg_med, sizeof(hdg_med), "%.2f", r.heading_stats.median);
      std::snprintf(hdg_p90, sizeof(hdg_p90), "%.2f", r.heading_stats.p90);
    }
    std::string note = row.drift_case.note;
    if (row.rows_dropped > 0) {
      note += "; " + std::to_string(row.rows_dropped) + " repeated-time TUM row(s) dropped";
    }
    std::snprintf(line, sizeof(line), "%-34s %-11s %6d %6d %7s %7s %8s %6d %8s %8s  %s\n",
                  row.drift_case.name.c_str(), align, r.n_associated, r.rpe_ratio_stats.count,
                  rpe_med, rpe_p90, evo, r.heading_stats.count, hdg_med, hdg_p90, note.c_str());
    out += line;
  }
  out +=
      "RPE% = 100 x evo RPE translation (delta 1 m, consecutive pairs) / the pair's path; "
      "hdg = |yaw part of the relative rotation error| over 60 s windows (1 s apart)\n";
  std::set<std::string> listed;  // two cases may share a GT file
  for (const RealDriftRow& row : rows) {
    for (const std::string& m : row.messages) {
      if (listed.insert(m).second) out += m + "\n";
    }
  }
  return out;
}

}  // namespace rovar::vo
