// Shared parts of the dataset importers: exact parsers, the text table, bookkeeping,
// final assembly, options, report and the registry (include/rovar/io/importers.hpp).

#include "io/import_common.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <type_traits>

#include "io/csv.hpp"

namespace rovar::io {
namespace import {

namespace fs = std::filesystem;

const char* const kReasonDuplicate = "exact duplicate of an earlier row";
const char* const kReasonRepeatedKey = "repeated time (and anchor) with other values, first kept";
const char* const kReasonNonPositive = "range <= 0 (no measurement)";
const char* const kReasonTooLong = "range > max_range_m";

std::optional<int> NumberedName(std::string_view name,
                                std::string_view prefix,
                                std::string_view suffix,
                                int min_digits,
                                int max_digits,
                                bool no_leading_zero) {
  CHECK(min_digits >= 1 && max_digits >= min_digits && max_digits <= 9);
  if (name.size() < prefix.size() + suffix.size()) return std::nullopt;
  if (name.substr(0, prefix.size()) != prefix) return std::nullopt;
  if (name.substr(name.size() - suffix.size()) != suffix) return std::nullopt;
  const std::string_view digits =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  const int n = static_cast<int>(digits.size());
  if (n < min_digits || n > max_digits) return std::nullopt;
  if (no_leading_zero && digits.front() == '0') return std::nullopt;
  int value = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return std::nullopt;
    value = 10 * value + (c - '0');
  }
  return value;
}

// ---- bookkeeping --------------------------------------------------------------------

double MedianAbsoluteDeviation(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), middle, values.end());
  const double median = *middle;
  for (double& v : values) v = std::abs(v - median);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

bool AcceptRange(double range_m, const ImportOptions& options, FileLog* log) {
  if (!(range_m > 0.0)) {
    log->Skip(kReasonNonPositive);
    return false;
  }
  if (range_m > options.max_range_m) {
    log->Skip(kReasonTooLong);
    return false;
  }
  return true;
}

namespace {

// Mean over agents of count / divisor / span, rounded to 0.01.
template <typename T>
double MeanRate(const std::vector<T>& items, bool per_anchor) {
  struct Acc {
    int64_t first = 0, last = 0;
    int count = 0;
    std::set<std::string> anchors;
  };
  std::map<std::string, Acc> by_agent;
  for (const T& item : items) {
    Acc& acc = by_agent[item.agent];
    if (acc.count == 0 || item.t_ns < acc.first) acc.first = item.t_ns;
    if (acc.count == 0 || item.t_ns > acc.last) acc.last = item.t_ns;
    ++acc.count;
    if constexpr (std::is_same_v<T, UwbRange>) {
      if (per_anchor) acc.anchors.insert(item.anchor);
    }
  }
  double sum = 0.0;
  int n = 0;
  for (const auto& [agent, acc] : by_agent) {
    if (acc.last <= acc.first) continue;
    const double divisor = per_anchor ? std::max<double>(1.0, acc.anchors.size()) : 1.0;
    sum += acc.count / divisor / NsToSeconds(acc.last - acc.first);
    ++n;
  }
  return n ? std::round(sum / n * 100.0) / 100.0 : 0.0;
}

}  // namespace

ImportReport* BeginImport(const ImportOptions& options,
                          const std::string& kind,
                          ImportReport* report,
                          ImportReport* local) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError("ImportOptions: " + error);
  ImportReport* rep = report ? report : local;
  *rep = ImportReport{};
  rep->kind = kind;
  return rep;
}

void FinishRecording(const std::vector<std::string>& agents,
                     int64_t origin_ns,
                     Recording* recording,
                     ImportReport* report) {
  for (UwbRange& r : recording->uwb) {
    CHECK_GE(r.t_ns, origin_ns) << "UWB time before the origin";
    r.t_ns -= origin_ns;
  }
  for (GtSample& s : recording->gt) {
    CHECK_GE(s.t_ns, origin_ns) << "GT time before the origin";
    s.t_ns -= origin_ns;
  }
  for (VoSample& s : recording->vo) {
    CHECK_GE(s.t_ns, origin_ns) << "VO time before the origin";
    s.t_ns -= origin_ns;
  }
  for (ImuSample& s : recording->imu) {
    CHECK_GE(s.t_ns, origin_ns) << "IMU time before the origin";
    s.t_ns -= origin_ns;
  }
  recording->meta.agents = agents;
  recording->meta.uwb_rate_hz = MeanRate(recording->uwb, true);
  recording->meta.gt_rate_hz = MeanRate(recording->gt, false);
  if (!recording->vo.empty()) recording->meta.vo_rate_hz = MeanRate(recording->vo, false);
  report->origin_ns = origin_ns;
  report->source = recording->meta.source;
}

std::string JoinPath(const std::string& dir, const std::string& name) {
  return (fs::path(dir) / name).string();
}

std::string JoinList(const std::vector<std::string>& items) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out;
}

std::string PathTail(const std::string& dir, int n) {
  fs::path path = fs::absolute(dir).lexically_normal();
  if (path.filename().empty()) path = path.parent_path();  // trailing separator
  std::vector<std::string> parts;
  for (; n > 0 && path.has_filename(); --n, path = path.parent_path()) {
    parts.insert(parts.begin(), path.filename().string());
  }
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? "/" : "") + parts[i];
  return out;
}

void RequireFile(const std::string& path, const std::string& what) {
  if (!fs::is_regular_file(path)) throw DataError(path, 0, 0, "", "missing file: " + what);
}

void RequireDir(const std::string& path, const std::string& what) {
  if (!fs::is_directory(path)) throw DataError(path, 0, 0, "", "not a folder: " + what);
}

}  // namespace import

// ---- options, report, registry --------------------------------------------------------

bool ImportOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(std::isfinite(max_range_m) && max_range_m > 0.0)) return fail("max_range_m must be > 0");
  if (!(std::isfinite(lias_uwb_clock_offset_s) && std::abs(lias_uwb_clock_offset_s) <= 10.0)) {
    return fail("lias_uwb_clock_offset_s must be finite, within +-10 s");
  }
  if (lias_orientation != "yaw" && lias_orientation != "readme_wxyz" &&
      lias_orientation != "none") {
    return fail("lias_orientation must be one of yaw, readme_wxyz, none (got '" + lias_orientation +
                "')");
  }
  if (!(std::isfinite(cucudasluv_tag_above_gt_m) && cucudasluv_tag_above_gt_m >= 0.0 &&
        cucudasluv_tag_above_gt_m <= 10.0)) {
    return fail("cucudasluv_tag_above_gt_m must be within [0, 10] m");
  }
  if (!(std::isfinite(cucudasluv_max_abs_gt_z_m) && cucudasluv_max_abs_gt_z_m > 0.0)) {
    return fail("cucudasluv_max_abs_gt_z_m must be > 0");
  }
  if (ntuviral_antenna != "200.0" && ntuviral_antenna != "200.1" && ntuviral_antenna != "201.0" &&
      ntuviral_antenna != "201.1") {
    return fail("ntuviral_antenna must be one of 200.0, 200.1, 201.0, 201.1 (got '" +
                ntuviral_antenna + "')");
  }
  if (ntuviral_ranges != "slant" && ntuviral_ranges != "reduced") {
    return fail("ntuviral_ranges must be slant or reduced (got '" + ntuviral_ranges + "')");
  }
  return true;
}

int ImportReport::TotalSkipped() const {
  int total = 0;
  for (const auto& [name, file] : files) {
    for (const auto& [reason, count] : file.skipped) total += count;
  }
  return total;
}

int ImportReport::TotalKept() const {
  int total = 0;
  for (const auto& [name, file] : files) total += file.kept;
  return total;
}

std::string FormatImportReport(const ImportReport& report) {
  std::string out = "import " + report.kind + ": " + report.source + ", t = 0 at source time " +
                    FormatSecondsNs(report.origin_ns) + " s\n";
  for (const auto& [name, file] : report.files) {
    int skipped = 0;
    for (const auto& [reason, count] : file.skipped) skipped += count;
    out += "  " + name + ": " + std::to_string(file.rows_read) + " rows read, " +
           std::to_string(file.kept) + " kept, " + std::to_string(skipped) + " skipped";
    bool first = true;
    for (const auto& [reason, count] : file.skipped) {
      out += std::string(first ? " (" : "; ") + reason + ": " + std::to_string(count);
      first = false;
    }
    out += first ? "" : ")";
    for (const auto& [reason, count] : file.adjusted) {
      out += "; adjusted " + std::to_string(count) + " (" + reason + ")";
    }
    out += "\n";
  }
  for (const std::string& note : report.notes) out += "  note: " + note + "\n";
  return out;
}

std::vector<std::string> ImportKinds() {
  return {"rcv", "lias", "cucudasluv", "librsf", "ntuviral", "isas"};
}

std::string DefaultImportFolder(const std::string& kind) {
  if (kind == "rcv") return "cjhhalla+RCV_uwb_dataset";
  if (kind == "lias")
    return "LIAS-CUHKSZ+Efficient-Pose-Estimation-via-UWB-measurements/Planar_Dataset/Dynamic";
  if (kind == "cucudasluv") return "cucudasluv+UWB-dataset/Dynamic_measurements";
  if (kind == "librsf") return "TUC-ProAut+libRSF/datasets/Indoor_UWB";
  if (kind == "ntuviral") return "ntdathp+slam-uwb-calibration";
  if (kind == "isas") return "KIT-ISAS+SFUISE/dataset/csv";
  return "";
}

Recording ImportDataset(const std::string& kind,
                        const std::string& src_dir,
                        const ImportOptions& options,
                        ImportReport* report,
                        Trajectories* baselines) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError("ImportOptions: " + error);
  const std::string folder = DefaultImportFolder(kind);
  const std::string dir =
      !folder.empty() && std::filesystem::is_directory(import::JoinPath(src_dir, folder))
          ? import::JoinPath(src_dir, folder)
          : src_dir;
  if (kind == "rcv") return ImportRcv(dir, options, report);
  if (kind == "lias") return ImportLias(dir, options, report);
  if (baselines != nullptr) baselines->clear();
  if (kind == "cucudasluv") {
    Recording recording = ImportCucudasluv(dir, options, report);
    if (baselines != nullptr) *baselines = ImportCucudasluvBaselines(dir, options.run);
    return recording;
  }
  if (kind == "isas") return ImportIsas(dir, options, report, baselines);
  if (kind == "librsf") return ImportLibrsf(dir, options, report);
  if (kind == "ntuviral") return ImportNtuviral(dir, options, report);
  throw DataError("unknown dataset kind '" + kind + "' (known: " + import::JoinList(ImportKinds()) +
                  ")");
}

}  // namespace rovar::io
