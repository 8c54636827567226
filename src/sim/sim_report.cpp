#include "rovar/sim/sim_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "rovar/baselines/vo_only.hpp"
#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/rf/rf_report.hpp"
#include "rovar/sim/calibration.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/vo/drift.hpp"

namespace rovar::sim {
namespace {

namespace fs = std::filesystem;

constexpr char kJaronFontaine[] =
    "JaronFontaine+UWB-dataset-from-an-office-industrial-and-university-environment";
constexpr char kCucudasluv[] = "cucudasluv+UWB-dataset";
constexpr char kEvoData[] = "MichaelGrupp+evo/test/data";

// The paper's traces: 72 of them, 4.8 km in all (Sec. 5), i.e. ~67 m each. The report's
// recordings repeat a path until they are at least this long, so that VO drift is
// measured over comparable trajectories.
constexpr double kPaperTraceLengthM = 4800.0 / 72.0;

int LapsForLength(const Path& path, double length_m) {
  double lap_m = 0.0;
  for (size_t i = 1; i < path.waypoints.size(); ++i) {
    lap_m += (path.waypoints[i] - path.waypoints[i - 1]).norm();
  }
  if (path.closed) lap_m += (path.waypoints.front() - path.waypoints.back()).norm();
  return lap_m > 0.0 ? std::max(1, static_cast<int>(std::ceil(length_m / lap_m))) : 1;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  return eval::ComputeStats(std::move(v)).median;
}

// The recordings the report measures: every environment x conditions x a few seeds,
// one walking agent each.
struct Case {
  const Environment* environment;
  std::string conditions;
  Recording recording;
};

// Keypoints of VO samples whose GT position lies in bright (>= 0.8) or dim (<= 0.3)
// lighting under the recording's conditions.
void CollectKeypoints(const Case& c, std::vector<double>* bright, std::vector<double>* dim) {
  for (const std::string& agent : c.recording.Agents()) {
    const std::vector<GtSample> gt = eval::GtOfAgent(c.recording, agent);
    if (gt.empty()) continue;
    size_t j = 0;
    for (const VoSample& s : c.recording.vo) {
      if (s.agent != agent) continue;
      while (j + 1 < gt.size() && gt[j + 1].t_ns <= s.t_ns) ++j;
      const double lighting = c.environment->LightingAt({gt[j].x, gt[j].y}, c.conditions);
      if (lighting >= 0.8) bright->push_back(s.keypoints);
      if (lighting <= 0.3) dim->push_back(s.keypoints);
    }
  }
}

// Pooled per-pose ATE of the VO baseline over the cases with the given conditions.
double VoMedianAte(const std::vector<Case>& cases, const std::string& conditions) {
  std::vector<double> errors;
  for (const Case& c : cases) {
    if (c.conditions != conditions) continue;
    const std::vector<double> pooled =
        eval::PooledAteErrors(baselines::VoOnly(c.recording), c.recording);
    errors.insert(errors.end(), pooled.begin(), pooled.end());
  }
  return Median(errors);
}

// Planar VO drift (vo::ComputeRecordingDrift) pooled over the cases with the conditions.
vo::DriftResult VoDrift(const std::vector<Case>& cases, const std::string& conditions) {
  std::vector<vo::DriftResult> results;
  for (const Case& c : cases) {
    if (c.conditions == conditions) results.push_back(vo::ComputeRecordingDrift(c.recording));
  }
  return vo::PoolDrift(results);
}

// "%.*f", or "-" when not finite.
std::string Fixed(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

// The band [min, max] of a statistic over real rows; nullopt when there are none.
struct Band {
  std::optional<double> lo, hi;
  std::string text;  // "name value, name value"
};
Band RealBand(const std::vector<vo::RealDriftRow>& rows,
              bool indoor_fitted,
              double (*value)(const vo::DriftResult&)) {
  Band band;
  for (const vo::RealDriftRow& row : rows) {
    const bool use = indoor_fitted ? row.drift_case.fitted : !row.drift_case.indoor;
    if (!use) continue;
    const double v = value(row.result);
    if (!std::isfinite(v)) continue;
    band.lo = band.lo ? std::min(*band.lo, v) : v;
    band.hi = band.hi ? std::max(*band.hi, v) : v;
    char item[160];
    std::snprintf(item, sizeof(item), "%s%s %.2f", band.text.empty() ? "" : ", ",
                  row.drift_case.name.c_str(), v);
    band.text += item;
  }
  return band;
}

double RpeMedianPct(const vo::DriftResult& r) {
  return r.rpe_ratio_stats.count > 0 ? 100.0 * r.rpe_ratio_stats.median : std::nan("");
}
double RpeP90Pct(const vo::DriftResult& r) {
  return r.rpe_ratio_stats.count > 0 ? 100.0 * r.rpe_ratio_stats.p90 : std::nan("");
}
double HeadingMedian(const vo::DriftResult& r) {
  return r.heading_stats.count > 0 ? r.heading_stats.median : std::nan("");
}
double HeadingP90(const vo::DriftResult& r) {
  return r.heading_stats.count > 0 ? r.heading_stats.p90 : std::nan("");
}

double NlosShare(const std::vector<Case>& cases, const std::string& conditions) {
  int nlos = 0, total = 0;
  for (const Case& c : cases) {
    if (c.conditions != conditions) continue;
    for (const UwbRangeTruth& t : c.recording.uwb_truth) {
      nlos += t.nlos ? 1 : 0;
      ++total;
    }
  }
  return total > 0 ? static_cast<double>(nlos) / total : 0.0;
}

}  // namespace

std::string SimReportRow::Status(double tolerance) const {
  if (!target || !std::isfinite(simulated)) return "n/a";
  if (target_hi) {
    const double lo = *target * (1.0 - tolerance), hi = *target_hi * (1.0 + tolerance);
    return simulated >= lo && simulated <= hi ? "ok" : "off";
  }
  const double scale = std::max(std::abs(*target), 1e-9);
  return std::abs(simulated - *target) / scale <= tolerance ? "ok" : "off";
}

SimReport BuildSimReport(const UwbModelParams& uwb,
                         const VoModelParams& vo,
                         const SimReportOptions& options,
                         std::ostream* progress) {
  SimReport report;
  report.tolerance = options.tolerance;

  // Simulate.
  std::vector<Environment> environments;
  for (const std::string& name : options.environments) {
    environments.push_back(
        LoadEnvironment((fs::path(options.environments_dir) / (name + ".yaml")).string()));
  }
  std::vector<Case> cases;
  const int total = static_cast<int>(environments.size()) * 2 * options.seeds_per_case;
  for (const Environment& environment : environments) {
    for (const std::string conditions : {"favorable", "practical"}) {
      for (int k = 0; k < options.seeds_per_case; ++k) {
        SimOptions sim;
        sim.conditions = conditions;
        sim.seed = options.seed + static_cast<uint64_t>(k);
        const Path& path = environment.paths[k % environment.paths.size()];
        sim.path = path.name;
        sim.laps = LapsForLength(path, kPaperTraceLengthM);
        if (progress) {
          *progress << "simulate --report: [" << cases.size() + 1 << "/" << total << "] "
                    << environment.name << " " << conditions << " " << sim.path << "\n";
        }
        cases.push_back({&environment, conditions, Simulate(environment, uwb, vo, sim)});
      }
    }
  }

  // Pool the simulated links of every case into one recording, with agent and anchor ids
  // prefixed by the case so that GT association and anchor lookup stay within the case.
  Recording pooled;
  for (size_t k = 0; k < cases.size(); ++k) {
    const Recording& rec = cases[k].recording;
    const std::string prefix = std::to_string(k) + "/";
    for (Anchor a : rec.anchors) {
      a.id = prefix + a.id;
      pooled.anchors.push_back(a);
    }
    for (UwbRange r : rec.uwb) {
      r.agent = prefix + r.agent;
      r.anchor = prefix + r.anchor;
      pooled.uwb.push_back(r);
    }
    for (UwbRangeTruth t : rec.uwb_truth) {
      t.agent = prefix + t.agent;
      t.anchor = prefix + t.anchor;
      pooled.uwb_truth.push_back(t);
    }
    for (GtSample g : rec.gt) {
      g.agent = prefix + g.agent;
      pooled.gt.push_back(g);
    }
    pooled.meta.tag_height_m = rec.meta.tag_height_m;
    pooled.meta.prf_mhz = rec.meta.prf_mhz;
  }
  const UwbLinkStats sim_stats = SimulatedStats(pooled);

  // Real statistics, when the datasets are present.
  std::optional<UwbLinkStats> jf, cu;
  const fs::path jf_dir = fs::path(options.data_dir) / kJaronFontaine;
  const fs::path cu_dir = fs::path(options.data_dir) / kCucudasluv;
  if (fs::exists(jf_dir)) {
    if (progress) *progress << "simulate --report: reading " << jf_dir.string() << "\n";
    jf = JaronFontaineStats(jf_dir.string());
  } else {
    report.notes.push_back("real DW1000 data not found at " + jf_dir.string() +
                           ": real-data targets are n/a");
  }
  if (fs::exists(cu_dir)) {
    if (progress) *progress << "simulate --report: reading " << cu_dir.string() << "\n";
    cu = CucudasluvStaticStats(cu_dir.string());
  }

  auto add = [&report](std::string quantity, double simulated, std::optional<double> target,
                       std::optional<double> target_hi, std::string source, std::string note) {
    report.rows.push_back(
        {std::move(quantity), simulated, target, target_hi, std::move(source), std::move(note)});
  };
  auto real = [](const std::optional<UwbLinkStats>& s, double UwbLinkStats::*field) {
    return s ? std::optional<double>((*s).*field) : std::nullopt;
  };
  const std::string jf_name = "JaronFontaine IIoT (DW1000, indoor)";
  const std::string cu_name = "cucudasluv static (DWM1001, outdoor)";

  add("LoS range error, median [m]", sim_stats.los_err_median_m,
      real(jf, &UwbLinkStats::los_err_median_m), std::nullopt, jf_name, "");
  add("LoS range error, median [m]", sim_stats.los_err_median_m,
      real(cu, &UwbLinkStats::los_err_median_m), std::nullopt, cu_name,
      "cross-check only: another chip, outdoors");
  add("LoS range error, IQR [m]", sim_stats.los_err_iqr_m, real(jf, &UwbLinkStats::los_err_iqr_m),
      std::nullopt, jf_name, "");
  add("NLoS range error, median [m]", sim_stats.nlos_err_median_m,
      real(jf, &UwbLinkStats::nlos_err_median_m), std::nullopt, jf_name, "");
  add("NLoS range error, median [m]", sim_stats.nlos_err_median_m,
      real(cu, &UwbLinkStats::nlos_err_median_m), std::nullopt, cu_name,
      "cross-check only: another chip, outdoors");
  add("NLoS range error, IQR [m]", sim_stats.nlos_err_iqr_m,
      real(jf, &UwbLinkStats::nlos_err_iqr_m), std::nullopt, jf_name, "");
  add("LoS rx - first-path power, median [dB]", sim_stats.los_rx_minus_fp_median_db,
      real(jf, &UwbLinkStats::los_rx_minus_fp_median_db), std::nullopt, jf_name, "");
  add("NLoS rx - first-path power, median [dB]", sim_stats.nlos_rx_minus_fp_median_db,
      real(jf, &UwbLinkStats::nlos_rx_minus_fp_median_db), std::nullopt, jf_name, "");
  add("LoS path-loss exponent", sim_stats.path_loss_exponent,
      real(jf, &UwbLinkStats::path_loss_exponent), std::nullopt, jf_name, "");
  add("LoS rx power at 1 m [dBm]", sim_stats.p0_dbm, real(jf, &UwbLinkStats::p0_dbm), std::nullopt,
      jf_name, "");
  {
    // The model's LoS reach: where the mean link budget meets the sensitivity. The floor
    // plans are smaller than that, so it is computed, not observed.
    LinkGeometry link;
    link.nlos = false;
    double lo = 1.0, hi = 500.0;
    const UwbChannelModel model(uwb);
    for (int i = 0; i < 60; ++i) {
      link.distance_m = 0.5 * (lo + hi);
      (model.MeanLinkPowerDbm(link) > uwb.sensitivity_dbm ? lo : hi) = link.distance_m;
    }
    add("LoS reach (mean link budget = sensitivity) [m]", lo, 35.0, 40.0,
        "paper Sec. 2.2 (35-40 m LoS)", "from the model; the floor plans are smaller");
  }
  add("NLoS share of ranges, favorable", NlosShare(cases, "favorable"), std::nullopt, std::nullopt,
      "", "favorable = all anchors LoS where the floor plan allows");
  add("NLoS share of ranges, practical", NlosShare(cases, "practical"), std::nullopt, std::nullopt,
      "", "practical moves 2-3 anchors behind walls");

  std::vector<double> bright, dim;
  for (const Case& c : cases) CollectKeypoints(c, &bright, &dim);
  add("VO matched keypoints, bright (lighting >= 0.8), median", Median(bright), 568.0, std::nullopt,
      "paper Fig. 5a (568)", "");
  add("VO matched keypoints, dim (lighting <= 0.3), median", Median(dim), 252.0, std::nullopt,
      "paper Fig. 5b (252)", "");
  add("VO alone, median ATE, favorable [m]", VoMedianAte(cases, "favorable"), 0.30, 0.40,
      "paper Sec. 6 (VO 30-40 cm)", "start-aligned, pooled over all poses");
  add("VO alone, median ATE, practical [m]", VoMedianAte(cases, "practical"), 0.40, std::nullopt,
      "paper Fig. 9b (VO 40 cm)", "start-aligned, pooled over all poses");
  {
    // VO drift against the real estimators of evo's test data (evo's RPE per metre and
    // the heading drift per minute, rovar/vo/drift.hpp). The fitted band is the indoor
    // rows (fr2_desk ORB-SLAM2, V1_02); KITTI 00 (an outdoor car) is a cross-check.
    std::vector<vo::RealDriftRow> real_drift;
    const fs::path evo_dir = fs::path(options.data_dir) / kEvoData;
    if (fs::exists(evo_dir)) {
      if (progress) *progress << "simulate --report: reading " << evo_dir.string() << "\n";
      real_drift = vo::MeasureEvoDrift(evo_dir.string());
    } else {
      report.notes.push_back("real VO trajectories not found at " + evo_dir.string() +
                             ": VO drift targets are n/a");
    }
    const vo::DriftResult favorable = VoDrift(cases, "favorable");
    const vo::DriftResult practical = VoDrift(cases, "practical");
    struct Stat {
      const char* quantity;
      double (*value)(const vo::DriftResult&);
    };
    const Stat stats[] = {{"VO RPE per metre, median", RpeMedianPct},
                          {"VO RPE per metre, p90", RpeP90Pct},
                          {"VO heading drift, median", HeadingMedian},
                          {"VO heading drift, p90", HeadingP90}};
    for (const Stat& stat : stats) {
      const bool rpe = std::string(stat.quantity).find("RPE") != std::string::npos;
      const std::string unit = rpe ? " [%]" : " [deg/min]";
      const Band indoor = RealBand(real_drift, true, stat.value);
      add(std::string(stat.quantity) + ", favorable" + unit, stat.value(favorable), indoor.lo,
          indoor.hi, "real indoor: " + (indoor.text.empty() ? "n/a" : indoor.text),
          rpe ? "sigma_per_m set from it" : "in range; heading drift kept for the VO ATE");
      if (std::string(stat.quantity).find("median") == std::string::npos) continue;
      add(std::string(stat.quantity) + ", practical" + unit, stat.value(practical), indoor.lo,
          indoor.hi, "real indoor (as above)", "dim zones inflate the noise");
      const Band kitti = RealBand(real_drift, false, stat.value);
      add(std::string(stat.quantity) + ", favorable" + unit, stat.value(favorable), kitti.lo,
          kitti.hi, "KITTI 00: " + (kitti.text.empty() ? "n/a" : kitti.text),
          "cross-check only: outdoor car, not fitted");
    }
    char counts[200];
    std::snprintf(counts, sizeof(counts),
                  "simulated VO drift: %d RPE pairs / %d heading windows (favorable), %d / %d "
                  "(practical)",
                  favorable.rpe_ratio_stats.count, favorable.heading_stats.count,
                  practical.rpe_ratio_stats.count, practical.heading_stats.count);
    report.notes.push_back(counts);
    for (const vo::RealDriftRow& row : real_drift) {
      const vo::DriftResult& r = row.result;
      std::string note = "real VO drift, " + row.drift_case.name + ": RPE " +
                         Fixed(RpeMedianPct(r), 2) + " %/m (p90 " + Fixed(RpeP90Pct(r), 2) + ", " +
                         std::to_string(r.rpe_ratio_stats.count) + " pairs), heading " +
                         Fixed(HeadingMedian(r), 2) + " deg/min (p90 " + Fixed(HeadingP90(r), 2) +
                         ", " + std::to_string(r.heading_stats.count) + " windows), alignment " +
                         vo::DriftAlignmentName(r.alignment);
      if (r.alignment == vo::DriftAlignment::kSim3) {
        note += " (scale " + Fixed(r.scale, 3) + ", monocular)";
      }
      if (row.rows_dropped > 0) {
        note += "; " + std::to_string(row.rows_dropped) + " repeated-time TUM row(s) dropped";
      }
      report.notes.push_back(note);
    }
  }
  {
    // The paper's Fig. 4, per epoch of the practical recordings: only LoS ranges, only
    // NLoS ranges (by uwb_truth), all ranges, and the best 3 by GT.
    std::vector<const Recording*> practical;
    for (const Case& c : cases) {
      if (c.conditions == "practical") practical.push_back(&c.recording);
    }
    const rf::SimRfFigures rf = rf::ComputeSimRfFigures(practical);
    const std::string note = "per epoch, practical recordings; paper testbed: 5 anchors";
    add("RF multilateration median, LoS ranges only [m]", rf.los_only.median,
        rf::kPaperLosOnlyMedianM, std::nullopt, "paper Fig. 4 (0.2 m)", note);
    add("RF multilateration median, NLoS ranges only [m]", rf.nlos_only.median,
        rf::kPaperNlosOnlyMedianM, std::nullopt, "paper Fig. 4 (1 m)",
        "the fitted NLoS bias is mild (real IIoT NLoS median +0.12 m)");
    add("RF multilateration median, mixed (all ranges) [m]", rf.mixed.median,
        rf::kPaperMixedMedianM, std::nullopt, "paper Fig. 4 (0.55 m)",
        "6-7 anchors here, mostly LoS; the paper's mix had 5");
    add("RF multilateration median, best 3 by GT [m]", rf.best3.median, rf::kPaperBest3MedianM,
        std::nullopt, "paper Fig. 4 (0.25 m, best 3 of 5)", "oracle subset of 6-7 anchors");
  }
  if (jf) {
    report.notes.push_back(
        "rx formula check on the real DW1000 rows: 10 log10(C 2^17 / N^2) - 121.74 vs the chip's "
        "RX_power, median |residual| " +
        std::to_string(jf->rx_formula_residual_median_db) + " dB, p90 " +
        std::to_string(jf->rx_formula_residual_p90_db) + " dB");
  }
  report.notes.push_back(std::to_string(cases.size()) + " simulated recordings (" +
                         std::to_string(options.environments.size()) +
                         " environments x favorable/practical x " +
                         std::to_string(options.seeds_per_case) + " seeds, walking), seed " +
                         std::to_string(options.seed));
  return report;
}

std::string FormatSimReport(const SimReport& report) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-52s %10s %15s  %-4s  %s\n", "quantity", "simulated",
                "target", "", "source / note");
  out += line;
  out += std::string(120, '-') + "\n";
  for (const SimReportRow& row : report.rows) {
    char sim[32], target[48];
    if (std::isfinite(row.simulated)) {
      std::snprintf(sim, sizeof(sim), "%.3f", row.simulated);
    } else {
      std::snprintf(sim, sizeof(sim), "-");
    }
    if (!row.target) {
      std::snprintf(target, sizeof(target), "-");
    } else if (row.target_hi) {
      std::snprintf(target, sizeof(target), "%.3g..%.3g", *row.target, *row.target_hi);
    } else {
      std::snprintf(target, sizeof(target), "%.3f", *row.target);
    }
    std::string source = row.source;
    if (!row.note.empty()) source += (source.empty() ? "" : "; ") + row.note;
    std::snprintf(line, sizeof(line), "%-52s %10s %15s  %-4s  %s\n", row.quantity.c_str(), sim,
                  target, row.Status(report.tolerance).c_str(), source.c_str());
    out += line;
  }
  out += "\nok = within " + std::to_string(static_cast<int>(report.tolerance * 100 + 0.5)) +
         "% of the target (or inside the band widened by it)\n";
  for (const std::string& note : report.notes) out += "note: " + note + "\n";
  return out;
}

}  // namespace rovar::sim
