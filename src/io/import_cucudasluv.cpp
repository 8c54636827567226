// ImportCucudasluv and ImportCucudasluvBaselines: cucudasluv/UWB-dataset
// Dynamic_measurements/{LOS,NLOS}/Trajectory_{A,B}/Case_N -> Recording and the authors'
// LS / ESKF estimates (include/rovar/io/importers.hpp).
//
// Source files of one run (NOTES.md of the dataset):
//   A<id>.csv       %time,field.stamp,field.id,field.x,field.y,field.z,
//                   field.distanceFromTag,field.rssi,field.rssi_fp  (rostopic echo -p)
//                   times in ns (ROS clock); the anchor position is constant per file
//                   (local metric frame of trajectory.csv); range [m]; rssi and rssi_fp
//                   [dBm] (DWM1001 total and first-path power)
//   trajectory.csv  timestamp,x,y,z,heading_degrees: RTK GT, timestamp in ns written as
//                   a float (1.7345014855003267e+18: converted exactly from its digits;
//                   the float itself has ~256 ns resolution), z ~ ground level
//   LS.csv, ESKF.csv  timestamp[ns],x,y,z: the authors' estimates (ESKF repeats rows)
// Output: agent "tag", anchors A<id> in id order, uwb t = field.stamp (the message stamp;
// %time is the receive time, < 1 ms later), rx_power = rssi, fp_power = rssi_fp; gt z =
// trajectory z + cucudasluv_tag_above_gt_m (1 m: the authors' evaluation compares the
// estimate with GT z + 1), GT rows with |z| >= 0.5 m dropped as the authors do.

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <tuple>

#include "io/csv.hpp"
#include "io/import_common.hpp"

namespace rovar::io {
namespace {

namespace fs = std::filesystem;
using import::FileLog;
using import::Row;
using import::Table;

constexpr const char* kAgent = "tag";

struct Run {
  std::string dir;
  std::string label;  // "LOS/Trajectory_A/Case_1"
};

Run ResolveRun(const std::string& src_dir, const std::string& run) {
  Run out;
  out.dir = run.empty() ? src_dir : import::JoinPath(src_dir, run);
  import::RequireDir(out.dir, "a cucudasluv case folder (A<id>.csv, trajectory.csv)");
  out.label = import::PathTail(out.dir, 3);
  return out;
}

struct AnchorFile {
  int id = 0;
  std::string name;
};

std::vector<AnchorFile> FindAnchorFiles(const std::string& dir) {
  std::vector<AnchorFile> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const std::optional<int> number = import::NumberedName(name, "A", ".csv", 1, 4);
    if (entry.is_regular_file() && number) files.push_back({*number, name});
  }
  if (files.empty()) throw DataError(dir, 0, 0, "", "no anchor files A<id>.csv");
  std::sort(files.begin(), files.end(),
            [](const AnchorFile& a, const AnchorFile& b) { return a.id < b.id; });
  return files;
}

template <typename T>
struct Parsed {
  T value;
  std::string text;
};

// rssi / rssi_fp [dBm]; "-inf" (the chip reported no power, once in NLOS/A/Case_2) is
// left empty and counted; the range is kept.
std::optional<double> Power(const Row& row, int column, FileLog* log) {
  if (row.Raw(column) == "-inf") {
    log->Adjust(std::string(column == 7 ? "rssi" : "rssi_fp") + " = -inf: left empty (range kept)");
    return std::nullopt;
  }
  return row.Double(column);
}

std::vector<UwbRange> ReadAnchorFile(const std::string& dir,
                                     const AnchorFile& file,
                                     const ImportOptions& options,
                                     ImportReport* report,
                                     import::Earliest* earliest,
                                     Anchor* anchor) {
  Table table(import::JoinPath(dir, file.name), file.name);
  table.ExpectHeader({"%time", "field.stamp", "field.id", "field.x", "field.y", "field.z",
                      "field.distanceFromTag", "field.rssi", "field.rssi_fp"});
  FileLog log(report, file.name);
  anchor->id = "A" + std::to_string(file.id);
  bool have_position = false;
  std::vector<Parsed<UwbRange>> rows;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(9);
    log.Read();
    row.Integer(0);  // receive time: validated, not used
    UwbRange r;
    r.t_ns = row.Integer(1);
    if (r.t_ns <= 0) throw row.Error(1, "expected a positive time in ns");
    earliest->See(r.t_ns);
    if (row.Integer(2) != file.id) {
      throw row.Error(2, "anchor id differs from the file name " + file.name);
    }
    const Eigen::Vector3d p(row.Double(3), row.Double(4), row.Double(5));
    if (!have_position) {
      anchor->p_w_anchor = p;
      have_position = true;
    } else if (p != anchor->p_w_anchor) {
      const int column = p.x() != anchor->p_w_anchor.x()   ? 3
                         : p.y() != anchor->p_w_anchor.y() ? 4
                                                           : 5;
      throw row.Error(column, "anchor position changes within the file");
    }
    r.agent = kAgent;
    r.anchor = anchor->id;
    r.range_m = row.Double(6);
    r.rx_power_dbm = Power(row, 7, &log);
    r.fp_power_dbm = Power(row, 8, &log);
    if (!import::AcceptRange(r.range_m, options, &log)) continue;
    rows.push_back({std::move(r), std::string(row.Text())});
  }
  if (!have_position) {
    throw DataError(table.path(), 0, 0, "", "no rows: the anchor position is unknown");
  }
  import::SortAndDedupe(
      &rows, [](const Parsed<UwbRange>& p) { return p.value.t_ns;
},
      [](const Parsed<UwbRange>& a, const Parsed<UwbRange>& b) {
  return a.text == b.text; },
      &log);
log.SetKept(static_cast<int>(rows.size()));
std::vector<UwbRange> out;
for (Parsed<UwbRange>& p : rows) out.push_back(std::move(p.value));
return out;
}  // namespace

std::vector<GtSample> ReadTrajectory(const std::string& dir,
                                     const ImportOptions& options,
                                     ImportReport* report,
                                     import::Earliest* earliest) {
  Table table(import::JoinPath(dir, "trajectory.csv"), "trajectory.csv");
  table.ExpectHeader({"timestamp", "x", "y", "z", "heading_degrees"});
  FileLog log(report, "trajectory.csv");
  const std::string z_reason =
      "|z| >= " + FormatFixed(options.cucudasluv_max_abs_gt_z_m, 2) + " m (authors' filter)";
  std::vector<Parsed<GtSample>> rows;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(5);
    log.Read();
    GtSample s;
    s.t_ns = row.DecimalIntegerNs(0);
    earliest->See(s.t_ns);
    s.agent = kAgent;
    s.x = row.Double(1);
    s.y = row.Double(2);
    const double z = row.Double(3);
    row.Double(4);  // heading: validated, not used
    if (std::abs(z) >= options.cucudasluv_max_abs_gt_z_m) {
      log.Skip(z_reason);
      continue;
    }
    s.z = z + options.cucudasluv_tag_above_gt_m;
    rows.push_back({std::move(s), std::string(row.Text())});
  }
  import::SortAndDedupe(
      &rows, [](const Parsed<GtSample>& p) { return p.value.t_ns;
},
      [](const Parsed<GtSample>& a, const Parsed<GtSample>& b) {
  return a.text == b.text; },
      &log);
log.SetKept(static_cast<int>(rows.size()));
std::vector<GtSample> out;
for (Parsed<GtSample>& p : rows) out.push_back(std::move(p.value));
return out;
}  // namespace rovar::io

Trajectory ReadEstimate(const std::string& dir,
                        const std::string& name,
                        int64_t origin_ns,
                        ImportReport* report) {
  Table table(import::JoinPath(dir, name), name);
  table.ExpectHeader({"timestamp", "x", "y", "z"});
  FileLog log(report, name);
  std::vector<Parsed<TrajectoryPoint>> rows;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(4);
    log.Read();
    TrajectoryPoint p;
    p.t_ns = row.DecimalIntegerNs(0);
    p.p_w_b = {row.Double(1), row.Double(2), row.Double(3)};
    if (p.t_ns < origin_ns) {
      log.Skip("before t = 0 of the recording");
      continue;
    }
    p.t_ns -= origin_ns;
    rows.push_back({std::move(p), std::string(row.Text())});
  }
  import::SortAndDedupe(
      &rows, [](const Parsed<TrajectoryPoint>& p) { return p.value.t_ns;
},
      [](const Parsed<TrajectoryPoint>& a, const Parsed<TrajectoryPoint>& b) {
  return a.text == b.text;
      },
      &log);
log.SetKept(static_cast<int>(rows.size()));
Trajectory trajectory;
trajectory.agent = kAgent;
for (Parsed<TrajectoryPoint>& p : rows) trajectory.points.push_back(std::move(p.value));
return trajectory;
}

}  // namespace

Recording ImportCucudasluv(const std::string& src_dir,
                           const ImportOptions& options,
                           ImportReport* report) {
  ImportReport local;
  ImportReport* rep = import::BeginImport(options, "cucudasluv", report, &local);
  const Run run = ResolveRun(src_dir, options.run);

  Recording rec;
  import::Earliest earliest;
  for (const AnchorFile& file : FindAnchorFiles(run.dir)) {
    Anchor anchor;
    std::vector<UwbRange> ranges = ReadAnchorFile(run.dir, file, options, rep, &earliest, &anchor);
    rec.anchors.push_back(anchor);
    rec.uwb.insert(rec.uwb.end(), ranges.begin(), ranges.end());
  }
  std::stable_sort(rec.uwb.begin(), rec.uwb.end(), [](const UwbRange& a, const UwbRange& b) {
    return std::tie(a.t_ns, a.anchor) < std::tie(b.t_ns, b.anchor);
  });
  rec.gt = ReadTrajectory(run.dir, options, rep, &earliest);

  const std::string above = FormatFixed(options.cucudasluv_tag_above_gt_m, 2);
  rec.meta.source = "cucudasluv/" + run.label + " (gt z = trajectory z + " + above +
                    " m: tag above the GT point)";
  rec.meta.prf_mhz = 64.0;
  rec.meta.tag_height_m = options.cucudasluv_tag_above_gt_m;
  import::FinishRecording({kAgent}, earliest.t_ns(), &rec, rep);
  rep->notes = {
      "UWB t = field.stamp [ns]; trajectory.csv, LS.csv and ESKF.csv are on the same (ROS) "
      "clock; t = 0 at the earliest UWB or GT row",
      "gt z = trajectory z + " + above + " m (tag above the GT point, authors' evaluation); " +
          "GT rows with |z| >= " + FormatFixed(options.cucudasluv_max_abs_gt_z_m, 2) +
          " m dropped; tag_height_m = " + above + " m (GT z varies by +-0.3 m)",
      "rx_power = rssi, fp_power = rssi_fp [dBm] (DWM1001)",
      "outdoor; anchors within ~5.2 m x 1.7 m while the tag goes up to ~50 m away",
  };
  return rec;
}

Trajectories ImportCucudasluvBaselines(const std::string& src_dir,
                                       const std::string& run,
                                       ImportReport* report) {
  ImportOptions options;
  options.run = run;
  ImportReport recording_report;
  ImportCucudasluv(src_dir, options, &recording_report);  // for t = 0 (filter-independent)
  ImportReport local;
  ImportReport* rep = report ? report : &local;
  *rep = ImportReport{};
  rep->kind = "cucudasluv-baselines";
  rep->source = recording_report.source;
  rep->origin_ns = recording_report.origin_ns;
  const Run resolved = ResolveRun(src_dir, run);
  Trajectories out;
  for (const std::string name : {"LS", "ESKF"}) {
    out[name] = ReadEstimate(resolved.dir, name + ".csv", rep->origin_ns, rep);
  }
  rep->notes = {
      "the authors' estimates, t = 0 as in the recording of this run; agent 'tag'; "
      "orientation identity; ESKF z is 0 in some runs (compare in x-y)",
  };
  return out;
}

}  // namespace rovar::io
