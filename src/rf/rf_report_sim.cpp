#include "rovar/rf/rf_report.hpp"

// The simulator tables of the RF report (include/rovar/rf/rf_report.hpp): the paper's
// Fig. 4 (ComputeSimRfFigures) and Figs. 7-8 (selection accuracy vs anchors available).
//
// Recordings: practical conditions (a dim zone, anchors moved behind walls), one walking
// agent, every path of each environment (their LoS / NLoS mix differs: open areas give
// LoS-only epochs, rooms behind walls NLoS-only ones) x 2 seeds, laps repeated to >= 67 m
// (the paper's 4.8 km over 72 traces, as `rovar simulate --report` does). Quick: one lap
// of one path in office-1 (trained) and office-3 (unseen), one seed.
// Figs. 7-8: the chain (K = 3) is trained on the TRAINED environments' recordings and
// tested on the UNSEEN ones. For n anchors available, each test epoch with >= n heard
// keeps its n nearest readings (the chain's slot order) and is relabelled the way
// BuildSelectorSamples labels (every 3-subset fixed at the tag height with the GT motion
// offsets; the lowest planar error to GT is the label).

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>
#include <tuple>

#include "rovar/baselines/rf_only.hpp"
#include "rovar/error.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/rf/epochs.hpp"
#include "rovar/rf/rf_features.hpp"
#include "rovar/rf/selector_training.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/sim/wall_map.hpp"

namespace rovar::rf {
namespace {

namespace fs = std::filesystem;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kGtMaxGapS = 0.1;
constexpr double kTraceLengthM = 4800.0 / 72.0;
constexpr int kK = 3;

void Say(const RfReportProgress& progress, const std::string& line) {
  if (progress) progress(line);
}

eval::ErrorStats StatsOf(std::vector<double> errors) {
  eval::ErrorStats stats = eval::ComputeStats(std::move(errors));
  if (stats.count == 0) stats.median = stats.p90 = stats.mean = stats.rmse = stats.max = kNan;
  return stats;
}

RfReportRow ErrorRow(const std::string& table,
                     const std::string& case_name,
                     const std::string& method,
                     const std::vector<double>& errors,
                     const std::string& note) {
  RfReportRow row;
  row.table = table;
  row.case_name = case_name;
  row.method = method;
  row.n = static_cast<int>(errors.size());
  const eval::ErrorStats stats = StatsOf(errors);
  row.median_m = stats.median;
  row.p90_m = stats.p90;
  row.note = note;
  return row;
}

MultilaterationOptions ReportLateration() { return MultilaterationOptions{}; }

int LapsForLength(const sim::Path& path, double length_m) {
  double lap_m = 0.0;
  for (size_t i = 1; i < path.waypoints.size(); ++i) {
    lap_m += (path.waypoints[i] - path.waypoints[i - 1]).norm();
  }
  if (path.closed) lap_m += (path.waypoints.front() - path.waypoints.back()).norm();
  return lap_m > 0.0 ? std::max(1, static_cast<int>(std::ceil(length_m / lap_m))) : 1;
}

struct SimCase {
  std::string environment;
  std::string set;  // "trained" | "unseen"
  Recording recording;
  std::shared_ptr<const sim::WallMap> map;  // the environment's, shared by its cases
};

std::vector<SimCase> SimulateCases(const RfReportOptions& options,
                                   const RfReportProgress& progress) {
  const fs::path config(options.config_dir);
  const sim::UwbModelParams uwb =
      sim::LoadUwbModelParams((config / "sim" / "uwb_model.yaml").string());
  const sim::VoModelParams vo = sim::LoadVoModelParams((config / "sim" / "vo_model.yaml").string());
  // (environment, path index or -1 for every path). Quick: one trained and one unseen
  // recording, on paths that mix LoS-only and NLoS-only epochs.
  const std::vector<std::pair<std::string, int>> plan =
      options.quick ? std::vector<std::pair<std::string, int>>{{"office-1", 2}, {"office-3", 1}}
                    : std::vector<std::pair<std::string, int>>{
                          {"office-1", -1}, {"office-2", -1}, {"home", -1}, {"office-3", -1}};
  const int seeds = options.quick ? 1 : 2;
  std::vector<SimCase> cases;
  for (const auto& [name, path_index] : plan) {
    const sim::Environment environment =
        sim::LoadEnvironment((config / "environments" / (name + ".yaml")).string());
    std::vector<const sim::Path*> paths;
    for (size_t p = 0; p < environment.paths.size(); ++p) {
      if (path_index < 0 || static_cast<int>(p) == path_index)
        paths.push_back(&environment.paths[p]);
    }
    if (paths.empty()) throw DataError(environment.file, 0, 0, "paths", "no such path index");
    const auto map = std::make_shared<const sim::WallMap>(environment);
    uint64_t k = 0;
    for (int s = 0; s < seeds; ++s) {
      for (const sim::Path* path : paths) {
        sim::SimOptions sim;
        sim.conditions = "practical";
        sim.motion = "walk";
        sim.agents = 1;
        sim.seed = options.seed + k++;
        sim.path = path->name;
        sim.laps = options.quick ? 1 : LapsForLength(*path, kTraceLengthM);
        Say(progress, "rf-report: simulate " + name + " practical " + path->name + " seed " +
                          std::to_string(sim.seed));
        cases.push_back({name, environment.set, sim::Simulate(environment, uwb, vo, sim), map});
      }
    }
  }
  return cases;
}

// GT (x, y) of a sorted agent GT at t, with z set to 0 (planar motion offsets).
bool GtAt(const std::vector<GtSample>& gt, int64_t t_ns, Eigen::Vector3d* p) {
  Eigen::Vector2d xy;
  std::optional<double> z;
  if (!eval::InterpolateGt(gt, t_ns, kGtMaxGapS, &xy, &z)) return false;
  *p = Eigen::Vector3d(xy.x(), xy.y(), z.value_or(0.0));
  return true;
}

// Planar error of the fix over readings[subset], NaN when it fails.
double FixError(const std::vector<AnchorReading>& readings,
                const std::vector<int>& subset,
                const MultilaterationOptions& options,
                const Eigen::Vector2d& p_gt) {
  std::vector<RangeObs> ranges;
  ranges.reserve(subset.size());
  for (int i : subset) ranges.push_back(readings[i].range);
  const MultilaterationResult fix = Multilaterate(ranges, options);
  if (!fix.ok()) return kNan;
  return (fix.p_w_tag.head<2>() - p_gt).norm();
}

// ---- Figs. 7-8 helpers -----------------------------------------------------------------

// The sample restricted to its n nearest readings (kept in their original order) and
// relabelled; false when fewer than n are heard or no 3-subset gives a fix.
bool Restrict(const SelectorSample& sample,
              int n,
              const MultilaterationOptions& base,
              SelectorSample* out) {
  if (static_cast<int>(sample.readings.size()) < n) return false;
  std::vector<int> order(sample.readings.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&sample](int a, int b) {
    return sample.readings[a].range.range_m < sample.readings[b].range.range_m;
  });
  order.resize(n);
  std::sort(order.begin(), order.end());
  *out = sample;
  out->readings.clear();
  for (int i : order) out->readings.push_back(sample.readings[i]);
  MultilaterationOptions options = base;
  options.tag_height_m = sample.tag_height_m;
  if (sample.readings.front().annotated) {
    // The context of the n available; the wall counts stay those of the full fix.
    std::vector<std::optional<double>> walls;
    for (const AnchorReading& r : out->readings) walls.push_back(r.walls_predicted);
    AnnotateReadings(&out->readings, options);
    for (size_t i = 0; i < walls.size(); ++i) out->readings[i].walls_predicted = walls[i];
  }
  const Eigen::Vector2d p_gt = sample.p_w_gt.head<2>();
  out->best_subset = SelectBestKByGt(p_gt, kK, options)(out->readings);
  std::sort(out->best_subset.begin(), out->best_subset.end());
  out->best_error_m = FixError(out->readings, out->best_subset, options, p_gt);
  if (!std::isfinite(out->best_error_m)) return false;
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  out->all_error_m = FixError(out->readings, all, options, p_gt);
  return true;
}

std::vector<int> NearestK(const std::vector<AnchorReading>& readings, int k) {
  std::vector<int> idx(readings.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&readings](int a, int b) {
    return readings[a].range.range_m < readings[b].range.range_m;
  });
  if (static_cast<int>(idx.size()) > k) idx.resize(k);
  std::sort(idx.begin(), idx.end());
  return idx;
}

// Accuracy (as SelectionAccuracy defines it) and fix errors of a selection rule.
struct RuleScore {
  int samples = 0, exact = 0, anchors = 0, anchors_right = 0;
  std::vector<double> errors;
};

template <typename Select>
RuleScore Score(const std::vector<SelectorSample>& samples,
                const MultilaterationOptions& base,
                Select select) {
  RuleScore score;
  for (const SelectorSample& s : samples) {
    std::vector<int> chosen = select(s.readings);
    std::sort(chosen.begin(), chosen.end());
    ++score.samples;
    score.exact += chosen == s.best_subset ? 1 : 0;
    for (int i = 0; i < static_cast<int>(s.readings.size()); ++i) {
      const bool picked = std::binary_search(chosen.begin(), chosen.end(), i);
      const bool best = std::binary_search(s.best_subset.begin(), s.best_subset.end(), i);
      ++score.anchors;
      score.anchors_right += picked == best ? 1 : 0;
    }
    MultilaterationOptions options = base;
    options.tag_height_m = s.tag_height_m;
    const double e = FixError(s.readings, chosen, options, s.p_w_gt.head<2>());
    if (std::isfinite(e)) score.errors.push_back(e);
  }
  return score;
}

void AddFig4Rows(const std::vector<SimCase>& cases,
                 bool quick,
                 std::vector<RfReportRow>* rows,
                 const RfReportProgress& progress) {
  std::vector<const Recording*> recordings;
  std::map<std::string, std::vector<const Recording*>> by_environment;
  for (const SimCase& c : cases) {
    // quick: one environment (the unseen office-3) for this table.
    if (quick && c.environment != "office-3") continue;
    recordings.push_back(&c.recording);
    by_environment[c.environment].push_back(&c.recording);
  }
  struct Case {
    const char* method;
    double target;
    eval::ErrorStats SimRfFigures::*stats;
    int SimRfFigures::*failed;
    const char* note;
  };
  const Case kCases[] = {
      {"LoS ranges only (>= 3)", kPaperLosOnlyMedianM, &SimRfFigures::los_only,
       &SimRfFigures::failed_los_only, "epochs with >= 3 LoS ranges (uwb_truth)"},
      {"NLoS ranges only (>= 3)", kPaperNlosOnlyMedianM, &SimRfFigures::nlos_only,
       &SimRfFigures::failed_nlos_only, "epochs with >= 3 NLoS ranges"},
      {"all ranges (mixed)", kPaperMixedMedianM, &SimRfFigures::mixed, &SimRfFigures::failed_mixed,
       "every epoch"},
      {"best 3 of all by GT", kPaperBest3MedianM, &SimRfFigures::best3, &SimRfFigures::failed_best3,
       "oracle 3-subset (paper: best 3 of 5)"}};
  auto add = [&](const std::string& case_name, const std::vector<const Recording*>& recs) {
    Say(progress, "rf-report: Fig. 4 on " + case_name);
    const SimRfFigures figures = ComputeSimRfFigures(recs);
    for (const Case& c : kCases) {
      const eval::ErrorStats& stats = figures.*(c.stats);
      RfReportRow row;
      row.table = kRfTableSimFig4;
      row.case_name = case_name;
      row.method = c.method;
      row.n = stats.count;
      row.median_m = stats.median;
      row.p90_m = stats.p90;
      row.target_median_m = c.target;
      std::ostringstream note;
      note << c.note << "; of " << figures.epochs << " epochs";
      const int failed = figures.*(c.failed);
      if (failed > 0) note << ", " << failed << " fixes failed (not counted)";
      row.note = note.str();
      rows->push_back(row);
    }
  };
  std::string all_name = "all " + std::to_string(by_environment.size()) + " envs";
  if (by_environment.size() == 1) all_name = by_environment.begin()->first;
  add(all_name, recordings);
  if (by_environment.size() > 1) {
    for (const auto& [name, recs] : by_environment) add(name, recs);
  }
}

void AddSelectionRows(const std::vector<SimCase>& cases,
                      const RfReportOptions& options,
                      std::vector<RfReportRow>* rows,
                      std::vector<std::string>* notes,
                      const RfReportProgress& progress) {
  const char* table = kRfTableSimSelection;
  SelectorLabelOptions label;
  label.k = kK;
  label.lateration = ReportLateration();
  std::vector<SelectorSample> train, test;
  std::map<std::string, int> test_by_environment;
  for (const SimCase& c : cases) {
    Say(progress, "rf-report: label " + c.environment + " (" + c.set + ")");
    label.wall_map = c.map.get();
    std::vector<SelectorSample> samples = BuildSelectorSamples(c.recording, label);
    std::vector<SelectorSample>& into = c.set == "trained" ? train : test;
    if (c.set != "trained") test_by_environment[c.environment] += static_cast<int>(samples.size());
    into.insert(into.end(), std::make_move_iterator(samples.begin()),
                std::make_move_iterator(samples.end()));
  }
  if (train.empty() || test.empty()) {
    RfReportRow row;
    row.table = table;
    row.case_name = "-";
    row.method = "-";
    row.note = "no trained or no unseen recordings to train / test on";
    rows->push_back(row);
    return;
  }
  AnchorSelectorOptions selector_options;
  selector_options.k = kK;
  selector_options.model = options.quick ? "rtrees" : "auto";
  selector_options.seed = options.seed;
  if (options.quick) selector_options.max_train_samples = 1500;
  Say(progress, "rf-report: train the selector (" + selector_options.model + ") on " +
                    std::to_string(train.size()) + " epochs");
  // Two chains on the same samples: without the map (the paper's inputs plus the
  // preliminary fix's context) and with the ray-cast wall counts.
  selector_options.use_los = false;
  SelectorTrainReport train_report;
  const AnchorSelector selector = AnchorSelector::Train(train, selector_options, &train_report);
  selector_options.use_los = true;
  Say(progress, "rf-report: train the selector with the map's wall counts");
  SelectorTrainReport los_report;
  const AnchorSelector los_selector = AnchorSelector::Train(train, selector_options, &los_report);
  if (notes) {
    std::ostringstream note;
    note << "Figs. 7-8: chain K=3 trained on " << train.size() << " epochs of the trained envs ("
         << train_report.train_samples << " train / " << train_report.validation_samples
         << " validation), kept " << train_report.model << " (" << train_report.hyperparameters
         << (train_report.uses_power ? ", range + power" : ", range only")
         << "), validation subset accuracy";
    for (const auto& [model, accuracy] : train_report.validation_accuracy) {
      note << " " << model << " " << std::fixed;
      note.precision(3);
      note << accuracy;
    }
    note.unsetf(std::ios::fixed);
    note << "; " << train_report.train_seconds << " s to train";
    if (!train_report.note.empty()) note << "; " << train_report.note;
    note << "; with the map: kept " << los_report.model << " (" << los_report.hyperparameters
         << ")";
    notes->push_back(note.str());
    std::ostringstream tested;
    tested << "Figs. 7-8: tested on the unseen envs:";
    for (const auto& [env, count] : test_by_environment) tested << " " << env << " " << count;
    tested << " epochs; 'n=N available' keeps each epoch's N nearest anchors (epochs with "
              "fewer heard are left out) and relabels the best 3 by GT.";
    notes->push_back(tested.str());
  }

  const MultilaterationOptions base = ReportLateration();
  for (int n = 4; n <= 7; ++n) {
    std::vector<SelectorSample> restricted;
    for (const SelectorSample& s : test) {
      SelectorSample r;
      if (Restrict(s, n, base, &r)) restricted.push_back(std::move(r));
    }
    const std::string case_name = "n=" + std::to_string(n) + " available";
    if (restricted.empty()) {
      RfReportRow row;
      row.table = table;
      row.case_name = case_name;
      row.method = "-";
      row.note = "no unseen epoch hears " + std::to_string(n) + " anchors";
      rows->push_back(row);
      continue;
    }
    Say(progress, "rf-report: selection accuracy, " + case_name);
    for (const AnchorSelector* chain_selector : {&selector, &los_selector}) {
      const SelectionAccuracyReport accuracy = SelectionAccuracy(*chain_selector, restricted);
      const RuleScore chain =
          Score(restricted, base, [chain_selector](const std::vector<AnchorReading>& r) {
            return chain_selector->Select(r);
          });
      const std::string name =
          std::string(chain_selector->uses_los() ? "chain + map (" : "chain (") +
          chain_selector->model() + ")";
      RfReportRow row =
          ErrorRow(table, case_name, name, chain.errors, "fix error of the selected 3 vs GT");
      row.n = accuracy.samples;
      row.subset_accuracy = accuracy.subset_accuracy;
      row.per_anchor_accuracy = accuracy.per_anchor_accuracy;
      rows->push_back(row);
    }
    const RuleScore nearest = Score(
        restricted, base, [](const std::vector<AnchorReading>& r) { return NearestK(r, kK); });
    RfReportRow row =
        ErrorRow(table, case_name, "nearest 3", nearest.errors, "the 3 shortest ranges");
    row.n = nearest.samples;
    row.subset_accuracy =
        nearest.samples > 0 ? static_cast<double>(nearest.exact) / nearest.samples : kNan;
    row.per_anchor_accuracy =
        nearest.anchors > 0 ? static_cast<double>(nearest.anchors_right) / nearest.anchors : kNan;
    rows->push_back(row);
    std::vector<double> best, all;
    for (const SelectorSample& s : restricted) {
      best.push_back(s.best_error_m);
      if (std::isfinite(s.all_error_m)) all.push_back(s.all_error_m);
    }
    row = ErrorRow(table, case_name, "oracle best 3", best, "the label");
    row.n = static_cast<int>(restricted.size());
    rows->push_back(row);
    row = ErrorRow(table, case_name, "all " + std::to_string(n), all, "no selection");
    rows->push_back(row);
  }

  // ATE of rf on the unseen recordings: the chain vs all anchors vs the oracle.
  std::map<std::string, std::vector<const SimCase*>> unseen;
  for (const SimCase& c : cases) {
    if (c.set != "trained") unseen[c.environment].push_back(&c);
  }
  for (const auto& [environment, env_cases] : unseen) {
    Say(progress, "rf-report: rf ATE on " + environment);
    struct Method {
      std::string name;
      int mode;  // 0 all, 1 chain, 2 nearest, 3 oracle, 4 chain + map
    };
    const std::vector<Method> methods = {{"rf ATE, chain", 1},
                                         {"rf ATE, chain + map", 4},
                                         {"rf ATE, all anchors", 0},
                                         {"rf ATE, nearest 3", 2},
                                         {"rf ATE, oracle best 3", 3}};
    for (const Method& m : methods) {
      std::vector<double> errors;
      for (const SimCase* c : env_cases) {
        baselines::RfOnlyOptions rf;
        rf.multilateration = ReportLateration();
        if (m.mode == 1) rf.select = SelectWith(selector);
        if (m.mode == 4) {
          rf.select = SelectWith(los_selector);
          rf.wall_map = c->map.get();
        }
        if (m.mode == 2) {
          rf.select = [](const std::vector<AnchorReading>& r) { return NearestK(r, kK); };
        }
        if (m.mode == 3) rf.oracle_k = kK;
        const std::vector<double> e =
            eval::PooledAteErrors(baselines::RfOnly(c->recording, rf), c->recording);
        errors.insert(errors.end(), e.begin(), e.end());
      }
      rows->push_back(
          ErrorRow(table, environment, m.name, errors,
                   std::to_string(env_cases.size()) + " recording(s), all anchors heard"));
    }
  }
}

}  // namespace

SimRfFigures ComputeSimRfFigures(const std::vector<const Recording*>& recordings) {
  std::vector<double> los, nlos, mixed, best3;
  SimRfFigures figures;
  EpochOptions epoch_options;
  epoch_options.propagation = MotionPropagation::kNone;
  for (const Recording* recording : recordings) {
    CHECK(recording != nullptr) << "ComputeSimRfFigures: null recording";
    std::map<std::tuple<int64_t, std::string, std::string>, bool> nlos_of;
    for (const UwbRangeTruth& t : recording->uwb_truth) {
      nlos_of.emplace(std::make_tuple(t.t_ns, t.agent, t.anchor), t.nlos);
    }
    for (const std::string& agent : recording->Agents()) {
      const std::vector<GtSample> gt = eval::GtOfAgent(*recording, agent);
      if (gt.empty()) continue;
      for (const RangeEpoch& epoch : GroupEpochs(*recording, agent, epoch_options)) {
        if (epoch.ranges.size() < 3) continue;
        Eigen::Vector3d p_gt;
        if (!GtAt(gt, epoch.t_ns, &p_gt)) continue;
        std::vector<Eigen::Vector3d> offsets;
        std::vector<bool> is_nlos;
        bool truth_ok = true;
        for (const UwbRange& r : epoch.ranges) {
          Eigen::Vector3d p_r;
          offsets.push_back(GtAt(gt, r.t_ns, &p_r)
                                ? Eigen::Vector3d(p_r.x() - p_gt.x(), p_r.y() - p_gt.y(), 0.0)
                                : Eigen::Vector3d::Zero());
          const auto it = nlos_of.find(std::make_tuple(r.t_ns, r.agent, r.anchor));
          if (it == nlos_of.end()) {
            truth_ok = false;
            break;
          }
          is_nlos.push_back(it->second);
        }
        if (!truth_ok) {
          ++figures.epochs_without_truth;
          continue;
        }
        MultilaterationOptions options = ReportLateration();
        options.tag_height_m = recording->meta.tag_height_m;
        if (!options.tag_height_m) options.tag_height_m = p_gt.z();
        const std::vector<AnchorReading> readings = BuildAnchorReadings(*recording, epoch, offsets);
        const Eigen::Vector2d p_xy = p_gt.head<2>();
        ++figures.epochs;
        std::vector<int> los_idx, nlos_idx, all_idx;
        for (int i = 0; i < static_cast<int>(readings.size()); ++i) {
          (is_nlos[i] ? nlos_idx : los_idx).push_back(i);
          all_idx.push_back(i);
        }
        auto record = [&](const std::vector<int>& subset, std::vector<double>* into, int* failed) {
          if (subset.size() < 3) return;
          const double e = FixError(readings, subset, options, p_xy);
          if (std::isfinite(e)) {
            into->push_back(e);
          } else {
            ++*failed;
          }
        };
        record(los_idx, &los, &figures.failed_los_only);
        record(nlos_idx, &nlos, &figures.failed_nlos_only);
        record(all_idx, &mixed, &figures.failed_mixed);
        record(SelectBestKByGt(p_xy, kK, options)(readings), &best3, &figures.failed_best3);
      }
    }
  }
  figures.los_only = StatsOf(std::move(los));
  figures.nlos_only = StatsOf(std::move(nlos));
  figures.mixed = StatsOf(std::move(mixed));
  figures.best3 = StatsOf(std::move(best3));
  return figures;
}

std::vector<RfReportRow> SimulatorRfRows(const RfReportOptions& options,
                                         std::vector<std::string>* notes,
                                         const RfReportProgress& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  const std::vector<SimCase> cases = SimulateCases(options, progress);
  std::vector<RfReportRow> rows;
  AddFig4Rows(cases, options.quick, &rows, progress);
  AddSelectionRows(cases, options, &rows, notes, progress);
  if (notes) {
    std::ostringstream note;
    note << "simulator: " << cases.size() << " practical recordings, 1 walking agent, "
         << (options.quick ? "1 lap of one path per env (office-1 rooms, office-3 atrium_loop)"
                           : "every path x 2 seeds per env, >= 67 m each")
         << ", seeds from " << options.seed
         << "; Fig. 4 per epoch with GT motion offsets and the tag height from meta; 'paper' = "
            "the paper's median (5 anchors in its testbed, ours have 6-7).";
    notes->push_back(note.str());
  }
  return rows;
}

}  // namespace rovar::rf
