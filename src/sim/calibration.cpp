// Calibration of the UWB channel model (uwb_model.cpp) against real DW1000 data.
//
// Statistics (per source): LoS/NLoS counts; range error e = range - true distance, median,
// IQR, p10, p90 per class; rx - fp median and IQR per class; least-squares LoS path-loss
// fit rx = p0 - n 10 log10(d); the median NLoS excess loss over that fit; within-link
// (per static link) rx and range std; the rx formula checked against the reported power.
// The fit is in calibration_fit.cpp.

#include "rovar/sim/calibration.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <tuple>
#include <utility>

#include "io/csv.hpp"
#include "io/table.hpp"
#include "rovar/error.hpp"
#include "sim/calibration_stats.hpp"

namespace rovar::sim {
namespace {

namespace fs = std::filesystem;

using internal::Iqr;
using internal::Quantile;

constexpr int kMinLinkSamples = 5;  // for a within-link std

// External tables: io::Table, empty lines skipped; bad rows are counted by the callers.
io::Table OpenTable(const std::string& path) {
  io::TableOptions options;
  options.skip_empty_lines = true;
  io::Table table(path, path, options);
  table.ReadHeader();
  return table;
}

std::optional<double> ParseNumber(std::string_view text) {
  double value = 0.0;
  std::string error;
  if (!io::ParseFiniteDouble(io::Trim(text), &value, &error)) return std::nullopt;
  return value;
}

struct LineFit {
  double p0 = 0.0, n = 0.0, rms = 0.0, min_d = 0.0, max_d = 0.0;
  int count = 0;
};

// Least squares of rx against x = 10 log10(d): rx = p0 - n x.
LineFit FitPathLoss(const std::vector<double>& d_m, const std::vector<double>& rx) {
  LineFit fit;
  fit.count = static_cast<int>(d_m.size());
  if (d_m.size() < 2) return fit;
  double sx = 0, sy = 0;
  for (size_t i = 0; i < d_m.size(); ++i) {
    sx += 10.0 * std::log10(d_m[i]);
    sy += rx[i];
  }
  const double mx = sx / d_m.size(), my = sy / d_m.size();
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < d_m.size(); ++i) {
    const double x = 10.0 * std::log10(d_m[i]) - mx;
    sxx += x * x;
    sxy += x * (rx[i] - my);
  }
  if (sxx <= 0.0) return fit;
  fit.n = -sxy / sxx;
  fit.p0 = my + fit.n * mx;
  double ss = 0;
  for (size_t i = 0; i < d_m.size(); ++i) {
    const double r = rx[i] - (fit.p0 - fit.n * 10.0 * std::log10(d_m[i]));
    ss += r * r;
  }
  fit.rms = std::sqrt(ss / d_m.size());
  fit.min_d = *std::min_element(d_m.begin(), d_m.end());
  fit.max_d = *std::max_element(d_m.begin(), d_m.end());
  return fit;
}

// Running sums for a within-link standard deviation.
struct LinkAccumulator {
  int n = 0;
  double rx_sum = 0, rx_sq = 0, range_sum = 0, range_sq = 0;
  void Add(double rx, double range) {
    ++n;
    rx_sum += rx;
    rx_sq += rx * rx;
    range_sum += range;
    range_sq += range * range;
  }
};

double Std(double sum, double sq, int n) {
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sq / n - mean * mean));
}

// Per-sample data of one source, then the statistics computed from them.
struct Samples {
  std::vector<double> err[2], pd[2];    // [0] LoS, [1] NLoS
  std::vector<double> fit_d, fit_rx;    // LoS rows in the path-loss fit
  std::vector<double> nlos_d, nlos_rx;  // NLoS rows of the fit's file(s)
  std::vector<double> preamble;
  std::vector<double> formula_abs_residual_primary;
  double max_los_range_m = 0.0;
  std::map<std::tuple<int, int, double>, LinkAccumulator> links;  // (file, class, d)
};

void Summarise(const Samples& s, UwbLinkStats* out) {
  out->n_los = static_cast<int>(s.err[0].size());
  out->n_nlos = static_cast<int>(s.err[1].size());
  double* const medians[2] = {&out->los_err_median_m, &out->nlos_err_median_m};
  double* const iqrs[2] = {&out->los_err_iqr_m, &out->nlos_err_iqr_m};
  double* const p10s[2] = {&out->los_err_p10_m, &out->nlos_err_p10_m};
  double* const p90s[2] = {&out->los_err_p90_m, &out->nlos_err_p90_m};
  double* const pd_medians[2] = {&out->los_rx_minus_fp_median_db, &out->nlos_rx_minus_fp_median_db};
  double* const pd_iqrs[2] = {&out->los_rx_minus_fp_iqr_db, &out->nlos_rx_minus_fp_iqr_db};
  for (int c = 0; c < 2; ++c) {
    *medians[c] = Quantile(s.err[c], 0.5);
    *iqrs[c] = Iqr(s.err[c]);
    *p10s[c] = Quantile(s.err[c], 0.1);
    *p90s[c] = Quantile(s.err[c], 0.9);
    *pd_medians[c] = Quantile(s.pd[c], 0.5);
    *pd_iqrs[c] = Iqr(s.pd[c]);
  }
  const LineFit fit = FitPathLoss(s.fit_d, s.fit_rx);
  out->p0_dbm = fit.p0;
  out->path_loss_exponent = fit.n;
  out->path_loss_rms_db = fit.rms;
  out->path_loss_n = fit.count;
  out->path_loss_min_m = fit.min_d;
  out->path_loss_max_m = fit.max_d;
  if (fit.n > 0.0 && !s.nlos_d.empty()) {
    std::vector<double> excess(s.nlos_d.size());
    for (size_t i = 0; i < excess.size(); ++i) {
      excess[i] = fit.p0 - fit.n * 10.0 * std::log10(s.nlos_d[i]) - s.nlos_rx[i];
    }
    out->nlos_excess_loss_median_db = Quantile(excess, 0.5);
  }
  std::vector<double> rx_std, range_std;
  for (const auto& [key, acc] : s.links) {
    (void)key;
    if (acc.n < kMinLinkSamples) continue;
    rx_std.push_back(Std(acc.rx_sum, acc.rx_sq, acc.n));
    range_std.push_back(Std(acc.range_sum, acc.range_sq, acc.n));
  }
  out->rx_within_link_sigma_db = Quantile(rx_std, 0.5);
  out->range_within_link_sigma_m = Quantile(range_std, 0.5);
  out->preamble_count_median = Quantile(s.preamble, 0.5);
  out->preamble_count_iqr = Iqr(s.preamble);
  out->max_los_range_m = s.max_los_range_m;
}

// Accumulates formula - reported residuals for one RxFormulaCheck.
class FormulaChecker {
 public:
  FormulaChecker(std::string file, double prf_mhz) {
    check_.file = std::move(file);
    check_.prf_mhz = prf_mhz;
  }
  void Add(double cir, double preamble, double reported_rx_dbm) {
    if (!(cir > 0.0) || !(preamble > 0.0)) {
      ++check_.n_unusable;
      return;
    }
    const double formula = RxPowerDbm(cir, preamble, check_.prf_mhz);
    residual_.push_back(formula - reported_rx_dbm);
    abs_residual_.push_back(std::abs(formula - reported_rx_dbm));
  }
  RxFormulaCheck Finish() const {
    RxFormulaCheck check = check_;
    check.n = static_cast<int>(residual_.size());
    check.residual_median_db = Quantile(residual_, 0.5);
    check.abs_residual_median_db = Quantile(abs_residual_, 0.5);
    check.abs_residual_p90_db = Quantile(abs_residual_, 0.9);
    return check;
  }

 private:
  RxFormulaCheck check_;
  std::vector<double> residual_, abs_residual_;
};

// PRF from the first data row of the meta file that goes with a features file.
double PrfFromMeta(const std::string& meta_path) {
  io::Table meta = OpenTable(meta_path);
  const int column = meta.Column("prf");
  io::Row row;
  if (!meta.Next(&row)) throw DataError(meta_path, 2, 0, "prf", "no data row");
  const std::optional<double> prf = row.TryDouble(column);
  if (!prf || (*prf != 16.0 && *prf != 64.0)) throw row.Error(column, "expected 16 or 64");
  return *prf;
}

}  // namespace

UwbLinkStats JaronFontaineStats(const std::string& dataset_dir,
                                const std::vector<std::string>& files) {
  if (files.empty()) throw DataError(dataset_dir, 0, 0, "", "no features file given");
  UwbLinkStats stats;
  stats.source = "JaronFontaine";
  for (const std::string& f : files) stats.source += " " + f;
  Samples s;
  io::Row row;
  for (size_t file_index = 0; file_index < files.size(); ++file_index) {
    const std::string path = dataset_dir + "/" + files[file_index];
    std::string meta_name = files[file_index];
    if (meta_name.rfind("features_", 0) == 0) meta_name.replace(0, 9, "meta_");
    const double prf = PrfFromMeta(dataset_dir + "/" + meta_name);
    io::Table csv = OpenTable(path);
    const int c_rx = csv.Column("RX_power"), c_fp = csv.Column("FP_power");
    const int c_est = csv.Column("estimated_range"), c_gt = csv.Column("distance_GT");
    const int c_label = csv.Column("label"), c_cir = csv.Column("CIRpower");
    const int c_pacc = csv.Column("RXPACC");
    const bool primary = file_index == 0;
    FormulaChecker checker(files[file_index], prf);
    const int num_columns = static_cast<int>(csv.header().size());
    while (csv.Next(&row)) {
      std::optional<double> v[7];
      if (row.size() == num_columns) {
        const int cols[7] = {c_rx, c_fp, c_est, c_gt, c_label, c_cir, c_pacc};
        for (int i = 0; i < 7; ++i) v[i] = row.TryDouble(cols[i]);
      }
      const bool ok =
          std::all_of(std::begin(v), std::end(v), [](auto& x) { return x.has_value(); });
      if (!ok || (*v[4] != 0.0 && *v[4] != 1.0) || *v[3] <= 0.0) {
        ++stats.n_rows_skipped;
        continue;
      }
      const double rx = *v[0], fp = *v[1], d_m = *v[3] / 1000.0;
      const double err_m = (*v[2] - *v[3]) / 1000.0;
      const int cls = *v[4] == 1.0 ? 1 : 0;
      s.err[cls].push_back(err_m);
      s.pd[cls].push_back(rx - fp);
      s.preamble.push_back(*v[6]);
      s.links[{static_cast<int>(file_index), cls, *v[3]}].Add(rx, *v[2] / 1000.0);
      checker.Add(*v[5], *v[6], rx);
      if (cls == 0) s.max_los_range_m = std::max(s.max_los_range_m, d_m);
      if (primary) {
        (cls == 0 ? s.fit_d : s.nlos_d).push_back(d_m);
        (cls == 0 ? s.fit_rx : s.nlos_rx).push_back(rx);
      }
    }
    stats.rx_formula_checks.push_back(checker.Finish());
  }
  if (s.err[0].empty() && s.err[1].empty()) {
    throw DataError(dataset_dir, 0, 0, "", "no valid rows in the features files");
  }
  Summarise(s, &stats);
  stats.rx_formula_residual_median_db = stats.rx_formula_checks.front().abs_residual_median_db;
  stats.rx_formula_residual_p90_db = stats.rx_formula_checks.front().abs_residual_p90_db;
  LOG(INFO) << "JaronFontaineStats: " << stats.n_los << " LoS, " << stats.n_nlos << " NLoS rows, "
            << stats.n_rows_skipped << " skipped";
  return stats;
}

UwbLinkStats CucudasluvStaticStats(const std::string& dataset_dir) {
  const fs::path root = fs::path(dataset_dir) / "Static_measurements";
  UwbLinkStats stats;
  stats.source = "cucudasluv Static_measurements";
  Samples s;
  // DWM1001 firmware default PRF is 64 MHz; the formula check below confirms it.
  FormulaChecker checker("Static_measurements", 64.0);
  io::Row row;
  int file_index = 0;
  for (int cls = 0; cls < 2; ++cls) {
    const fs::path class_dir = root / (cls == 0 ? "LOS" : "NLOS");
    if (!fs::is_directory(class_dir)) {
      throw DataError(class_dir.string(), 0, 0, "", "missing folder");
    }
    std::vector<fs::path> paths;
    for (const auto& height : fs::directory_iterator(class_dir)) {
      if (!height.is_directory() || height.path().filename().string().rfind("height_", 0) != 0) {
        continue;
      }
      for (const auto& entry : fs::directory_iterator(height.path())) {
        if (entry.path().extension() == ".csv") paths.push_back(entry.path());
      }
    }
    std::sort(paths.begin(), paths.end());
    if (paths.empty()) throw DataError(class_dir.string(), 0, 0, "", "no height_*/<d>m.csv files");
    for (const fs::path& path : paths) {
      const std::string stem = path.stem().string();
      const std::optional<double> d_file =
          stem.size() > 1 && stem.back() == 'm'
              ? ParseNumber(std::string_view(stem).substr(0, stem.size() - 1))
              : std::nullopt;
      if (!d_file || *d_file <= 0.0) {
        throw DataError(path.string(), 0, 0, "", "file name is not <distance>m.csv");
      }
      io::Table csv = OpenTable(path.string());
      const int c_dist = csv.Column("Distance"), c_rx = csv.Column("RSSI(dBm)");
      const int c_fp = csv.Column("RSSI_fp(dBm)");
      const bool has_cn = csv.Has("Max Growth CIR") && csv.Has("Rx Preamble Count");
      const int c_cir = has_cn ? csv.Column("Max Growth CIR") : 0;
      const int c_pacc = has_cn ? csv.Column("Rx Preamble Count") : 0;
      const int num_columns = static_cast<int>(csv.header().size());
      bool any = false;
      while (csv.Next(&row)) {
        // Every column is numeric: a row is kept only when all of them parse.
        bool ok = row.size() == num_columns;
        for (int i = 0; ok && i < row.size(); ++i) ok = row.TryDouble(i).has_value();
        if (!ok) {
          ++stats.n_rows_skipped;
          const std::string_view first = row.size() == 0 ? std::string_view() : row.Raw(0);
          const bool trailer =
              row.size() == 2 && first.size() > 4 &&
              (first.substr(first.size() - 4) == "Mean" || first.substr(first.size() - 3) == "Std");
          if (trailer) ++stats.n_trailer_rows_skipped;
          continue;
        }
        const double range = *row.TryDouble(c_dist);
        const double rx = *row.TryDouble(c_rx), fp = *row.TryDouble(c_fp);
        s.err[cls].push_back(range - *d_file);
        s.pd[cls].push_back(rx - fp);
        s.links[{file_index, cls, *d_file}].Add(rx, range);
        if (cls == 0) {
          s.fit_d.push_back(*d_file);
          s.fit_rx.push_back(rx);
        } else {
          s.nlos_d.push_back(*d_file);
          s.nlos_rx.push_back(rx);
        }
        if (has_cn) {
          const double preamble = *row.TryDouble(c_pacc);
          s.preamble.push_back(preamble);
          checker.Add(*row.TryDouble(c_cir), preamble, rx);
        }
        any = true;
      }
      if (any && cls == 0) s.max_los_range_m = std::max(s.max_los_range_m, *d_file);
      ++file_index;
    }
  }
  Summarise(s, &stats);
  stats.rx_formula_checks.push_back(checker.Finish());
  stats.rx_formula_residual_median_db = stats.rx_formula_checks.front().abs_residual_median_db;
  stats.rx_formula_residual_p90_db = stats.rx_formula_checks.front().abs_residual_p90_db;
  LOG(INFO) << "CucudasluvStaticStats: " << file_index << " files, " << stats.n_los << " LoS, "
            << stats.n_nlos << " NLoS rows, " << stats.n_rows_skipped << " skipped ("
            << stats.n_trailer_rows_skipped << " summary trailers)";
  return stats;
}

UwbLinkStats SimulatedStats(const Recording& recording) {
  if (recording.uwb_truth.empty()) {
    throw DataError("", 0, 0, "uwb_truth", "SimulatedStats needs the simulator's uwb_truth rows");
  }
  using Key = std::tuple<int64_t, std::string, std::string>;
  std::map<Key, const UwbRangeTruth*> truth;
  for (const UwbRangeTruth& t : recording.uwb_truth) truth[{t.t_ns, t.agent, t.anchor}] = &t;
  UwbLinkStats stats;
  stats.source = "simulated";
  if (!recording.meta.environment.empty()) stats.source += " " + recording.meta.environment;
  Samples s;
  FormulaChecker checker("uwb.csv", recording.meta.prf_mhz);
  for (const UwbRange& r : recording.uwb) {
    const auto it = truth.find({r.t_ns, r.agent, r.anchor});
    if (it == truth.end()) {
      ++stats.n_rows_skipped;  // a range without its truth row
      continue;
    }
    const UwbRangeTruth& t = *it->second;
    const int cls = t.nlos ? 1 : 0;
    s.err[cls].push_back(r.range_m - t.true_range_m);
    if (r.rx_power_dbm && r.fp_power_dbm) s.pd[cls].push_back(*r.rx_power_dbm - *r.fp_power_dbm);
    if (r.preamble_count) s.preamble.push_back(*r.preamble_count);
    if (r.cir_power && r.preamble_count && r.rx_power_dbm) {
      checker.Add(*r.cir_power, *r.preamble_count, *r.rx_power_dbm);
    }
    if (r.rx_power_dbm && t.true_range_m > 0.0) {
      (cls == 0 ? s.fit_d : s.nlos_d).push_back(t.true_range_m);
      (cls == 0 ? s.fit_rx : s.nlos_rx).push_back(*r.rx_power_dbm);
    }
    if (cls == 0) s.max_los_range_m = std::max(s.max_los_range_m, t.true_range_m);
  }
  Summarise(s, &stats);  // no static links: within-link std stay 0
  stats.rx_formula_checks.push_back(checker.Finish());
  stats.rx_formula_residual_median_db = stats.rx_formula_checks.front().abs_residual_median_db;
  stats.rx_formula_residual_p90_db = stats.rx_formula_checks.front().abs_residual_p90_db;
  return stats;
}

}  // namespace rovar::sim
