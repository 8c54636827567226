// ImportNtuviral: NTU VIRAL (T.-M. Nguyen et al., IJRR 2022; CC BY-NC-SA 4.0) as exported by
// ntdathp/slam-uwb-calibration, with the Leica GT of ntu-aris/ntuviral_gt -> Recording
// (include/rovar/io/importers.hpp). A drone flying in 3-D (z ~0..10 m) at campus sites
// eee, nya, rtp, sbs, spms, tnp, three sequences each (eee_01 ...).
//
// Source files (NOTES.md of both folders):
//   data/distance/SEQ_distance.csv  stamp[ns],tag,antenna,anchor,distance[m]: Humatics
//                                   P440 TWR (not DW1000: no power fields), tags 200 and
//                                   201 with antennas 0 and 1, anchors 100, 101, 102
//   data/opt_odom/SEQ_opt_odom.csv  SLICT lidar-inertial odometry (nav_msgs/Odometry echo,
//                                   ~10 Hz): header.stamp [ns], position [m] and
//                                   orientation x,y,z,w of the IMU body in the run's SLAM
//                                   frame S (z up; the IMU is mounted flipped about x)
//   param/anchor_estimator_params.yaml  antenna_offset (body frame) per tag and antenna,
//                                   ranging_bias per tag (-0.75 m: added to distance)
//   GT_DIR/SEQ/ground_truth.csv     Leica MS60 prism position [m] in the Leica frame L of
//                                   the run (header.stamp [ns]; orientation always 0,0,0,1)
//   Anchor positions: the README table, in the SLAM frame of the site's sequence _01.
//
// Frames. World W = the anchor frame = the SLAM frame of SITE_01. No published transform
// relates the UWB anchor frame, the SLAM frame of a run and the Leica frame (NTU VIRAL
// issue #17), so two rigid transforms are estimated, both 4-DoF (yaw about z +
// translation; all three frames have z up), and reported in ImportReport::notes:
//   T_S_L  Leica -> SLAM of the run: least squares between the Leica prism track and the
//          SLAM prism track p_S_B + R_S_B b (b = the prism in the body frame, NTU VIRAL
//          evaluation tutorial), SLAM linearly interpolated (slerp) at the Leica times;
//          closed form. Residual RMS in x-y 0.03..0.25 m over the 18 runs (0.076 m on
//          eee_01; spms_0N ~0.24 m), in z 0.03..0.40 m.
//   T_W_S  SLAM of the run -> anchor frame: identity on SITE_01 (the README's frame);
//          on _02/_03 (or with ntuviral_fit_anchor_frame) fitted to all four antennas'
//          UWB ranges (+ ranging_bias), Huber-robust (0.5 m) Levenberg-Marquardt from 36
//          yaw seeds; a fit with a range residual MAD over 0.4 m is refused (DataError).
//          The check of the method: forced on the six _01 runs, the fit lands within
//          0.05 m in x-y (0.25 m in z) and 0.9 degrees of the identity; on the twelve
//          _02/_03 runs its residual MAD is 0.15..0.29 m (importers_real_test checks
//          eee_01 and nya_02).
// So GT depends on the SLAM odometry through T_S_L (one rigid transform for the whole
// run, plus the body orientation for the prism -> antenna lever arm), and on _02/_03 on
// the UWB ranges through T_W_S: it is a fitted GT, accurate to ~0.1 m, not a survey.
//
// The agent "drone" is ONE antenna (ntuviral_antenna, default tag 200 antenna 0, body
// offset (0, -0.45, 0)); meta p_b_tag = 0: the agent's body frame is at that antenna
// with the IMU's heading. vo.csv = the SLICT pose of that antenna in S: x, y, z of
// p_S_B + R_S_B o, yaw = the heading of the body x axis; lidar-inertial odometry, NOT VO,
// with keypoints = kOdometryKeypoints (500) on every row. gt.csv = the antenna in W:
// T_W_S T_S_L p_L + R_W_B (o - b), with z. uwb.csv = that antenna's ranges +
// ranging_bias ("slant", as measured). meta has no tag_height_m: the drone's height
// varies by metres, a state that the odometry's z changes and the ranges hold. With
// "reduced" ranges (ImportOptions::ntuviral_ranges) the ranges are re-projected to one
// height, the median GT antenna z, with the SLAM altitude, and tag_height_m is that
// height (a planar projection, which reads the GT).

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <tuple>

#include "io/csv.hpp"
#include "io/import_common.hpp"
#include "io/import_ntuviral_frames.hpp"

namespace rovar::io {
namespace {

namespace fs = std::filesystem;
using import::FileLog;
using import::Row;
using import::Table;
using ntuviral::RangeObs;
using ntuviral::Rigid4;

constexpr const char* kAgent = "drone";
constexpr int64_t kMaxInterpolationGapNs = 300'000'000;  // odometry ~10 Hz, no gaps > 0.12 s
// The prism in the IMU body frame (NTU VIRAL evaluation tutorial, T_B_prism).
const Eigen::Vector3d kPrismInBody(-0.293656, -0.012288, -0.273095);

struct SiteAnchors {
  const char* site;
  std::array<Eigen::Vector3d, 3> p;  // anchors 100, 101, 102 in the SLAM frame of SITE_01
};
const std::array<SiteAnchors, 6> kAnchors = {{
    {"eee",
     {{{-3.68286, -28.7447, 1.39796},
       {-2.96737, 12.8093, 0.824449},
       {9.82079, -5.19915, 1.39119}}}},
    {"nya",
     {{{5.86269, -3.60289, 1.35334}, {-8.43474, -1.66775, 1.11005}, {2.44084, 8.71578, 1.22421}}}},
    {"rtp",
     {{{1.73917, 29.7529, 1.70336}, {1.09405, -13.6562, 1.13523}, {-7.89696, 12.5038, 1.05457}}}},
    {"sbs",
     {{{8.1662, 20.1319, 1.17302}, {10.8843, -11.0781, 1.25683}, {-10.2494, 4.04065, 0.934634}}}},
    {"spms",
     {{{-22.1122, 10.8926, 1.74106}, {14.7838, 11.0093, 1.9919}, {-2.46569, -2.91135, 1.46608}}}},
    {"tnp",
     {{{5.28293, 15.7959, 1.14378}, {6.92472, -11.6143, 1.01097}, {-4.8906, 0.806349, 0.95558}}}},
}};
constexpr int kFirstAnchorId = 100;

// ---- parameters -----------------------------------------------------------------------

struct Antenna {
  int tag = 0;
  int antenna = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // body frame [m]
  double bias_m = 0.0;                               // added to the distance
};

DataError YamlError(const std::string& path,
                    const YAML::Node& node,
                    const std::string& key,
                    const std::string& message) {
  const YAML::Mark mark = node.Mark();
  return DataError(path, mark.line >= 0 ? mark.line + 1 : 0, mark.column >= 0 ? mark.column + 1 : 0,
                   key, message);
}

double YamlNumber(const std::string& path, const YAML::Node& node, const std::string& key) {
  double value = 0.0;
  std::string error;
  if (!node.IsScalar() || !ParseFiniteDouble(node.Scalar(), &value, &error)) {
    throw YamlError(path, node, key, "expected a finite number");
  }
  return value;
}

int YamlInt(const std::string& path, const YAML::Node& node, const std::string& key) {
  int64_t value = 0;
  std::string error;
  if (!node.IsScalar() || !ParseInt64(node.Scalar(), &value, &error) || value < 0 ||
      value > 100000) {
    throw YamlError(path, node, key, "expected an integer id or count");
  }
  return static_cast<int>(value);
}

// antenna_offset: [TAG, N, x,y,z (N times), TAG, N, ...]; ranging_bias: [TAG, BIAS, ...].
std::vector<Antenna> ReadParams(const std::string& path) {
  std::string text;
  if (!ReadWholeFile(path, &text)) {
    throw DataError(path, 0, 0, "", "missing file param/anchor_estimator_params.yaml");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw DataError(path, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                    e.mark.column >= 0 ? e.mark.column + 1 : 0, "", e.msg);
  }
  for (const char* key : {"antenna_offset", "ranging_bias"}) {
    if (!root.IsMap() || !root[key] || !root[key].IsSequence()) {
      throw YamlError(path, root, key, "expected a sequence of numbers");
    }
  }
  const YAML::Node offsets = root["antenna_offset"];
  std::vector<Antenna> antennas;
  for (size_t i = 0; i < offsets.size();) {
    if (i + 2 > offsets.size()) throw YamlError(path, offsets, "antenna_offset", "truncated entry");
    const int tag = YamlInt(path, offsets[i], "antenna_offset");
    const int n = YamlInt(path, offsets[i + 1], "antenna_offset");
    if (n < 1 || i + 2 + 3 * n > offsets.size()) {
      throw YamlError(path, offsets[i + 1], "antenna_offset", "expected N then 3 N numbers");
    }
    for (int k = 0; k < n; ++k) {
      Antenna a;
      a.tag = tag;
      a.antenna = k;
      for (int c = 0; c < 3; ++c)
        a.offset(c) = YamlNumber(path, offsets[i + 2 + 3 * k + c], "antenna_offset");
      antennas.push_back(a);
    }
    i += 2 + 3 * n;
  }
  const YAML::Node biases = root["ranging_bias"];
  if (biases.size() % 2 != 0)
    throw YamlError(path, biases, "ranging_bias", "expected TAG, BIAS pairs");
  std::map<int, double> bias_of;
  for (size_t i = 0; i < biases.size(); i += 2) {
    bias_of[YamlInt(path, biases[i], "ranging_bias")] =
        YamlNumber(path, biases[i + 1], "ranging_bias");
  }
  for (Antenna& a : antennas) {
    if (!bias_of.count(a.tag)) {
      throw YamlError(path, biases, "ranging_bias", "no bias for tag " + std::to_string(a.tag));
    }
    a.bias_m = bias_of[a.tag];
  }
  return antennas;
}

// ---- odometry -------------------------------------------------------------------------

struct Pose {
  int64_t t_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // body origin in S
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

std::vector<Pose> ReadOdometry(const std::string& path,
                               const std::string& name,
                               ImportReport* report,
                               import::Earliest* earliest) {
  Table table(path, name);
  table.ExpectHeader(
      {"time", "field.header.seq", "field.header.stamp", "field.pose.pose.position.x",
       "field.pose.pose.position.y", "field.pose.pose.position.z", "field.pose.pose.orientation.x",
       "field.pose.pose.orientation.y", "field.pose.pose.orientation.z",
       "field.pose.pose.orientation.w", "field.twist.twist.linear.x", "field.twist.twist.linear.y",
       "field.twist.twist.linear.z", "field.twist.twist.angular.x", "field.twist.twist.angular.y",
       "field.twist.twist.angular.z"});
  FileLog log(report, name);
  std::vector<std::pair<Pose, std::string>> rows;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(16);
    log.Read();
    row.Integer(0);  // receive time and seq: validated, not used
    row.Integer(1);
    Pose pose;
    pose.t_ns = row.Integer(2);
    if (pose.t_ns <= 0) throw row.Error(2, "expected a positive time in ns");
    earliest->See(pose.t_ns);
    pose.p = {row.Double(3), row.Double(4), row.Double(5)};
    const Eigen::Quaterniond q(row.Double(9), row.Double(6), row.Double(7), row.Double(8));
    if (std::abs(q.norm() - 1.0) > 1e-2) {
      throw row.Error(6, "quaternion norm " + FormatFixed(q.norm(), 6) + " is not 1");
    }
    pose.q = q.normalized();
    for (int c = 10; c < 16; ++c) row.Double(c);  // twist: validated, not used
    rows.push_back({pose, std::string(row.Text())});
  }
  import::SortAndDedupe(
      &rows, [](const auto& r) { return r.first.t_ns;
},
      [](const auto& a, const auto& b) {
  return a.second == b.second; }, &log);
log.SetKept(static_cast<int>(rows.size()));
if (rows.size() < 2) throw DataError(path, 0, 0, "", "fewer than 2 odometry rows");
std::vector<Pose> poses;
poses.reserve(rows.size());
for (auto& r : rows) poses.push_back(r.first);
return poses;
}  // namespace

// The body pose at t (linear / slerp between neighbours at most kMaxInterpolationGapNs
// apart); nullopt outside the odometry.
std::optional<Pose> PoseAt(const std::vector<Pose>& poses, int64_t t_ns) {
  const auto it = std::lower_bound(poses.begin(), poses.end(), t_ns,
                                   [](const Pose& p, int64_t t) { return p.t_ns < t; });
  if (it == poses.end()) return std::nullopt;
  if (it->t_ns == t_ns) return *it;
  if (it == poses.begin()) return std::nullopt;
  const Pose& a = *(it - 1);
  const Pose& b = *it;
  if (b.t_ns - a.t_ns > kMaxInterpolationGapNs) return std::nullopt;
  const double w = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return Pose{t_ns, a.p + w * (b.p - a.p), a.q.slerp(w, b.q)};
}

double Heading(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

// ---- GT and UWB -----------------------------------------------------------------------

struct Leica {
  int64_t t_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // prism in L
};

std::vector<Leica> ReadLeica(const std::string& path,
                             const std::string& name,
                             ImportReport* report,
                             import::Earliest* earliest) {
  Table table(path, name);
  table.ExpectHeader({"%time", "field.header.seq", "field.header.stamp", "field.pose.position.x",
                      "field.pose.position.y", "field.pose.position.z", "field.pose.orientation.x",
                      "field.pose.orientation.y", "field.pose.orientation.z",
                      "field.pose.orientation.w"});
  FileLog log(report, name);
  std::vector<std::pair<Leica, std::string>> rows;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(10);
    log.Read();
    row.Integer(0);
    row.Integer(1);
    Leica s;
    s.t_ns = row.Integer(2);
    if (s.t_ns <= 0) throw row.Error(2, "expected a positive time in ns");
    earliest->See(s.t_ns);
    s.p = {row.Double(3), row.Double(4), row.Double(5)};
    for (int c = 6; c < 10; ++c) row.Double(c);  // orientation: always identity, not used
    rows.push_back({s, std::string(row.Text())});
  }
  import::SortAndDedupe(
      &rows, [](const auto& r) { return r.first.t_ns;
},
      [](const auto& a, const auto& b) {
  return a.second == b.second; }, &log);
std::vector<Leica> out;
for (auto& r : rows) out.push_back(r.first);
return out;
}  // namespace rovar::io

struct Distance {
  int64_t t_ns = 0;
  int tag = 0, antenna = 0, anchor = 0;
  double distance_m = 0.0;
};

std::vector<Distance> ReadDistances(const std::string& path,
                                    const std::string& name,
                                    import::Earliest* earliest,
                                    FileLog* log) {
  Table table(path, name);
  table.ExpectHeader({"stamp", "tag", "antenna", "anchor", "distance"});
  std::vector<Distance> out;
  out.reserve(table.LineCount());
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(5);
    log->Read();
    Distance d;
    d.t_ns = row.Integer(0);
    if (d.t_ns <= 0) throw row.Error(0, "expected a positive time in ns");
    earliest->See(d.t_ns);
    d.tag = static_cast<int>(row.Integer(1));
    d.antenna = static_cast<int>(row.Integer(2));
    if ((d.tag != 200 && d.tag != 201) || (d.antenna != 0 && d.antenna != 1)) {
      throw row.Error(d.tag != 200 && d.tag != 201 ? 1 : 2,
                      "expected tag 200 | 201, antenna 0 | 1");
    }
    d.anchor = static_cast<int>(row.Integer(3));
    if (d.anchor < kFirstAnchorId || d.anchor >= kFirstAnchorId + 3) {
      throw row.Error(3, "expected anchor 100, 101 or 102");
    }
    d.distance_m = row.Double(4);
    out.push_back(d);
  }
  return out;
}

// ---- run resolution -------------------------------------------------------------------

struct Run {
  std::string seq, site;
  bool first = false;  // SITE_01
  const SiteAnchors* anchors = nullptr;
};

Run ResolveRun(const std::string& src_dir, const std::string& run) {
  const std::string distance_dir = import::JoinPath(src_dir, "data/distance");
  import::RequireDir(distance_dir, "data/distance of ntdathp/slam-uwb-calibration");
  std::vector<std::string> seqs;
  const std::string suffix = "_distance.csv";
  for (const auto& entry : fs::directory_iterator(distance_dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      seqs.push_back(name.substr(0, name.size() - suffix.size()));
    }
  }
  std::sort(seqs.begin(), seqs.end());
  if (seqs.empty()) throw DataError(distance_dir, 0, 0, "", "no SEQ_distance.csv files");
  Run out;
  out.seq = run.empty() ? seqs.front() : run;
  if (std::find(seqs.begin(), seqs.end(), out.seq) == seqs.end()) {
    throw DataError("ntuviral: unknown sequence '" + out.seq +
                    "' (known: " + import::JoinList(seqs) + ")");
  }
  const size_t underscore = out.seq.rfind('_');
  out.site = out.seq.substr(0, underscore);
  out.first = underscore != std::string::npos && out.seq.substr(underscore + 1) == "01";
  for (const SiteAnchors& s : kAnchors) {
    if (out.site == s.site) out.anchors = &s;
  }
  if (out.anchors == nullptr) {
    throw DataError("ntuviral: no anchor positions for site '" + out.site + "' of " + out.seq);
  }
  return out;
}

double Percentile(std::vector<double> v, double f) {
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(f * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

Recording ImportNtuviral(const std::string& src_dir,
                         const ImportOptions& options,
                         ImportReport* report) {
  ImportReport local;
  ImportReport* rep = import::BeginImport(options, "ntuviral", report, &local);
  const Run run = ResolveRun(src_dir, options.run);
  const std::string gt_root =
      options.ntuviral_gt_dir.empty()
          ? (fs::absolute(src_dir).lexically_normal().parent_path() / "ntu-aris+ntuviral_gt")
                .string()
          : options.ntuviral_gt_dir;
  import::RequireDir(gt_root, "the NTU VIRAL GT folder (ntu-aris+ntuviral_gt; ntuviral_gt_dir)");

  // The agent's antenna.
  const std::vector<Antenna> antennas =
      ReadParams(import::JoinPath(src_dir, "param/anchor_estimator_params.yaml"));
  const auto find_antenna = [&](int tag, int antenna) -> const Antenna* {
    for (const Antenna& a : antennas) {
      if (a.tag == tag && a.antenna == antenna) return &a;
    }
    return nullptr;
  };
  const int agent_tag = std::stoi(options.ntuviral_antenna.substr(0, 3));
  const int agent_antenna = options.ntuviral_antenna[4] - '0';
  const Antenna* agent = find_antenna(agent_tag, agent_antenna);
  if (agent == nullptr) {
    throw DataError("ntuviral: anchor_estimator_params.yaml has no antenna " +
                    options.ntuviral_antenna);
  }

  import::Earliest earliest;
  const std::string odom_name = "data/opt_odom/" + run.seq + "_opt_odom.csv";
  const std::vector<Pose> poses =
      ReadOdometry(import::JoinPath(src_dir, odom_name), odom_name, rep, &earliest);
  const std::string gt_name = run.seq + "/ground_truth.csv";
  const std::vector<Leica> leica =
      ReadLeica(import::JoinPath(gt_root, gt_name), gt_name, rep, &earliest);
  const std::string uwb_name = "data/distance/" + run.seq + "_distance.csv";
  FileLog uwb_log(rep, uwb_name);
  const std::vector<Distance> distances =
      ReadDistances(import::JoinPath(src_dir, uwb_name), uwb_name, &earliest, &uwb_log);

  Recording rec;
  for (int k = 0; k < 3; ++k)
    rec.anchors.push_back({std::to_string(kFirstAnchorId + k), run.anchors->p[k]});

  // T_S_L from the prism tracks.
  std::vector<Eigen::Vector3d> src, dst;
  for (const Leica& s : leica) {
    const std::optional<Pose> pose = PoseAt(poses, s.t_ns);
    if (!pose) continue;
    src.push_back(s.p);
    dst.push_back(pose->p + pose->q * kPrismInBody);
  }
  if (src.size() < 100) {
    throw DataError(import::JoinPath(gt_root, gt_name), 0, 0, "",
                    "fewer than 100 GT rows within the odometry's time span: no Leica -> SLAM fit");
  }
  ntuviral::PointFitStats leica_fit;
  const Rigid4 T_S_L = ntuviral::FitPoints(src, dst, &leica_fit);

  // T_W_S: the README frame on SITE_01, else fitted to the ranges.
  Rigid4 T_W_S;
  std::string anchor_note =
      "anchor frame = the SLAM frame of " + run.seq + " (README): T_W_S = identity";
  if (!run.first || options.ntuviral_fit_anchor_frame) {
    std::vector<RangeObs> obs;
    for (const Distance& d : distances) {
      const std::optional<Pose> pose = PoseAt(poses, d.t_ns);
      const Antenna* a = find_antenna(d.tag, d.antenna);
      if (!pose || a == nullptr) continue;
      const double r = d.distance_m + a->bias_m;
      if (!(r > 0.0) || r > options.max_range_m) continue;
      obs.push_back({pose->p + pose->q * a->offset, run.anchors->p[d.anchor - kFirstAnchorId], r});
    }
    if (obs.size() < 1000) {
      throw DataError(import::JoinPath(src_dir, uwb_name), 0, 0, "",
                      "fewer than 1000 ranges within the odometry: no anchor-frame fit");
    }
    double mad = 0.0;
    T_W_S = ntuviral::FitRanges(obs, &mad);
    if (mad > 0.4) {
      throw DataError(import::JoinPath(src_dir, uwb_name), 0, 0, "",
                      "the anchor-frame fit failed (range residual MAD " + FormatFixed(mad, 3) +
                          " m > 0.4 m): no usable frame for the anchors");
    }
    anchor_note = "anchor frame: SLAM frame of " + run.seq + " -> " + run.site + "_01 fitted to " +
                  std::to_string(obs.size()) + " ranges of all 4 antennas (Huber 0.5 m): T_W_S " +
                  T_W_S.Describe() + ", range residual MAD " + FormatFixed(mad, 3) + " m";
  }
  const Rigid4 T_W_L = T_W_S.After(T_S_L);
  const Eigen::Matrix3d R_W_S = T_W_S.R();

  // GT: the agent's antenna in W.
  FileLog gt_log(rep, gt_name);
  std::vector<double> tag_z;
  for (const Leica& s : leica) {
    const std::optional<Pose> pose = PoseAt(poses, s.t_ns);
    if (!pose) {
      gt_log.Skip("outside the odometry (the prism -> antenna lever arm needs its orientation)");
      continue;
    }
    const Eigen::Vector3d p = T_W_L(s.p) + R_W_S * (pose->q * (agent->offset - kPrismInBody));
    rec.gt.push_back({s.t_ns, kAgent, p.x(), p.y(), p.z()});
    tag_z.push_back(p.z());
  }
  gt_log.SetKept(static_cast<int>(rec.gt.size()));
  if (rec.gt.empty()) throw DataError(import::JoinPath(gt_root, gt_name), 0, 0, "", "no GT rows");
  const double height = std::round(Percentile(tag_z, 0.5) * 1000.0) / 1000.0;

  // VO: the antenna's pose in S.
  for (const Pose& pose : poses) {
    const Eigen::Vector3d p = pose.p + pose.q * agent->offset;
    rec.vo.push_back({pose.t_ns, kAgent, p.x(), p.y(), Heading(pose.q), kOdometryKeypoints, p.z()});
  }

  // UWB: the agent antenna's ranges.
  const bool reduced = options.ntuviral_ranges == "reduced";
  std::vector<std::pair<UwbRange, double>> ranges;  // with the raw distance (duplicate check)
  for (const Distance& d : distances) {
    if (d.tag != agent->tag || d.antenna != agent->antenna) {
      uwb_log.Skip("another antenna (not the agent's)");
      continue;
    }
    UwbRange r;
    r.t_ns = d.t_ns;
    r.agent = kAgent;
    r.anchor = std::to_string(d.anchor);
    r.range_m = d.distance_m + agent->bias_m;
    if (reduced && r.range_m > 0.0) {
      const std::optional<Pose> pose = PoseAt(poses, d.t_ns);
      if (!pose) {
        uwb_log.Skip("reduced: outside the odometry (no altitude)");
        continue;
      }
      const double z_a = run.anchors->p[d.anchor - kFirstAnchorId].z();
      const double dz = T_W_S(pose->p + pose->q * agent->offset).z() - z_a;
      const double horizontal2 = r.range_m * r.range_m - dz * dz;
      if (!(horizontal2 > 0.0)) {
        uwb_log.Skip("reduced: range shorter than the height difference");
        continue;
      }
      r.range_m = std::sqrt(horizontal2 + (height - z_a) * (height - z_a));
    }
    if (!import::AcceptRange(r.range_m, options, &uwb_log)) continue;
    ranges.push_back({std::move(r), d.distance_m});
  }
  import::SortAndDedupe(
      &ranges, [](const auto& p) { return std::tie(p.first.t_ns, p.first.anchor);
},
      [](const auto& a, const auto& b) {
  return a.second == b.second; }, &uwb_log);
uwb_log.SetKept(static_cast<int>(ranges.size()));
for (auto& p : ranges) rec.uwb.push_back(std::move(p.first));
if (rec.uwb.empty()) throw DataError(import::JoinPath(src_dir, uwb_name), 0, 0, "", "no ranges");

rec.meta.source = "ntuviral/" + run.seq + " (antenna " + options.ntuviral_antenna + ", " +
                  options.ntuviral_ranges +
                  " ranges; vo = SLICT lidar-inertial odometry, not VO; GT = Leica prism fitted "
                  "into the anchor frame)";
if (reduced) rec.meta.tag_height_m = height;
import::FinishRecording({kAgent}, earliest.t_ns(), &rec, rep);
rep->notes = {
    "times: header stamps [ns, unix] of all three files, one clock; t = 0 at the earliest "
    "UWB, odometry or GT row",
    "agent = antenna " + options.ntuviral_antenna + " (body offset (" +
        FormatFixed(agent->offset.x(), 2) + ", " + FormatFixed(agent->offset.y(), 2) + ", " +
        FormatFixed(agent->offset.z(), 2) + ") m), p_b_tag = 0; ranges = distance " +
        FormatFixed(agent->bias_m, 2) +
        " m (ranging_bias); P440, no power fields; the other 3 antennas' ranges skipped",
    "GT frame: Leica -> SLAM of " + run.seq + " fitted (4-DoF, " + std::to_string(leica_fit.n) +
        " prism pairs): T_S_L " + T_S_L.Describe() + ", residual RMS x-y " +
        FormatFixed(leica_fit.rms_xy_m, 3) + " m, z " + FormatFixed(leica_fit.rms_z_m, 3) + " m",
    anchor_note,
    "GT = antenna = T_W_L prism + R_W_B (antenna - prism offset), R from the odometry; a "
    "fitted GT (~0.1 m), not a survey",
    "vo.csv = SLICT lidar-inertial odometry of the antenna in the run's SLAM frame, yaw = "
    "body x heading; keypoints = " +
        std::to_string(kOdometryKeypoints) + " (constant: odometry, not VO)",
    "GT z 5-95% " + FormatFixed(Percentile(tag_z, 0.05), 2) + " .. " +
        FormatFixed(Percentile(tag_z, 0.95), 2) + " m (a drone: the height varies)" +
        (reduced ? "; planar: tag_height_m = median GT antenna z " + FormatFixed(height, 3) +
                       " m, the ranges re-projected to it with the SLAM altitude (reduced)"
                 : "; slant ranges as measured, no tag_height_m: the height is a state, "
                   "vo.csv z the odometry's"),
};
return rec;
}

}  // namespace rovar::io
