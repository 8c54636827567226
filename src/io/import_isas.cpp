// ImportIsas: KIT-ISAS/SFUISE ISAS-Walk1 (Li, Cao, Hanebeck, RA-L 2023; no data licence
// stated: tests and evaluation only) -> Recording and the UWB device's own fix
// (include/rovar/io/importers.hpp). A pedestrian holds a UWB tag, an IMU and a Vive
// tracker among 5 anchors; no camera.
//
// Source files (dataset/csv/<run>/, NOTES.md of the dataset; times in seconds since
// 1970, `stamp` = the message header stamp, used throughout):
//   anchor_list.csv        anchor_id,x,y,z,first_bag_time,n_msgs_seen  (anchor frame, m)
//   uwb_ranges.csv         bag_time,stamp,stick_id,stick_t_ms,anchor_id,anchor_x,anchor_y,
//                          anchor_z,pr,range,mean,var,fpp,rxp,csn,cmn,toc,ra,noga,nora
//   imu.csv                bag_time,stamp,frame_id,qx,qy,qz,qw,wx,wy,wz,ax,ay,az
//   vive_gt.csv            bag_time,stamp,frame_id,child_frame_id,tx,ty,tz,qx,qy,qz,qw
//   rtls_pose_onboard.csv  bag_time,stamp,frame_id,x,y,z,qx,qy,qz,qw  (the device's fix)
// Output: agent "a0"; anchors by their ids; uwb = the rows with ra == 1 (ra == 0 is a
// stale slot), without the re-sent ones (a row equal to its anchor's previous valid row
// in range, mean, var, fpp, rxp, csn and cmn: the device renews each range at ~8 Hz and
// publishes at ~16 Hz), no powers (fpp and rxp are in undocumented units, not dBm);
// imu = the angular velocity and the acceleration (gravity included), the board's own
// orientation not kept; no tag height (the walk spans 0.8-1.8 m). rovar's world is z
// up: where the anchor frame has z down (AnchorFrameUp below: the IMU against the GT;
// ISAS-Walk1's has), anchors, GT and the device's fix are turned by pi about x, the
// lowest anchor at z = 0.
//
// GT. The Vive frame is not the anchor frame. The Vive positions are brought into it by
// a rigid 6-DoF fit of the ranges, r ~ |R p_vive(t) + t - a|: Ceres, Huber (0.3 m),
// seeded from each of the 6 signed Vive axes as up times 8 headings (the translation
// maps the positions' centroid onto the anchors'), the best seed refined on every range
// (SelectedFit below). The tag is taken at the tracker: the lever arm between them is
// unknown (SFUISE's config gives ~0.1 m) and stays in the GT error (NOTES.md: a median
// |range - distance| of ~0.08 m).

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <tuple>
#include <utility>

#include "io/csv.hpp"
#include "io/import_common.hpp"

namespace rovar::io {
namespace {

using import::FileLog;
using import::Row;
using import::Table;

constexpr const char* kAgent = "a0";
constexpr const char* kDefaultRun = "ISAS-Walk1";
constexpr double kHuberM = 0.3;
constexpr double kMaxFitMadM = 0.3;             // a worse fit is no frame
constexpr int64_t kMaxViveGapNs = 100'000'000;  // GT interpolation across at most this
constexpr double kPi = 3.14159265358979323846;

std::vector<Anchor> ReadAnchors(const std::string& dir, ImportReport* report) {
  Table table(import::JoinPath(dir, "anchor_list.csv"), "anchor_list.csv");
  table.ExpectHeader({"anchor_id", "x", "y", "z", "first_bag_time", "n_msgs_seen"});
  FileLog log(report, "anchor_list.csv");
  std::vector<Anchor> anchors;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(6);
    log.Read();
    const int64_t id = row.Integer(0);
    if (id < 0) throw row.Error(0, "expected an anchor id >= 0");
    for (const Anchor& a : anchors) {
      if (a.id == std::to_string(id)) throw row.Error(0, "anchor " + a.id + " listed twice");
    }
    anchors.push_back({std::to_string(id), {row.Double(1), row.Double(2), row.Double(3)}});
  }
  if (anchors.size() < 3) throw DataError(table.path(), 0, 0, "", "fewer than 3 anchors");
  log.SetKept(static_cast<int>(anchors.size()));
  return anchors;
}

// The valid, renewed ranges, in file order (the file is in time order per report).
std::vector<UwbRange> ReadRanges(const std::string& dir,
                                 const std::vector<Anchor>& anchors,
                                 const ImportOptions& options,
                                 ImportReport* report,
                                 import::Earliest* earliest) {
  Table table(import::JoinPath(dir, "uwb_ranges.csv"), "uwb_ranges.csv");
  table.ExpectHeader({"bag_time", "stamp",    "stick_id", "stick_t_ms", "anchor_id",
                      "anchor_x", "anchor_y", "anchor_z", "pr",         "range",
                      "mean",     "var",      "fpp",      "rxp",        "csn",
                      "cmn",      "toc",      "ra",       "noga",       "nora"});
  FileLog log(report, "uwb_ranges.csv");
  std::map<std::string, std::string> previous;  // anchor -> its last valid report (range..cmn)
  std::vector<UwbRange> out;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(20);
    log.Read();
    UwbRange r;
    r.t_ns = row.SecondsNs(1);
    earliest->See(r.t_ns);
    r.agent = kAgent;
    r.anchor = std::to_string(row.Integer(4));
    const auto anchor = std::find_if(anchors.begin(), anchors.end(),
                                     [&](const Anchor& a) { return a.id == r.anchor; });
    if (anchor == anchors.end()) throw row.Error(4, "anchor not in anchor_list.csv");
    const Eigen::Vector3d p(row.Double(5), row.Double(6), row.Double(7));
    if ((p - anchor->p_w_anchor).norm() > 1e-6) {
      throw row.Error(5, "anchor position differs from anchor_list.csv");
    }
    r.range_m = row.Double(9);
    for (int c = 10; c <= 15; ++c) row.Double(c);  // mean .. cmn: validated
    const int64_t valid = row.Integer(17);
    if (valid != 0 && valid != 1) throw row.Error(17, "expected ra 0 or 1");
    if (valid == 0) {
      log.Skip("ra = 0 (stale slot)");
      continue;
    }
    std::string report_text;
    for (int c = 9; c <= 15; ++c) report_text += std::string(row.Raw(c)) + ",";
    std::string& last = previous[r.anchor];
    if (report_text == last) {
      log.Skip("the anchor's previous range re-sent");
      continue;
    }
    last = report_text;
    if (!import::AcceptRange(r.range_m, options, &log)) continue;
    out.push_back(std::move(r));
  }
  const auto key = [](const UwbRange& r) { return std::tie(r.t_ns, r.anchor); };
  const auto same = [](const UwbRange& x, const UwbRange& y) { return x.range_m == y.range_m; };
  import::SortAndDedupe(&out, key, same, &log);
  log.SetKept(static_cast<int>(out.size()));
  if (out.empty()) throw DataError(table.path(), 0, 0, "", "no valid range");
  return out;
}

std::vector<ImuSample> ReadImu(const std::string& dir, ImportReport* report) {
  Table table(import::JoinPath(dir, "imu.csv"), "imu.csv");
  table.ExpectHeader({"bag_time", "stamp", "frame_id", "qx", "qy", "qz", "qw", "wx", "wy", "wz",
                      "ax", "ay", "az"});
  FileLog log(report, "imu.csv");
  std::vector<ImuSample> out;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(13);
    log.Read();
    for (int c = 3; c <= 6; ++c) row.Double(c);  // the board's orientation: validated
    ImuSample s;
    s.t_ns = row.SecondsNs(1);
    s.agent = kAgent;
    s.gyro = {row.Double(7), row.Double(8), row.Double(9)};
    s.acc = {row.Double(10), row.Double(11), row.Double(12)};
    out.push_back(std::move(s));
  }
  const auto key = [](const ImuSample& s) { return s.t_ns; };
  const auto same = [](const ImuSample& x, const ImuSample& y) {
    return x.acc == y.acc && x.gyro == y.gyro;
  };
  import::SortAndDedupe(&out, key, same, &log);
  log.SetKept(static_cast<int>(out.size()));
  return out;
}

struct Stamped {
  int64_t t_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

// Positions of a pose table (x, y, z at `first`), by stamp.
std::vector<Stamped> ReadPositions(const std::string& dir,
                                   const std::string& name,
                                   const std::vector<std::string>& header,
                                   int first,
                                   ImportReport* report,
                                   import::Earliest* earliest) {
  Table table(import::JoinPath(dir, name), name);
  table.ExpectHeader(header);
  FileLog log(report, name);
  std::vector<Stamped> out;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(static_cast<int>(header.size()));
    log.Read();
    Stamped s;
    s.t_ns = row.SecondsNs(1);
    if (earliest != nullptr) earliest->See(s.t_ns);
    s.p = {row.Double(first), row.Double(first + 1), row.Double(first + 2)};
    for (size_t c = first + 3; c < header.size(); ++c) row.Double(static_cast<int>(c));
    out.push_back(s);
  }
  const auto key = [](const Stamped& s) { return s.t_ns; };
  const auto same = [](const Stamped& x, const Stamped& y) { return x.p == y.p; };
  import::SortAndDedupe(&out, key, same, &log);
  log.SetKept(static_cast<int>(out.size()));
  if (out.size() < 2) throw DataError(table.path(), 0, 0, "", "fewer than 2 rows");
  return out;
}

std::optional<Eigen::Vector3d> PositionAt(const std::vector<Stamped>& track, int64_t t_ns) {
  const auto after = std::lower_bound(track.begin(), track.end(), t_ns,
                                      [](const Stamped& s, int64_t t) { return s.t_ns < t; });
  if (after == track.end() || after == track.begin()) {
    if (after != track.end() && after->t_ns == t_ns) return after->p;
    return std::nullopt;
  }
  const Stamped& before = *std::prev(after);
  if (after->t_ns - before.t_ns > kMaxViveGapNs) return std::nullopt;
  const double u =
      static_cast<double>(t_ns - before.t_ns) / static_cast<double>(after->t_ns - before.t_ns);
  return before.p + u * (after->p - before.p);
}

// ---- the Vive -> anchor frame fit -------------------------------------------------------

struct RangeAtVive {
  Eigen::Vector3d q;  // Vive position at the range time
  Eigen::Vector3d a;  // anchor
  double r = 0.0;

  template <typename T>
  bool operator()(const T* rotation, const T* translation, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> R(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    const Eigen::Matrix<T, 3, 1> d = R * q.cast<T>() + t - a.cast<T>();
    residual[0] = T(r) - d.norm();
    return true;
  }
};

struct Rigid {
  Eigen::Quaterniond R = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d operator()(const Eigen::Vector3d& p) const { return R * p + t; }
};

// Huber-robust fit from `seed`; returns the final cost.
double Refine(const std::vector<RangeAtVive>& obs, int iterations, Rigid* T) {
  ceres::Problem problem;
  double q[4] = {T->R.x(), T->R.y(), T->R.z(), T->R.w()};
  double t[3] = {T->t.x(), T->t.y(), T->t.z()};
  for (const RangeAtVive& o : obs) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<RangeAtVive, 1, 4, 3>(new RangeAtVive(o)),
        new ceres::HuberLoss(kHuberM), q, t);
  }
  problem.SetManifold(q, new ceres::EigenQuaternionManifold);
  ceres::Solver::Options options;
  options.max_num_iterations = iterations;
  options.linear_solver_type = ceres::DENSE_QR;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  T->R = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
  T->t = Eigen::Vector3d(t[0], t[1], t[2]);
  return summary.final_cost;
}

// The best of 48 seeds (each signed Vive axis as up, 8 headings) on a subsample of at
// most 1000 ranges, refined on all; *mad: the residuals' median absolute deviation.
Rigid FitViveToAnchors(const std::vector<RangeAtVive>& obs, double* mad) {
  std::vector<RangeAtVive> sub;
  const size_t step = std::max<size_t>(1, obs.size() / 1000);
  for (size_t i = 0; i < obs.size(); i += step) sub.push_back(obs[i]);
  Eigen::Vector3d mq = Eigen::Vector3d::Zero(), ma = Eigen::Vector3d::Zero();
  for (const RangeAtVive& o : sub) mq += o.q, ma += o.a;
  mq /= static_cast<double>(sub.size());
  ma /= static_cast<double>(sub.size());
  Rigid best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 6; ++axis) {
    Eigen::Vector3d up = Eigen::Vector3d::Zero();
    up[axis / 2] = axis % 2 == 0 ? 1.0 : -1.0;
    const Eigen::Quaterniond tilt =
        Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ());
    for (int k = 0; k < 8; ++k) {
      Rigid T;
      T.R = Eigen::AngleAxisd(k * kPi / 4.0, Eigen::Vector3d::UnitZ()) * tilt;
      T.t = ma - T.R * mq;
      const double cost = Refine(sub, 30, &T);
      if (cost < best_cost) best_cost = cost, best = T;
    }
  }
  Refine(obs, 100, &best);
  std::vector<double> residuals;
  for (const RangeAtVive& o : obs) residuals.push_back(o.r - (best(o.q) - o.a).norm());
  *mad = import::MedianAbsoluteDeviation(std::move(residuals));
  return best;
}

Rigid SelectedFit(const std::vector<UwbRange>& uwb,
                  const std::vector<Anchor>& anchors,
                  const std::vector<Stamped>& vive,
                  const std::string& vive_path,
                  std::string* note) {
  std::vector<RangeAtVive> obs;
  for (const UwbRange& r : uwb) {
    const std::optional<Eigen::Vector3d> q = PositionAt(vive, r.t_ns);
    if (!q) continue;
    for (const Anchor& a : anchors) {
      if (a.id == r.anchor) obs.push_back({*q, a.p_w_anchor, r.range_m});
    }
  }
  if (obs.size() < 100) {
    throw DataError(vive_path, 0, 0, "",
                    "fewer than 100 ranges within the Vive track: no anchor-frame fit");
  }
  double mad = 0.0;
  const Rigid T = FitViveToAnchors(obs, &mad);
  if (!(mad <= kMaxFitMadM)) {
    throw DataError(vive_path, 0, 0, "",
                    "the Vive -> anchor frame fit failed (range residual MAD " +
                        FormatFixed(mad, 3) + " m > " + FormatFixed(kMaxFitMadM, 1) + " m)");
  }
  const Eigen::Vector3d up = T.R.inverse() * Eigen::Vector3d::UnitZ();
  *note = "GT = the Vive tracker in the anchor frame: rigid 6-DoF fit to " +
          std::to_string(obs.size()) + " ranges (Huber " + FormatFixed(kHuberM, 1) + " m), t (" +
          FormatFixed(T.t.x(), 3) + ", " + FormatFixed(T.t.y(), 3) + ", " +
          FormatFixed(T.t.z(), 3) + ") m, anchor-frame up = Vive (" + FormatFixed(up.x(), 3) +
          ", " + FormatFixed(up.y(), 3) + ", " + FormatFixed(up.z(), 3) + "), range residual MAD " +
          FormatFixed(mad, 3) + " m; the tag taken at the tracker";
  return T;
}

// Moving average of `x` over `width` samples (centred; shorter at the ends).
std::vector<double> Smooth(const std::vector<double>& x, int width) {
  std::vector<double> out(x.size());
  const int half = width / 2, n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    int count = 0;
    for (int k = std::max(0, i - half); k <= std::min(n - 1, i + half); ++k, ++count) sum += x[k];
    out[i] = sum / count;
  }
  return out;
}

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0.0, mb = 0.0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

// Which way is up in the anchor frame: the IMU's specific force |f| = |a - g_w| against
// the GT's acceleration a (both smoothed over ~0.2 s, at the GT's times) with g_w =
// (0, 0, -g) (z up) and (0, 0, +g) (z down); the better correlation wins when it leads
// by 0.2. Returns +1 (up), -1 (down) or 0 (undecided); *note says which and by how much.
int AnchorFrameUp(const std::vector<Stamped>& gt,
                  const std::vector<ImuSample>& imu,
                  std::string* note) {
  constexpr double kG = 9.81;
  std::vector<double> ax, ay, az, f;
  std::vector<int64_t> t;
  for (size_t i = 1; i + 1 < gt.size(); ++i) {
    const double dt0 = static_cast<double>(gt[i].t_ns - gt[i - 1].t_ns) * 1e-9;
    const double dt1 = static_cast<double>(gt[i + 1].t_ns - gt[i].t_ns) * 1e-9;
    if (dt0 <= 0.0 || dt1 <= 0.0 || dt0 > 0.1 || dt1 > 0.1) continue;
    const auto acc = [&](int c) {
      return 2.0 * ((gt[i + 1].p[c] - gt[i].p[c]) / dt1 - (gt[i].p[c] - gt[i - 1].p[c]) / dt0) /
             (dt0 + dt1);
    };
    const auto after =
        std::lower_bound(imu.begin(), imu.end(), gt[i].t_ns,
                         [](const ImuSample& s, int64_t time) { return s.t_ns < time; });
    if (after == imu.begin() || after == imu.end()) continue;
    t.push_back(gt[i].t_ns);
    ax.push_back(acc(0));
    ay.push_back(acc(1));
    az.push_back(acc(2));
    f.push_back(std::prev(after)->acc.norm());
  }
  *note = "anchor frame up: undecided (too little IMU under the GT)";
  if (t.size() < 200) return 0;
  for (std::vector<double>* x : {&ax, &ay, &az, &f}) *x = Smooth(Smooth(*x, 9), 9);
  std::vector<double> up(t.size()), down(t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    up[i] = std::sqrt(ax[i] * ax[i] + ay[i] * ay[i] + (az[i] + kG) * (az[i] + kG));
    down[i] = std::sqrt(ax[i] * ax[i] + ay[i] * ay[i] + (az[i] - kG) * (az[i] - kG));
  }
  const double c_up = Correlation(f, up), c_down = Correlation(f, down);
  const int sign = c_up > c_down + 0.2 ? 1 : c_down > c_up + 0.2 ? -1 : 0;
  *note = std::string("anchor frame up: ") +
          (sign > 0   ? "z"
           : sign < 0 ? "-z"
                      : "undecided") +
          " (IMU |f| vs the GT's |a - g|: " + "correlation " + FormatFixed(c_up, 3) +
          " with z up, " + FormatFixed(c_down, 3) + " with z down)";
  return sign;
}

// src_dir/run; with no run named, src_dir/ISAS-Walk1, or src_dir itself (the walk's folder).
std::string RunDir(const std::string& src_dir, const std::string& run) {
  if (!run.empty()) return import::JoinPath(src_dir, run);
  const std::string dir = import::JoinPath(src_dir, kDefaultRun);
  return std::filesystem::is_directory(dir) ? dir : src_dir;
}

}  // namespace

Recording ImportIsas(const std::string& src_dir,
                     const ImportOptions& options,
                     ImportReport* report,
                     Trajectories* baselines) {
  ImportReport local;
  ImportReport* rep = import::BeginImport(options, "isas", report, &local);
  const std::string dir = RunDir(src_dir, options.run);
  import::RequireDir(dir, "an ISAS run folder (dataset/csv/ISAS-Walk1: uwb_ranges.csv, ...)");

  Recording rec;
  import::Earliest earliest;
  rec.anchors = ReadAnchors(dir, rep);
  rec.uwb = ReadRanges(dir, rec.anchors, options, rep, &earliest);
  rec.imu = ReadImu(dir, rep);
  const std::vector<std::string> pose_header = {
      "bag_time", "stamp", "frame_id", "child_frame_id", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  const std::vector<Stamped> vive =
      ReadPositions(dir, "vive_gt.csv", pose_header, 4, rep, &earliest);
  std::string fit_note;
  const Rigid T =
      SelectedFit(rec.uwb, rec.anchors, vive, import::JoinPath(dir, "vive_gt.csv"), &fit_note);
  std::vector<Stamped> track;  // the Vive in the anchor frame
  for (const Stamped& s : vive) track.push_back({s.t_ns, T(s.p)});
  // The IMU starts before the first range or GT row: its earlier samples are dropped.
  const auto first_imu = std::find_if(rec.imu.begin(), rec.imu.end(), [&](const ImuSample& s) {
    return s.t_ns >= earliest.t_ns();
  });
  FileLog imu_log(rep, "imu.csv");
  imu_log.Skip("before t = 0 (the first range or GT row)",
               static_cast<int>(first_imu - rec.imu.begin()));
  rec.imu.erase(rec.imu.begin(), first_imu);
  imu_log.SetKept(static_cast<int>(rec.imu.size()));
  // rovar's world is z up: a z-down anchor frame is turned by pi about x, its lowest
  // anchor at z = 0 (the floor is not given).
  std::string up_note;
  const bool flip = AnchorFrameUp(track, rec.imu, &up_note) < 0;
  double lowest = std::numeric_limits<double>::infinity();
  for (const Anchor& a : rec.anchors) lowest = std::min(lowest, -a.p_w_anchor.z());
  const auto to_world = [&](const Eigen::Vector3d& p) {
    return flip ? Eigen::Vector3d(p.x(), -p.y(), -p.z() - lowest) : p;
  };
  for (Anchor& a : rec.anchors) a.p_w_anchor = to_world(a.p_w_anchor);
  for (const Stamped& s : track) {
    const Eigen::Vector3d p = to_world(s.p);
    rec.gt.push_back({s.t_ns, kAgent, p.x(), p.y(), p.z()});
  }
  if (flip) {
    up_note += "; turned by pi about x (y, z -> -y, -z), z = 0 at the lowest anchor";
  }

  rec.meta.source = "isas/" + import::PathTail(dir, 1) +
                    " (KIT-ISAS/SFUISE: a pedestrian, UWB + IMU, no camera; GT = the Vive "
                    "tracker fitted to the ranges)";
  import::FinishRecording({kAgent}, earliest.t_ns(), &rec, rep);
  rep->notes = {
      "times: the message stamps, decimal seconds converted exactly to ns; t = 0 at the "
      "earliest range or Vive row",
      "uwb: ra == 1 only, each anchor's re-sent range dropped (~8 Hz renewed, ~16 Hz sent); "
      "no powers (fpp, rxp: undocumented units); a few gross outliers kept (real data)",
      "imu: angular velocity and acceleration (gravity included) of the Waveshare Sense HAT "
      "B; its own orientation not kept",
      fit_note,
      up_note,
      "no tag_height_m: the tag goes from ~0.8 to ~1.8 m",
  };
  if (baselines != nullptr) {
    baselines->clear();
    const std::vector<Stamped> fix = ReadPositions(
        dir, "rtls_pose_onboard.csv",
        {"bag_time", "stamp", "frame_id", "x", "y", "z", "qx", "qy", "qz", "qw"}, 3, rep, nullptr);
    Trajectory& device = (*baselines)["device"];
    device.agent = kAgent;
    FileLog fix_log(rep, "rtls_pose_onboard.csv");
    for (const Stamped& s : fix) {
      if (s.t_ns < earliest.t_ns()) {
        fix_log.Skip("before t = 0");
        continue;
      }
      TrajectoryPoint point;
      point.t_ns = s.t_ns - earliest.t_ns();
      point.p_w_b = to_world(s.p);
      device.points.push_back(point);
    }
    rep->notes.push_back(
        "baselines/device: the UWB device's own fix (rtls_pose_onboard.csv), as it is (its "
        "first fixes are outliers)");
  }
  return rec;
}

}  // namespace rovar::io
