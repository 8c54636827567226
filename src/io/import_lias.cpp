// ImportLias: LIAS-CUHKSZ planar trolley, Planar_Dataset/Dynamic, run fast | mid ->
// Recording (include/rovar/io/importers.hpp).
//
// Source files (NOTES.md and Planar_Dataset/Dynamic/README.md of the dataset):
//   UWB_dynamic_exp_RUN.csv            no header, 25 columns: local time
//                                      "YYYY-MM-DD H:MM:SS.mmm", then 24 ranges [m] in
//                                      the order a0-t0, a0-t1, a0-t2, a1-t0, ..., a7-t2;
//                                      an empty or non-positive value = link not measured
//   motion_capture_dynamic_exp_RUN.csv header "time,x,y,z,rotation,,,": time, rigid-body
//                                      centroid x,y,z [m, global frame], 4 quaternion
//                                      numbers c0..c3 (order: see below)
// The slow run's UWB file is not in the snapshot (a clear DataError says so).
//
// Output: agents t0, t1, t2 (one per tag), anchors a0..a7 (README coordinates),
// uwb range only; gt per tag = centroid + R * p_b_tag_k with the README lever arms,
// at the mocap times. UWB times get ImportOptions::lias_uwb_clock_offset_s (default 0,
// see below) to put them on the mocap clock; both files' date-times are read as naive
// wall-clock times.
//
// Quaternion order. The README says qw,qx,qy,qz, but the data start at
// (0.004, 0.9998, 0.017, -0.003): read that way the trolley would be upside down. The
// check (importers_test, OrientationAndClockOffsetFromData, run fast): with yaw =
// 2 atan2(c2, c1) (qw = c1, qz = c2) the tag range residuals, each link's own bias
// removed, spread least (median absolute deviation 0.046 m, against 0.194 m for the
// README order and 0.122 m for no rotation), and the direction of travel follows that
// yaw (within 15 degrees on every moving stretch: the trolley drives along its body x).
// c0 and c3 are a tilt below 2.2 degrees whose x/y assignment the residuals cannot tell
// apart; it moves the tags by < 1 cm and is ignored.
//
// Clock offset. NOTES.md's -0.2 s was found with the order unresolved; with this
// orientation the residuals are tightest at ~0 s (run fast; ~-0.1 s, a flat minimum, on
// the slower run mid), so the default ImportOptions::lias_uwb_clock_offset_s is 0.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <tuple>

#include "io/csv.hpp"
#include "io/import_common.hpp"

namespace rovar::io {
namespace {

using import::FileLog;
using import::Row;
using import::Table;

constexpr int kAnchors = 8;
constexpr int kTags = 3;

const std::array<Eigen::Vector3d, kAnchors> kAnchorPositions = {
    Eigen::Vector3d(-3.4203, 3.0053, 1.0442),  Eigen::Vector3d(0.0016, 3.0110, 1.0446),
    Eigen::Vector3d(3.6056, 2.9795, 1.0463),   Eigen::Vector3d(3.6011, -0.0008, 1.0422),
    Eigen::Vector3d(3.5674, -3.0087, 1.0443),  Eigen::Vector3d(-0.0072, -2.9652, 1.0444),
    Eigen::Vector3d(-3.4673, -2.9587, 1.0445), Eigen::Vector3d(-3.4858, -0.0098, 1.0457)};

// Tags in the rigid-body frame (README, 8/14-8/15 setup) [m].
const std::array<Eigen::Vector3d, kTags> kTagLeverArms = {Eigen::Vector3d(-0.0689, -0.1423, 0.0011),
                                                          Eigen::Vector3d(-0.0750, 0.1402, 0.0016),
                                                          Eigen::Vector3d(0.2034, 0.1451, -0.0008)};

std::string TagId(int k) { return "t" + std::to_string(k); }
std::string AnchorId(int a) { return "a" + std::to_string(a); }

struct MocapSample {
  int64_t t_ns = 0;
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_w_b = Eigen::Matrix3d::Identity();
  std::string text;
};

Eigen::Matrix3d Orientation(const Row& row, const std::string& mode) {
  const double c0 = row.Double(4), c1 = row.Double(5), c2 = row.Double(6), c3 = row.Double(7);
  const double norm = std::sqrt(c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3);
  if (std::abs(norm - 1.0) > 1e-2) {
    throw row.Error(4, "quaternion norm " + FormatFixed(norm, 6) + " is not 1");
  }
  if (mode == "yaw") {
    return Eigen::AngleAxisd(2.0 * std::atan2(c2, c1), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  if (mode == "readme_wxyz")
    return Eigen::Quaterniond(c0, c1, c2, c3).normalized().toRotationMatrix();
  return Eigen::Matrix3d::Identity();  // "none"
}

std::vector<MocapSample> ReadMocap(const std::string& path,
                                   const std::string& name,
                                   const ImportOptions& options,
                                   ImportReport* report,
                                   import::Earliest* earliest) {
  Table table(path, name);
  table.ExpectHeader({"time", "x", "y", "z", "rotation", "", "", ""});
  FileLog log(report, name);
  std::vector<MocapSample> samples;
  samples.reserve(table.LineCount());
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(8);
    log.Read();
    MocapSample s;
    s.t_ns = row.DateTimeNs(0);
    earliest->See(s.t_ns);
    s.p_w_b = {row.Double(1), row.Double(2), row.Double(3)};
    s.R_w_b = Orientation(row, options.lias_orientation);
    s.text = std::string(row.Text());
    samples.push_back(std::move(s));
  }
  import::SortAndDedupe(
      &samples, [](const MocapSample& s) { return s.t_ns;
},
      [](const MocapSample& a, const MocapSample& b) {
  return a.text == b.text; }, &log);
log.SetKept(static_cast<int>(samples.size()));
return samples;
}  // namespace

std::vector<UwbRange> ReadUwb(const std::string& path,
                              const std::string& name,
                              const ImportOptions& options,
                              ImportReport* report,
                              import::Earliest* earliest) {
  Table table(path, name);  // no header
  FileLog log(report, name);
  const int64_t offset_ns = SecondsToNs(options.lias_uwb_clock_offset_s);
  std::vector<UwbRange> ranges;
  ranges.reserve(table.LineCount() * kAnchors * kTags);
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(1 + kAnchors * kTags);
    log.Read();
    const int64_t t_ns = row.DateTimeNs(0) + offset_ns;
    earliest->See(t_ns);
    for (int k = 0; k < kTags; ++k) {  // tag-major: already in (t, agent, anchor) order
      for (int a = 0; a < kAnchors; ++a) {
        const int column = 1 + kTags * a + k;
        if (row.Empty(column)) {
          log.Skip("empty range value (link not measured)");
          continue;
        }
        UwbRange r;
        r.t_ns = t_ns;
        r.agent = TagId(k);
        r.anchor = AnchorId(a);
        r.range_m = row.Double(column);
        if (!import::AcceptRange(r.range_m, options, &log)) continue;
        ranges.push_back(std::move(r));
      }
    }
  }
  import::SortAndDedupe(
      &ranges, [](const UwbRange& r) { return std::tie(r.t_ns, r.agent, r.anchor);
},
      [](const UwbRange& a, const UwbRange& b) {
  return a.range_m == b.range_m; }, &log);
log.SetKept(static_cast<int>(ranges.size()));
return ranges;
}  // namespace rovar::io

}  // namespace

Recording ImportLias(const std::string& src_dir,
                     const ImportOptions& options,
                     ImportReport* report) {
  ImportReport local;
  ImportReport* rep = import::BeginImport(options, "lias", report, &local);

  const std::string& run = options.run;
  if (run != "fast" && run != "mid" && run != "slow") {
    throw DataError(
        "lias: ImportOptions::run must name the run: fast or mid (slow has no UWB "
        "file in this snapshot), got '" +
        run + "'");
  }
  import::RequireDir(src_dir, "the LIAS Planar_Dataset/Dynamic folder");
  const std::string uwb_name = "UWB_dynamic_exp_" + run + ".csv";
  const std::string mocap_name = "motion_capture_dynamic_exp_" + run + ".csv";
  const std::string uwb_path = import::JoinPath(src_dir, uwb_name);
  if (run == "slow") {
    import::RequireFile(uwb_path, uwb_name +
                                      " (the slow run's UWB file is not in this "
                                      "snapshot of the dataset, see NOTES.md; use "
                                      "run fast or mid)");
  }

  Recording rec;
  for (int a = 0; a < kAnchors; ++a) rec.anchors.push_back({AnchorId(a), kAnchorPositions[a]});
  import::Earliest earliest;
  rec.uwb = ReadUwb(uwb_path, uwb_name, options, rep, &earliest);
  const std::vector<MocapSample> mocap =
      ReadMocap(import::JoinPath(src_dir, mocap_name), mocap_name, options, rep, &earliest);
  if (mocap.empty()) throw DataError(import::JoinPath(src_dir, mocap_name), 0, 0, "", "no rows");

  std::vector<double> tag_z;
  rec.gt.reserve(mocap.size() * kTags);
  tag_z.reserve(mocap.size() * kTags);
  for (int k = 0; k < kTags; ++k) {
    for (const MocapSample& s : mocap) {
      const Eigen::Vector3d p_w_tag = s.p_w_b + s.R_w_b * kTagLeverArms[k];
      rec.gt.push_back({s.t_ns, TagId(k), p_w_tag.x(), p_w_tag.y(), p_w_tag.z()});
      tag_z.push_back(p_w_tag.z());
    }
  }
  std::nth_element(tag_z.begin(), tag_z.begin() + tag_z.size() / 2, tag_z.end());
  std::stable_sort(rec.gt.begin(), rec.gt.end(), [](const GtSample& a, const GtSample& b) {
    return std::tie(a.t_ns, a.agent) < std::tie(b.t_ns, b.agent);
  });

  rec.meta.source = "lias/dynamic/" + run;
  rec.meta.tag_height_m = std::round(tag_z[tag_z.size() / 2] * 1000.0) / 1000.0;
  std::vector<std::string> agents;
  for (int k = 0; k < kTags; ++k) agents.push_back(TagId(k));
  import::FinishRecording(agents, earliest.t_ns(), &rec, rep);
  rep->notes = {
      "UWB times + " + FormatFixed(options.lias_uwb_clock_offset_s, 3) +
          " s onto the mocap clock (lias_uwb_clock_offset_s); date-times read as naive "
          "wall-clock time",
      "t = 0 at the earliest UWB (after the offset) or mocap row",
      "GT per tag = mocap centroid + R * lever arm (README); orientation '" +
          options.lias_orientation +
          "' (yaw = 2 atan2(c2, c1): the README's qw,qx,qy,qz order contradicts the data)",
      "tag_height_m = median GT tag z " + FormatFixed(*rec.meta.tag_height_m, 3) +
          " m (flat floor); anchors coplanar at ~1.04 m, z weakly observable",
      "ranges only: no rx power, CIR or first-path power; range values 0, negative or empty "
      "= link not measured",
  };
  return rec;
}

}  // namespace rovar::io
