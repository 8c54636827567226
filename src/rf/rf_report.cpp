#include "rovar/rf/rf_report.hpp"

// The report's options and the real-data table (table 1). The simulator tables are in
// rf_report_sim.cpp, the text and CSV forms in rf_report_format.cpp.
//
// Real data, for every sequence / run:
// - rf = baselines::RfOnly (epochs of 0.1 s, constant-velocity propagation, selection,
//   multilateration with the default options), ATE by eval::ComputeAte (planar, no
//   alignment, 0.1 s association), errors of every agent pooled.
// - Range bias: residual = range - |p_tag(t_range) - p_anchor| with the GT tag position
//   interpolated at the range time (3-D when the GT has z). "oracle-bias" subtracts the
//   median residual of the sequence itself (fitted on its own test data: a calibration
//   ceiling); "loso-bias" the median residual pooled over the dataset's OTHER sequences
//   (leave one sequence out: an honest correction).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>

#include "rovar/baselines/rf_only.hpp"
#include "rovar/error.hpp"
#include "rovar/io/importers.hpp"

namespace rovar::rf {
namespace {

namespace fs = std::filesystem;

constexpr char kRcvDir[] = "cjhhalla+RCV_uwb_dataset";
constexpr char kLiasDir[] =
    "LIAS-CUHKSZ+Efficient-Pose-Estimation-via-UWB-measurements/Planar_Dataset/Dynamic";
constexpr char kCucudasluvDir[] = "cucudasluv+UWB-dataset/Dynamic_measurements";
constexpr double kGtMaxGapS = 0.1;
// LIAS ranges come at ~100 Hz per tag; the report keeps every 20th row (~5 Hz, ~2000
// epochs per run over the 3 tags) so that the oracle (C(8, 4) = 70 fixes per epoch)
// stays within the time budget.
constexpr int kLiasDecimation = 20;

void Say(const RfReportProgress& progress, const std::string& line) {
  if (progress) progress(line);
}

double MedianOf(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  return eval::ComputeStats(std::move(v)).median;
}

RfReportRow ErrorRow(const std::string& table,
                     const std::string& case_name,
                     const std::string& method,
                     std::vector<double> errors,
                     const std::string& note) {
  RfReportRow row;
  row.table = table;
  row.case_name = case_name;
  row.method = method;
  row.n = static_cast<int>(errors.size());
  if (!errors.empty()) {
    const eval::ErrorStats stats = eval::ComputeStats(std::move(errors));
    row.median_m = stats.median;
    row.p90_m = stats.p90;
  }
  row.note = note;
  return row;
}

RfReportRow NoteRow(const std::string& table, const std::string& note) {
  RfReportRow row;
  row.table = table;
  row.case_name = "-";
  row.method = "-";
  row.note = note;
  return row;
}

// range - |p_tag(t) - p_anchor| for every range with GT within kGtMaxGapS; the tag z from
// GT when it has z, else meta.tag_height_m, else the range is skipped.
std::vector<double> RangeResiduals(const Recording& recording) {
  std::map<std::string, std::vector<GtSample>> gt;
  for (const std::string& agent : recording.Agents()) gt[agent] = eval::GtOfAgent(recording, agent);
  std::vector<double> residuals;
  residuals.reserve(recording.uwb.size());
  for (const UwbRange& r : recording.uwb) {
    const Anchor* anchor = recording.FindAnchor(r.anchor);
    if (anchor == nullptr) continue;
    Eigen::Vector2d p_xy;
    std::optional<double> z;
    if (!eval::InterpolateGt(gt[r.agent], r.t_ns, kGtMaxGapS, &p_xy, &z)) continue;
    if (!z) z = recording.meta.tag_height_m;
    if (!z) continue;
    const Eigen::Vector3d p(p_xy.x(), p_xy.y(), *z);
    residuals.push_back(r.range_m - (p - anchor->p_w_anchor).norm());
  }
  return residuals;
}

// The median residual pooled over every sequence but `skip`.
double LeaveOneOutBias(const std::vector<std::vector<double>>& residuals, size_t skip) {
  std::vector<double> pooled;
  for (size_t i = 0; i < residuals.size(); ++i) {
    if (i != skip) pooled.insert(pooled.end(), residuals[i].begin(), residuals[i].end());
  }
  return MedianOf(std::move(pooled));
}

std::string FailureSummary(const baselines::RfOnlyReport& report) {
  std::ostringstream out;
  out << report.fixes << "/" << report.epochs << " epochs fixed";
  for (const auto& [status, count] : report.failed) out << ", " << status << " " << count;
  return out.str();
}

AnchorSelectionFn SelectNearestK(int k) {
  return [k](const std::vector<AnchorReading>& readings) {
    std::vector<int> idx(readings.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::stable_sort(idx.begin(), idx.end(), [&readings](int a, int b) {
      return readings[a].range.range_m < readings[b].range.range_m;
    });
    if (static_cast<int>(idx.size()) > k) idx.resize(k);
    return idx;
  };
}

// The three bias variants of a sequence: raw, oracle, leave-one-out (NaN: not available).
struct BiasVariant {
  const char* suffix;
  double bias_m;
  const char* note;
};
std::vector<BiasVariant> BiasVariants(double oracle_bias_m, double loso_bias_m) {
  std::vector<BiasVariant> variants = {
      {"raw", 0.0, ""}, {"oracle-bias", oracle_bias_m, "bias fitted on this sequence"}};
  if (std::isfinite(loso_bias_m)) {
    variants.push_back({"loso-bias", loso_bias_m, "bias from the other sequences"});
  }
  return variants;
}

baselines::RfOnlyOptions ReportRfOptions() { return baselines::RfOnlyOptions{}; }

// ---- RCV ------------------------------------------------------------------------------

void AddRcvRows(const RfReportOptions& options,
                std::vector<RfReportRow>* rows,
                std::vector<std::string>* notes,
                const RfReportProgress& progress) {
  const char* table = kRfTableRcv;
  const fs::path dir = fs::path(options.data_dir) / kRcvDir;
  if (!fs::is_directory(dir)) {
    rows->push_back(NoteRow(table, "dataset missing: " + dir.string()));
    return;
  }
  const std::vector<int> sequences =
      options.quick ? std::vector<int>{1, 3} : std::vector<int>{1, 2, 3, 4, 5, 6};
  std::vector<std::string> names;
  std::vector<Recording> recordings;
  std::vector<std::vector<double>> residuals;
  for (int s : sequences) {
    const std::string name = "sequence" + std::to_string(s);
    if (!fs::is_directory(dir / name)) {
      rows->push_back(NoteRow(table, name + " missing under " + dir.string()));
      continue;
    }
    io::ImportOptions import;
    import.run = name;
    Say(progress, "rf-report: import rcv " + name);
    try {
      recordings.push_back(io::ImportDataset("rcv", dir.string(), import));
    } catch (const DataError& e) {
      rows->push_back(NoteRow(table, name + " not imported: " + e.what()));
      continue;
    }
    residuals.push_back(RangeResiduals(recordings.back()));
    names.push_back(name);
  }
  for (size_t i = 0; i < recordings.size(); ++i) {
    const Recording& rec = recordings[i];
    const eval::ErrorStats residual_stats = eval::ComputeStats(residuals[i]);
    RfReportRow bias_row = ErrorRow(table, names[i], "range - |gt - anchor|", residuals[i],
                                    "median = the oracle bias of this sequence");
    bias_row.bias_m = residual_stats.median;
    rows->push_back(bias_row);
    const double loso = recordings.size() > 1 ? LeaveOneOutBias(residuals, i)
                                              : std::numeric_limits<double>::quiet_NaN();

    // 3-D fix: z bounded to the GT z range +- 0.5 m, estimated even for coplanar anchors
    // (the mirror solution has the same planar position).
    double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
    Eigen::Vector2d xy_lo(z_lo, z_lo), xy_hi(z_hi, z_hi);
    for (const GtSample& g : rec.gt) {
      if (g.z) {
        z_lo = std::min(z_lo, *g.z);
        z_hi = std::max(z_hi, *g.z);
      }
      xy_lo = xy_lo.cwiseMin(Eigen::Vector2d(g.x, g.y));
      xy_hi = xy_hi.cwiseMax(Eigen::Vector2d(g.x, g.y));
    }
    baselines::RfOnlyOptions rf = ReportRfOptions();
    rf.multilateration.tag_height_m.reset();
    if (std::isfinite(z_lo)) {
      rf.multilateration.z_min_m = z_lo - 0.5;
      rf.multilateration.z_max_m = z_hi + 0.5;
    }
    rf.multilateration.min_anchor_z_spread_m = 0.0;
    bool all_degenerate = false;
    for (const BiasVariant& v : BiasVariants(residual_stats.median, loso)) {
      Say(progress, "rf-report: rcv " + names[i] + " rf all " + v.suffix);
      rf.range_bias_m = v.bias_m;
      baselines::RfOnlyReport report;
      const Trajectories est = baselines::RfOnly(rec, rf, &report);
      RfReportRow row = ErrorRow(table, names[i], std::string("rf all-4 ") + v.suffix,
                                 eval::PooledAteErrors(est, rec), FailureSummary(report));
      if (*v.note) row.note = std::string(v.note) + "; " + row.note;
      row.bias_m = v.bias_m;
      rows->push_back(row);
      all_degenerate = report.fixes == 0 && report.failed.count("degenerate_geometry") > 0;
    }
    if (all_degenerate) {
      // Anchors on one wall: accept the near-collinear geometry and let floor bounds (the
      // GT flight area + 1 m) pick the side of the wall.
      baselines::RfOnlyOptions wall = rf;
      wall.multilateration.min_geometry_ratio = 0.005;
      wall.multilateration.xy_min = xy_lo - Eigen::Vector2d(1.0, 1.0);
      wall.multilateration.xy_max = xy_hi + Eigen::Vector2d(1.0, 1.0);
      for (const BiasVariant& v : BiasVariants(residual_stats.median, loso)) {
        if (std::string(v.suffix) == "oracle-bias") continue;
        wall.range_bias_m = v.bias_m;
        baselines::RfOnlyReport report;
        const Trajectories est = baselines::RfOnly(rec, wall, &report);
        RfReportRow row =
            ErrorRow(table, names[i], std::string("rf all-4 one-wall ") + v.suffix,
                     eval::PooledAteErrors(est, rec),
                     "geometry ratio 0.005, xy bounds = GT area + 1 m; " + FailureSummary(report));
        row.bias_m = v.bias_m;
        rows->push_back(row);
      }
    }
  }
  if (notes) {
    notes->push_back(
        "RCV: 3-D fix (tag height unknown), z bounded to the sequence's GT z range +- 0.5 m "
        "and estimated even with coplanar anchors (min_anchor_z_spread_m = 0); sequences 2 "
        "and 5 have all 4 anchors on one wall (degenerate by the default geometry check), "
        "their 'one-wall' rows relax it and bound x-y to the GT flight area + 1 m.");
  }
}

// ---- LIAS -----------------------------------------------------------------------------

// The recording with only the UWB rows at every `every`-th distinct time.
Recording Decimated(const Recording& recording, int every) {
  Recording out = recording;
  out.uwb.clear();
  int64_t last_t = 0;
  int index = -1;
  for (const UwbRange& r : recording.uwb) {  // sorted by (t, agent, anchor)
    if (index < 0 || r.t_ns != last_t) {
      ++index;
      last_t = r.t_ns;
    }
    if (index % every == 0) out.uwb.push_back(r);
  }
  return out;
}

// One agent's part of a recording (its ranges and GT; anchors and meta kept).
Recording AgentOnly(const Recording& recording, const std::string& agent) {
  Recording out;
  out.anchors = recording.anchors;
  out.meta = recording.meta;
  out.meta.agents = {agent};
  for (const UwbRange& r : recording.uwb) {
    if (r.agent == agent) out.uwb.push_back(r);
  }
  for (const GtSample& g : recording.gt) {
    if (g.agent == agent) out.gt.push_back(g);
  }
  return out;
}

void AddLiasRows(const RfReportOptions& options,
                 std::vector<RfReportRow>* rows,
                 std::vector<std::string>* notes,
                 const RfReportProgress& progress) {
  const char* table = kRfTableLias;
  const fs::path dir = fs::path(options.data_dir) / kLiasDir;
  if (!fs::is_directory(dir)) {
    rows->push_back(NoteRow(table, "dataset missing: " + dir.string()));
    return;
  }
  const std::vector<std::string> runs =
      options.quick ? std::vector<std::string>{"fast"} : std::vector<std::string>{"fast", "mid"};
  std::vector<std::string> names;
  std::vector<Recording> recordings;
  std::vector<std::vector<double>> residuals;
  for (const std::string& run : runs) {
    io::ImportOptions import;
    import.run = run;
    Say(progress, "rf-report: import lias " + run);
    try {
      Recording full = io::ImportDataset("lias", dir.string(), import);
      residuals.push_back(RangeResiduals(full));
      recordings.push_back(Decimated(full, kLiasDecimation));
      names.push_back(run);
    } catch (const DataError& e) {
      rows->push_back(NoteRow(table, "run " + run + " not imported: " + e.what()));
    }
  }
  const int oracle_every = options.quick ? 4 : 1;  // quick: a quarter of the epochs
  for (size_t i = 0; i < recordings.size(); ++i) {
    const eval::ErrorStats residual_stats = eval::ComputeStats(residuals[i]);
    RfReportRow bias_row = ErrorRow(table, names[i], "range - |gt - anchor|", residuals[i],
                                    "all 24 links, full rate; median = the oracle bias");
    bias_row.bias_m = residual_stats.median;
    rows->push_back(bias_row);
    const double loso = recordings.size() > 1 ? LeaveOneOutBias(residuals, i)
                                              : std::numeric_limits<double>::quiet_NaN();
    // 2-D fix per tag at its mean GT z (the anchors are coplanar at ~1.04 m).
    std::vector<Recording> agents;
    std::vector<double> heights;
    for (const std::string& agent : recordings[i].Agents()) {
      agents.push_back(AgentOnly(recordings[i], agent));
      double sum = 0.0;
      int count = 0;
      for (const GtSample& g : agents.back().gt) {
        if (g.z) {
          sum += *g.z;
          ++count;
        }
      }
      heights.push_back(count > 0 ? sum / count : recordings[i].meta.tag_height_m.value_or(1.0));
    }
    const Recording oracle_subset = Decimated(recordings[i], oracle_every);
    struct Method {
      std::string name;
      int nearest_k;
      int oracle_k;
    };
    const std::vector<Method> methods = {{"rf all-8", 0, 0},         {"rf nearest-3", 3, 0},
                                         {"rf nearest-4", 4, 0},     {"rf nearest-5", 5, 0},
                                         {"rf oracle best-3", 0, 3}, {"rf oracle best-4", 0, 4},
                                         {"rf oracle best-5", 0, 5}};
    for (const Method& m : methods) {
      for (const BiasVariant& v : BiasVariants(residual_stats.median, loso)) {
        Say(progress, "rf-report: lias " + names[i] + " " + m.name + " " + v.suffix);
        std::vector<double> errors;
        baselines::RfOnlyReport total;
        for (size_t a = 0; a < agents.size(); ++a) {
          const Recording agent_rec = m.oracle_k > 0 && oracle_every > 1
                                          ? AgentOnly(oracle_subset, agents[a].meta.agents.front())
                                          : agents[a];
          baselines::RfOnlyOptions rf = ReportRfOptions();
          rf.multilateration.tag_height_m = heights[a];
          rf.range_bias_m = v.bias_m;
          rf.oracle_k = m.oracle_k;
          if (m.nearest_k > 0) rf.select = SelectNearestK(m.nearest_k);
          baselines::RfOnlyReport report;
          const Trajectories est = baselines::RfOnly(agent_rec, rf, &report);
          const std::vector<double> e = eval::PooledAteErrors(est, agent_rec);
          errors.insert(errors.end(), e.begin(), e.end());
          total.epochs += report.epochs;
          total.fixes += report.fixes;
          for (const auto& [status, count] : report.failed) total.failed[status] += count;
        }
        RfReportRow row = ErrorRow(table, names[i], m.name + " " + v.suffix, std::move(errors),
                                   FailureSummary(total));
        if (*v.note) row.note = std::string(v.note) + "; " + row.note;
        row.bias_m = v.bias_m;
        rows->push_back(row);
      }
    }
  }
  if (notes) {
    notes->push_back(
        "LIAS: 3 tags = 3 agents, errors pooled; 2-D fix at each tag's mean GT z; UWB rows "
        "decimated to every " +
        std::to_string(kLiasDecimation) +
        "th (~5 Hz); nearest-K = the K shortest ranges (no power in this set), oracle "
        "best-K = the K-subset closest to GT (rf::SelectBestKByGt: a ceiling, not a method).");
  }
}

// ---- cucudasluv ---------------------------------------------------------------------

void AddCucudasluvRows(const RfReportOptions& options,
                       std::vector<RfReportRow>* rows,
                       std::vector<std::string>* notes,
                       const RfReportProgress& progress) {
  const char* table = kRfTableCucudasluv;
  const fs::path dir = fs::path(options.data_dir) / kCucudasluvDir;
  if (!fs::is_directory(dir)) {
    rows->push_back(NoteRow(table, "dataset missing: " + dir.string()));
    return;
  }
  const std::vector<std::string> runs =
      options.quick
          ? std::vector<std::string>{"LOS/Trajectory_A/Case_1", "NLOS/Trajectory_A/Case_1"}
          : std::vector<std::string>{"LOS/Trajectory_A/Case_1",  "LOS/Trajectory_A/Case_2",
                                     "LOS/Trajectory_B/Case_3",  "LOS/Trajectory_B/Case_4",
                                     "NLOS/Trajectory_A/Case_1", "NLOS/Trajectory_A/Case_2",
                                     "NLOS/Trajectory_B/Case_3", "NLOS/Trajectory_B/Case_4"};
  std::vector<std::string> names;
  std::vector<Recording> recordings;
  std::vector<Trajectories> baselines_by_run;
  std::vector<std::vector<double>> residuals;
  for (const std::string& run : runs) {
    io::ImportOptions import;
    import.run = run;
    Say(progress, "rf-report: import cucudasluv " + run);
    try {
      Recording rec = io::ImportDataset("cucudasluv", dir.string(), import);
      Trajectories authors;
      try {
        authors = io::ImportCucudasluvBaselines(dir.string(), run);
      } catch (const DataError& e) {
        rows->push_back(NoteRow(table, run + ": authors' estimates not imported: " + e.what()));
      }
      residuals.push_back(RangeResiduals(rec));
      recordings.push_back(std::move(rec));
      baselines_by_run.push_back(std::move(authors));
      names.push_back(run);
    } catch (const DataError& e) {
      rows->push_back(NoteRow(table, run + " not imported: " + e.what()));
    }
  }
  for (size_t i = 0; i < recordings.size(); ++i) {
    const Recording& rec = recordings[i];
    const eval::ErrorStats residual_stats = eval::ComputeStats(residuals[i]);
    RfReportRow bias_row = ErrorRow(table, names[i], "range - |gt - anchor|", residuals[i],
                                    "tag 1 m above GT; median = the oracle bias");
    bias_row.bias_m = residual_stats.median;
    rows->push_back(bias_row);
    const double loso = recordings.size() > 1 ? LeaveOneOutBias(residuals, i)
                                              : std::numeric_limits<double>::quiet_NaN();
    std::vector<int64_t> rf_times_ns;  // of the raw rf fixes
    for (const BiasVariant& v : BiasVariants(residual_stats.median, loso)) {
      Say(progress, "rf-report: cucudasluv " + names[i] + " rf " + v.suffix);
      baselines::RfOnlyOptions rf = ReportRfOptions();
      rf.range_bias_m = v.bias_m;
      baselines::RfOnlyReport report;
      const Trajectories est = baselines::RfOnly(rec, rf, &report);
      if (rf_times_ns.empty()) {
        for (const auto& [agent, trajectory] : est) {
          for (const TrajectoryPoint& p : trajectory.points) rf_times_ns.push_back(p.t_ns);
        }
        std::sort(rf_times_ns.begin(), rf_times_ns.end());
      }
      RfReportRow row = ErrorRow(table, names[i], std::string("rf all-4 ") + v.suffix,
                                 eval::PooledAteErrors(est, rec), FailureSummary(report));
      if (*v.note) row.note = std::string(v.note) + "; " + row.note;
      row.bias_m = v.bias_m;
      rows->push_back(row);
    }
    for (const auto& [name, trajectory] : baselines_by_run[i]) {
      const eval::AteResult ate =
          eval::ComputeAte(trajectory, eval::GtOfAgent(rec, trajectory.agent));
      rows->push_back(ErrorRow(table, names[i], name + " (authors)", ate.errors,
                               name + ".csv of the run, same GT and metric"));
      // The same errors at the epochs where rf has a fix (within 0.1 s): equal footing.
      std::vector<double> at_rf;
      for (size_t k = 0; k < ate.errors.size(); ++k) {
        const auto it = std::lower_bound(rf_times_ns.begin(), rf_times_ns.end(), ate.times_ns[k]);
        int64_t gap = std::numeric_limits<int64_t>::max();
        if (it != rf_times_ns.end()) gap = *it - ate.times_ns[k];
        if (it != rf_times_ns.begin()) gap = std::min(gap, ate.times_ns[k] - *(it - 1));
        if (gap <= SecondsToNs(kGtMaxGapS)) at_rf.push_back(ate.errors[k]);
      }
      rows->push_back(ErrorRow(table, names[i], name + " (authors) @rf", std::move(at_rf),
                               "its poses within 0.1 s of a raw rf fix"));
    }
  }
  if (notes) {
    notes->push_back(
        "cucudasluv: 2-D fix at the tag height 1 m above the RTK GT point (meta); 4 anchors "
        "in a ~5 x 1.7 m box, the tag up to ~50 m away (poor far-field geometry); rf has "
        "fewer poses than LS / ESKF (epochs with < 3 ranges or degenerate geometry fail).");
  }
}

}  // namespace

bool RfReportOptions::IsValid(std::string* error) const {
  std::string why;
  if (data_dir.empty()) {
    why = "data_dir must not be empty";
  } else if (config_dir.empty()) {
    why = "config_dir must not be empty";
  }
  if (error) *error = why.empty() ? "" : "RfReportOptions: " + why;
  return why.empty();
}

std::vector<RfReportRow> RealDataRfRows(const RfReportOptions& options,
                                        std::vector<std::string>* notes,
                                        const RfReportProgress& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  std::vector<RfReportRow> rows;
  AddRcvRows(options, &rows, notes, progress);
  AddLiasRows(options, &rows, notes, progress);
  AddCucudasluvRows(options, &rows, notes, progress);
  if (notes) {
    notes->push_back(
        "real data: ATE = eval::ComputeAte (planar, no alignment, GT within 0.1 s); bias = "
        "median of range - |gt - anchor| (GT at the range time); oracle-bias is fitted on the "
        "sequence it corrects, loso-bias on the dataset's other sequences.");
  }
  return rows;
}

RfReport BuildRfReport(const RfReportOptions& options, const RfReportProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  RfReport report;
  report.rows = RealDataRfRows(options, &report.notes, progress);
  std::vector<RfReportRow> sim = SimulatorRfRows(options, &report.notes, progress);
  report.rows.insert(report.rows.end(), sim.begin(), sim.end());
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace rovar::rf
