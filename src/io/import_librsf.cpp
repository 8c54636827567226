// ImportLibrsf: TUC-ProAut/libRSF datasets/Indoor_UWB ("The Labyrinth Dataset", T. Pfeifer,
// TU Chemnitz, CC BY-SA 4.0) -> Recording (include/rovar/io/importers.hpp).
//
// Source files (readme.txt and NOTES.md of the dataset), space separated, one
// measurement per line, the first field its type:
//   Indoor_UWB_Input.txt
//     range2    t[s] range[m] range_cov[m^2] anchor_x[m] anchor_y[m] anchor_id snr(=0)
//     odom2diff t[s] c0 c1 v_y[m/s] wheel_base[m] cov_c0 cov_c1 cov_v_y   (c0, c1 [m/s])
//   Indoor_UWB_GT.txt
//     point2    t[s] x[m] y[m] 0 0 0 0          (2-D position, covariance all zero)
// Times are decimal seconds with up to 15 digits; they become ns exactly from their
// digits (rounded half up at 1 ns). The three streams share their 233 time stamps.
//
// Output: agent "a0"; anchors = the module ids as written ("105", "107", "108",
// "109") at (anchor_x, anchor_y, 0), checked to be the same on every range2 line; uwb =
// the range (range_cov and snr validated, not used; no power fields); gt x, y without z.
//
// vo.csv is NOT visual odometry: it is the wheel odometry integrated into a pose
// (x, y, yaw) in the odometry's own frame, which starts at (0, 0, 0) at the first
// odom2diff time, one pose per odom2diff line (~7.8 Hz). The keypoint count is the
// constant kOdometryKeypoints (500) so the VO consumers treat it as always tracked.
// Convention (libRSF's own differential-drive factor, NOTES.md): body speed
// v = (c0 + c1) / 2, lateral speed v_y, turn rate omega = (c1 - c0) / (2 wheel_base);
// read literally as right/left wheel speeds with omega = (v_r - v_l) / wheel_base the
// odometry drifts ~0.9 m from GT over the run, this way it stays within ~0.06 m RMS
// (SE(2)-aligned; importers_real_test). Sample k-1's velocities hold over
// [t_{k-1}, t_k], integrated at the mid-interval heading.
//
// Height. The anchors have no height and libRSF treats the ranges as 2-D; the ranges fit
// the 2-D GT distances best with a vertical offset of ~0.06 m (importers_real_test), so
// the run is taken as planar: anchors at z = 0 and meta tag_height_m = 0. Ranges read
// ~+0.10 m long against GT (median; max +0.66 m).

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "io/csv.hpp"
#include "io/import_common.hpp"

namespace rovar::io {
namespace {

using import::FileLog;
using import::Row;
using import::Table;

constexpr const char* kAgent = "a0";
constexpr const char* kInputName = "Indoor_UWB_Input.txt";
constexpr const char* kGtName = "Indoor_UWB_GT.txt";
constexpr double kTwoPi = 6.283185307179586;

template <typename T>
struct Parsed {
  T value;
  std::string text;
};

template <typename T, typename Key>
std::vector<T> SortedValues(std::vector<Parsed<T>>* rows, Key key, FileLog* log) {
  import::SortAndDedupe(
      rows, [&](const Parsed<T>& p) { return key(p.value);
},
      [](const Parsed<T>& a, const Parsed<T>& b) {
  return a.text == b.text; }, log);
std::vector<T> out;
out.reserve(rows->size());
for (Parsed<T>& p : *rows) out.push_back(std::move(p.value));
return out;
}  // namespace

// One odom2diff line: body velocities from its time on.
struct Odometry {
  int64_t t_ns = 0;
  double v = 0.0;      // forward [m/s]
  double v_y = 0.0;    // lateral [m/s]
  double omega = 0.0;  // [rad/s]
};

struct Input {
  std::vector<UwbRange> uwb;
  std::vector<Odometry> odometry;
  std::map<int64_t, Eigen::Vector2d> anchors;  // module id -> position
};

Input ReadInput(const std::string& path,
                const ImportOptions& options,
                ImportReport* report,
                import::Earliest* earliest) {
  Table table(path, kInputName, {/*skip_empty_lines=*/false, /*whitespace_separated=*/true});
  FileLog log(report, kInputName);
  Input input;
  std::vector<Parsed<UwbRange>> ranges;
  std::vector<Parsed<Odometry>> odometry;
  std::map<int64_t, int> anchor_line;
  Row row;
  while (table.Next(&row)) {
    if (row.size() == 0) throw row.Error(-1, "empty line, expected a measurement");
    log.Read();
    const std::string_view type = row.Raw(0);
    if (type == "range2") {
      row.CheckColumnCount(8);
      UwbRange r;
      r.t_ns = row.SecondsNs(1);
      earliest->See(r.t_ns);
      r.range_m = row.Double(2);
      if (!(row.Double(3) >= 0.0)) throw row.Error(3, "expected a range covariance >= 0");
      const Eigen::Vector2d p(row.Double(4), row.Double(5));
      const int64_t id = row.Integer(6);
      if (id < 0) throw row.Error(6, "expected a module id >= 0");
      row.Double(7);  // snr: validated, not used (always 0)
      const auto [it, inserted] = input.anchors.emplace(id, p);
      if (inserted) {
        anchor_line[id] = row.line();
      } else if (it->second != p) {
        throw row.Error(it->second.x() != p.x() ? 4 : 5, "anchor " + std::to_string(id) +
                                                             " moved (first position on line " +
                                                             std::to_string(anchor_line[id]) + ")");
      }
      r.agent = kAgent;
      r.anchor = std::to_string(id);
      if (!import::AcceptRange(r.range_m, options, &log)) continue;
      ranges.push_back({std::move(r), std::string(row.Text())});
    } else if (type == "odom2diff") {
      row.CheckColumnCount(9);
      Odometry o;
      o.t_ns = row.SecondsNs(1);
      earliest->See(o.t_ns);
      const double c0 = row.Double(2), c1 = row.Double(3);
      o.v_y = row.Double(4);
      const double wheel_base = row.Double(5);
      if (!(wheel_base > 0.0)) throw row.Error(5, "expected a wheel base > 0");
      for (int c = 6; c < 9; ++c) {
        if (!(row.Double(c) >= 0.0)) throw row.Error(c, "expected a covariance >= 0");
      }
      o.v = 0.5 * (c0 + c1);
      o.omega = (c1 - c0) / (2.0 * wheel_base);
      odometry.push_back({o, std::string(row.Text())});
    } else {
      throw row.Error(
          0, "unknown measurement type " + QuoteForError(type) + " (expected range2 or odom2diff)");
    }
  }
  input.uwb = SortedValues(
      &ranges, [](const UwbRange& r) { return std::tie(r.t_ns, r.anchor); }, &log);
  input.odometry = SortedValues(
      &odometry, [](const Odometry& o) { return o.t_ns; }, &log);
  log.SetKept(static_cast<int>(input.uwb.size() + input.odometry.size()));
  if (input.uwb.empty()) throw DataError(path, 0, 0, "", "no range2 lines");
  if (input.odometry.size() < 2) throw DataError(path, 0, 0, "", "fewer than 2 odom2diff lines");
  return input;
}

std::vector<GtSample> ReadGt(const std::string& path,
                             ImportReport* report,
                             import::Earliest* earliest) {
  Table table(path, kGtName, {/*skip_empty_lines=*/false, /*whitespace_separated=*/true});
  FileLog log(report, kGtName);
  std::vector<Parsed<GtSample>> rows;
  Row row;
  while (table.Next(&row)) {
    if (row.size() == 0) throw row.Error(-1, "empty line, expected a point2 measurement");
    log.Read();
    if (row.Raw(0) != "point2") {
      throw row.Error(0, "unknown type " + QuoteForError(row.Raw(0)) + " (expected point2)");
    }
    row.CheckColumnCount(8);
    GtSample s;
    s.t_ns = row.SecondsNs(1);
    earliest->See(s.t_ns);
    s.agent = kAgent;
    s.x = row.Double(2);
    s.y = row.Double(3);
    for (int c = 4; c < 8; ++c) row.Double(c);  // covariance: validated, not used
    rows.push_back({std::move(s), std::string(row.Text())});
  }
  std::vector<GtSample> gt = SortedValues(
      &rows, [](const GtSample& s) { return s.t_ns; }, &log);
  log.SetKept(static_cast<int>(gt.size()));
  if (gt.empty()) throw DataError(path, 0, 0, "", "no point2 lines");
  return gt;
}

// The odometry integrated into poses in its own frame (see the header comment).
std::vector<VoSample> Integrate(const std::vector<Odometry>& odometry) {
  std::vector<VoSample> vo;
  vo.reserve(odometry.size());
  double x = 0.0, y = 0.0, yaw = 0.0;
  for (size_t k = 0; k < odometry.size(); ++k) {
    if (k > 0) {
      const Odometry& o = odometry[k - 1];
      const double dt = NsToSeconds(odometry[k].t_ns - o.t_ns);
      const double mid = yaw + 0.5 * o.omega * dt;
      x += (o.v * std::cos(mid) - o.v_y * std::sin(mid)) * dt;
      y += (o.v * std::sin(mid) + o.v_y * std::cos(mid)) * dt;
      yaw = std::remainder(yaw + o.omega * dt, kTwoPi);
    }
    vo.push_back({odometry[k].t_ns, kAgent, x, y, yaw, kOdometryKeypoints, std::nullopt});
  }
  return vo;
}

}  // namespace rovar::io

Recording ImportLibrsf(const std::string& src_dir,
                       const ImportOptions& options,
                       ImportReport* report) {
  ImportReport local;
  ImportReport* rep = import::BeginImport(options, "librsf", report, &local);
  if (!options.run.empty()) {
    throw DataError("librsf: the dataset has one run; leave ImportOptions::run empty (got '" +
                    options.run + "')");
  }
  import::RequireDir(src_dir, "the libRSF datasets/Indoor_UWB folder");

  import::Earliest earliest;
  Input input = ReadInput(import::JoinPath(src_dir, kInputName), options, rep, &earliest);
  Recording rec;
  rec.gt = ReadGt(import::JoinPath(src_dir, kGtName), rep, &earliest);
  for (const auto& [id, p] : input.anchors) {
    rec.anchors.push_back({std::to_string(id), Eigen::Vector3d(p.x(), p.y(), 0.0)});
  }
  std::sort(rec.anchors.begin(), rec.anchors.end(),
            [](const Anchor& a, const Anchor& b) { return a.id < b.id; });
  rec.uwb = std::move(input.uwb);
  rec.vo = Integrate(input.odometry);

  rec.meta.source = "librsf/Indoor_UWB (vo = wheel odometry integrated, not VO: keypoints = " +
                    std::to_string(kOdometryKeypoints) + ")";
  rec.meta.tag_height_m = 0.0;
  import::FinishRecording({kAgent}, earliest.t_ns(), &rec, rep);
  rep->notes = {
      "times: decimal seconds converted exactly to ns; range2, odom2diff and point2 share "
      "their time stamps; t = 0 at the earliest row",
      "anchors = module ids at (x, y, 0); planar run: tag_height_m = 0 (libRSF treats the "
      "ranges as 2-D; best-fitting vertical offset ~0.06 m); ranges ~+0.10 m long (median)",
      "vo.csv = the odom2diff wheel odometry integrated (v = (c0 + c1) / 2, omega = (c1 - c0) "
      "/ (2 wheel_base), libRSF's convention) from (0, 0, 0) in its own frame; keypoints = " +
          std::to_string(kOdometryKeypoints) + " (constant: odometry, not VO)",
      "ranges only: range_cov and snr (always 0) not imported; no rx / first-path power",
  };
  return rec;
}

}  // namespace rovar::io
