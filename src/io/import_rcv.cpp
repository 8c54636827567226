// ImportRcv: cjhhalla/RCV_uwb_dataset sequenceN -> Recording (include/rovar/io/importers.hpp).
//
// Source files (NOTES.md of the dataset):
//   anchor.yaml    anchorK: [{position: {data: [x, y, z]}}, {orientation: {data: [4]}}]
//                  (mocap frame, m; the anchor orientation is checked, not used)
//   anchor_K.csv   Time,Address,Range,Rxpower,Position X..Z,Orientation X..W
//                  Time "YYYY-MM-DD HH:MM:SS.ffffff" local, no timezone; Address = 80 + K;
//                  Range [m, 0.01 m steps; negative and > 200 m values occur = ranging
//                  errors]; Rxpower [dBm]; the pose columns are the mocap pose near the
//                  range time (checked, not used: gt.csv is the GT)
//   gt.csv         Time,Position X..Z,Orientation X..W: Qualisys body pose, 56-96 Hz
// Output: agent "drone", anchors a1..a4 (anchorK -> "aK"), uwb rx_power = Rxpower,
// gt x,y,z = the mocap body origin (the tag offset from it is not documented: ranges
// read ~+0.2 m long against it). meta: source "rcv/sequenceN", prf 64, tag height unset
// (the drone flies in 3-D).

#include <yaml-cpp/yaml.h>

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

constexpr const char* kAgent = "drone";

DataError YamlError(const std::string& path,
                    const YAML::Node& node,
                    const std::string& key,
                    const std::string& message) {
  const YAML::Mark mark = node.Mark();
  return DataError(path, mark.line >= 0 ? mark.line + 1 : 0, mark.column >= 0 ? mark.column + 1 : 0,
                   key, message);
}

// node must be {NAME: {data: [N finite numbers]}}.
std::vector<double> ReadDataVector(const std::string& path,
                                   const YAML::Node& node,
                                   const std::string& anchor,
                                   const std::string& name,
                                   size_t n) {
  const std::string key = anchor + "." + name;
  if (!node.IsMap() || node.size() != 1 || !node[name]) {
    throw YamlError(path, node, key, "expected a map with the single key '" + name + "'");
  }
  const YAML::Node inner = node[name];
  if (!inner.IsMap() || inner.size() != 1 || !inner["data"] || !inner["data"].IsSequence() ||
      inner["data"].size() != n) {
    throw YamlError(path, inner, key, "expected {data: [" + std::to_string(n) + " numbers]}");
  }
  std::vector<double> values;
  for (const YAML::Node& item : inner["data"]) {
    double value = 0.0;
    std::string error;
    if (!item.IsScalar() || !ParseFiniteDouble(item.Scalar(), &value, &error)) {
      throw YamlError(path, item, key, "expected a finite number");
    }
    values.push_back(value);
  }
  return values;
}

// anchor.yaml -> {K -> position}, K from the key "anchorK".
std::map<int, Eigen::Vector3d> ReadAnchorYaml(const std::string& path) {
  std::string text;
  if (!ReadWholeFile(path, &text)) throw DataError(path, 0, 0, "", "missing file anchor.yaml");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw DataError(path, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                    e.mark.column >= 0 ? e.mark.column + 1 : 0, "", e.msg);
  }
  if (!root.IsMap() || root.size() == 0) {
    throw YamlError(path, root, "", "expected a map of anchorK entries");
  }
  std::map<int, Eigen::Vector3d> anchors;
  for (const auto& entry : root) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "";
    const std::optional<int> number = import::NumberedName(key, "anchor", "", 1, 2, true);
    if (!number) throw YamlError(path, entry.first, key, "expected a key anchorK (K = 1..99)");
    const int k = *number;
    const YAML::Node& list = entry.second;
    if (!list.IsSequence() || list.size() != 2) {
      throw YamlError(path, list, key, "expected [{position: ...}, {orientation: ...}]");
    }
    const std::vector<double> p = ReadDataVector(path, list[0], key, "position", 3);
    ReadDataVector(path, list[1], key, "orientation", 4);
    if (!anchors.emplace(k, Eigen::Vector3d(p[0], p[1], p[2])).second) {
      throw YamlError(path, entry.first, key, "duplicate anchor");
    }
  }
  return anchors;
}

// A parsed sample with its source line, for the exact-duplicate check.
template <typename T>
struct Parsed {
  T value;
  std::string text;
};

template <typename T>
std::vector<T> Values(std::vector<Parsed<T>>* parsed) {
  std::vector<T> out;
  out.reserve(parsed->size());
  for (Parsed<T>& p : *parsed) out.push_back(std::move(p.value));
  return out;
}

std::vector<UwbRange> ReadAnchorCsv(const std::string& path,
                                    const std::string& name,
                                    int k,
                                    const ImportOptions& options,
                                    ImportReport* report,
                                    import::Earliest* earliest) {
  Table table(path, name);
  table.ExpectHeader({"Time", "Address", "Range", "Rxpower", "Position X", "Position Y",
                      "Position Z", "Orientation X", "Orientation Y", "Orientation Z",
                      "Orientation W"});
  FileLog log(report, name);
  std::vector<Parsed<UwbRange>> rows;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(11);
    log.Read();
    UwbRange r;
    r.t_ns = row.DateTimeNs(0);
    earliest->See(r.t_ns);
    if (row.Integer(1) != 80 + k) {
      throw row.Error(1, "expected address " + std::to_string(80 + k) + " in " + name);
    }
    r.agent = kAgent;
    r.anchor = "a" + std::to_string(k);
    r.range_m = row.Double(2);
    r.rx_power_dbm = row.Double(3);
    for (int c = 4; c < 11; ++c) row.Double(c);  // validated, not used
    if (!import::AcceptRange(r.range_m, options, &log)) continue;
    rows.push_back({std::move(r), std::string(row.Text())});
  }
  import::SortAndDedupe(
      &rows, [](const Parsed<UwbRange>& p) { return p.value.t_ns;
},
      [](const Parsed<UwbRange>& a, const Parsed<UwbRange>& b) {
  return a.text == b.text; },
      &log);
log.SetKept(static_cast<int>(rows.size()));
return Values(&rows);
}  // namespace

std::vector<GtSample> ReadGtCsv(const std::string& path,
                                ImportReport* report,
                                import::Earliest* earliest) {
  Table table(path, "gt.csv");
  table.ExpectHeader({"Time", "Position X", "Position Y", "Position Z", "Orientation X",
                      "Orientation Y", "Orientation Z", "Orientation W"});
  FileLog log(report, "gt.csv");
  std::vector<Parsed<GtSample>> rows;
  Row row;
  while (table.Next(&row)) {
    row.CheckColumnCount(8);
    log.Read();
    GtSample s;
    s.t_ns = row.DateTimeNs(0);
    earliest->See(s.t_ns);
    s.agent = kAgent;
    s.x = row.Double(1);
    s.y = row.Double(2);
    s.z = row.Double(3);
    for (int c = 4; c < 8; ++c) row.Double(c);  // orientation: validated, not used
    rows.push_back({std::move(s), std::string(row.Text())});
  }
  import::SortAndDedupe(
      &rows, [](const Parsed<GtSample>& p) { return p.value.t_ns;
},
      [](const Parsed<GtSample>& a, const Parsed<GtSample>& b) {
  return a.text == b.text; },
      &log);
log.SetKept(static_cast<int>(rows.size()));
return Values(&rows);
}  // namespace rovar::io

}  // namespace

Recording ImportRcv(const std::string& src_dir,
                    const ImportOptions& options,
                    ImportReport* report) {
  ImportReport local;
  ImportReport* rep = import::BeginImport(options, "rcv", report, &local);

  const std::string dir = options.run.empty() ? src_dir : import::JoinPath(src_dir, options.run);
  import::RequireDir(dir, "an RCV sequence folder (anchor.yaml, anchor_K.csv, gt.csv)");
  const std::map<int, Eigen::Vector3d> positions =
      ReadAnchorYaml(import::JoinPath(dir, "anchor.yaml"));

  // Every anchor_K.csv needs a position and every anchor a file.
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string file = entry.path().filename().string();
    const std::optional<int> number = import::NumberedName(file, "anchor_", ".csv", 1, 9);
    if (number && !positions.count(*number)) {
      throw DataError(
          entry.path().string(), 0, 0, "",
          "no position for this anchor in anchor.yaml (anchor" + std::to_string(*number) + ")");
    }
  }

  Recording rec;
  import::Earliest earliest;
  for (const auto& [k, p] : positions) {
    Anchor anchor;
    anchor.id = "a" + std::to_string(k);
    anchor.p_w_anchor = p;
    rec.anchors.push_back(anchor);
    const std::string name = "anchor_" + std::to_string(k) + ".csv";
    std::vector<UwbRange> ranges =
        ReadAnchorCsv(import::JoinPath(dir, name), name, k, options, rep, &earliest);
    rec.uwb.insert(rec.uwb.end(), ranges.begin(), ranges.end());
  }
  rec.gt = ReadGtCsv(import::JoinPath(dir, "gt.csv"), rep, &earliest);
  if (rec.gt.empty()) throw DataError(import::JoinPath(dir, "gt.csv"), 0, 0, "", "no GT rows");
  std::stable_sort(rec.uwb.begin(), rec.uwb.end(), [](const UwbRange& a, const UwbRange& b) {
    return std::tie(a.t_ns, a.anchor) < std::tie(b.t_ns, b.anchor);
  });

  rec.meta.source = "rcv/" + import::PathTail(dir, 1);
  rec.meta.prf_mhz = 64.0;
  import::FinishRecording({kAgent}, earliest.t_ns(), &rec, rep);
  rep->notes = {
      "times: local date-time strings without timezone, read as naive wall-clock time; "
      "anchor_K.csv and gt.csv are taken to be on the same clock",
      "t = 0 at the earliest UWB or GT row",
      "anchors anchorK -> aK (mocap frame); GT = mocap body origin of the drone (tag offset "
      "undocumented); tag height unknown (3-D flight)",
      "rx_power = Rxpower [dBm]; no CIR power, preamble count or first-path power",
  };
  return rec;
}

}  // namespace rovar::io
