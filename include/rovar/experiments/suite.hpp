#pragma once
// The paper's evaluation as one run (issue 7): simulate the conditions the paper's Sec. 6
// compares (trained and unseen environments x favourable and practical x walking and
// running), run every tracker on each recording, pool the errors per condition, and
// write DIR/report.md and a self-contained DIR/report.html with
//   - the median / p90 table and the error CDFs (the paper's Figs. 9 and 10),
//   - trajectories against the GT, a trained and an unseen recording (Fig. 11),
//   - multi-agent relative distance and angle error CDFs, 2 and 3 agents (Fig. 13),
//   - the ablations (Fig. 14) and the training-data size curve (Fig. 15): models trained
//     by the suite into DIR/models (reused when there), the full suite only,
//   - FusionNet's attention over a recording with its dim and NLoS segments (Fig. 8),
//   - the latency table (Table 3) and the front end against the ORB budget (Fig. 12),
//   - the real-data section: the public datasets through rf, ekf and rovar-graph, the
//     datasets' own baselines, the NLoS-identification benchmark,
// every plot drawn by gnuplot as SVG. Trajectories stay TUM under DIR/tracks/ so evo
// can re-plot them.
//
// Deterministic: recording k of a stage is simulated with a fixed seed (options.seed
// plus an offset per stage), models are trained with fixed seeds.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rovar/recording.hpp"
#include "rovar/rf/nlos_classifier.hpp"
#include "rovar/trackers/learned_trackers.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar::experiments {

struct SuiteOptions {
  bool quick = false;      // one 1-lap recording per condition; else 3 of 2 laps
  std::string config_dir;  // config/ (environments, sim models)
  std::string out_dir;
  std::vector<std::string> methods;  // trackers to run (the registry's names)
  uint64_t seed = 1000;
  std::string gnuplot = "gnuplot";  // the plotting program
  // The learned stages (attention, ablations, training size; need libtorch): the
  // shipped FusionNet, BlackBoxNet and anchor selector, and whether to train the
  // ablation and training-size models (the full suite; `scripts/train_default.sh`'s
  // recipe, so that 100 % is the shipped models).
  std::string data_dir = "../shared/data";  // the public datasets (the real-data section)
  bool learned = true;
  std::string net, bb_net, selector;
  bool train_models = true;
  std::vector<double> fractions = {0.1, 0.2, 0.4, 0.6};
  int training_rounds = 6;
  uint64_t training_seed = 1;
  bool IsValid(std::string* error) const;
};

// One condition: "trained" | "unseen", "favorable" | "practical", "walk" | "run".
struct Condition {
  std::string set, conditions, motion;
  std::string Name() const { return set + "/" + conditions + "/" + motion; }
};
std::vector<Condition> PaperConditions();

struct TrackerStats {
  std::vector<double> errors;  // pooled per-pose ATE errors, m
  double median = 0.0, p90 = 0.0;
};

// Fig. 11: one agent's (x, y) track per tracker against its GT.
struct TrajectoryFigure {
  std::string title, recording, agent;
  std::vector<Eigen::Vector2d> gt;
  std::map<std::string, std::vector<Eigen::Vector2d>> tracks;  // tracker -> (x, y)
};

// Fig. 13: pairwise relative errors pooled over the pairs of the recordings.
struct MultiAgentResult {
  int agents = 0;
  std::vector<std::string> recordings;
  std::map<std::string, std::vector<double>> distance_m, angle_deg;  // tracker -> sorted
};

// Fig. 8: FusionNet's attention over one recording.
struct AttentionFigure {
  std::string recording;
  std::vector<AttentionPoint> points;
};

// Figs. 14 and 15: a tracker with a variant model or setting, pooled over the main
// stage's recordings of each set.
struct VariantResult {
  std::string name;     // e.g. "no cross-attention", "40 %"
  std::string tracker;  // rovar | rovar-net | bb
  double fraction = 1.0;
  TrackerStats trained, unseen;
};

// The real-data section: ATE per dataset run and tracker (the authors' own estimates
// where a dataset ships them), and the NLoS-identification benchmark.
struct RealDataRow {
  std::string dataset, run, tracker;
  TrackerStats stats;
};
struct RealDataResult {
  std::vector<RealDataRow> rows;
  std::vector<rf::NlosBenchmarkRow> nlos;
  std::vector<std::string> notes;  // runs or parts that could not be read
};

// Table 3 and Fig. 12, measured on this machine (one core).
struct LatencyRow {
  std::string name;
  int samples = 0;
  double median_ms = 0.0;
  double p99_ms = std::numeric_limits<double>::quiet_NaN();  // NaN: not measured per epoch
  std::string model;                                         // file size, "" when none
  int64_t parameters = 0;                                    // 0 when not a network
};
struct FrontEndPoint {
  int budget = 0;  // ORB features
  double median_ms = 0.0, p99_ms = 0.0;
  double keypoints = 0.0;  // mean M
  double tracked = 0.0;    // share of the frames tracked
};
struct LatencyResult {
  std::string recording;  // Table 3's
  std::vector<LatencyRow> rows;
  std::vector<FrontEndPoint> frontend;
};

struct SuiteResult {
  std::vector<Condition> conditions;
  std::map<std::string, std::vector<std::string>> recordings;  // condition -> names
  // condition name -> tracker -> pooled stats
  std::map<std::string, std::map<std::string, TrackerStats>> stats;
  std::vector<std::string> methods;
  std::vector<TrajectoryFigure> trajectories;
  std::vector<MultiAgentResult> multi_agent;
  std::optional<AttentionFigure> attention;
  std::vector<VariantResult> ablations, training_size;
  RealDataResult real_data;
  LatencyResult latency;
  std::vector<std::string> notes;  // stages skipped and why
  double seconds = 0.0;
};

// The tracker settings for a method on a recording (the CLI passes the same as
// `rovar compare` uses: shipped models, configs).
using ConfigFn = std::function<TrackerConfig(const std::string& method, const Recording&)>;
// Progress lines for stderr.
using ProgressFn = std::function<void(const std::string&)>;

// "m:ss", for progress lines.
std::string FormatElapsed(double seconds);

SuiteResult RunPaperSuite(const SuiteOptions& options,
                          const ConfigFn& config,
                          const ProgressFn& progress = {});

// report.md, report.html (SVG inlined), the plots' SVG and data files, and table.csv in
// options.out_dir. Throws DataError when gnuplot cannot be run or a file not written.
void WriteReport(const SuiteResult& result, const SuiteOptions& options);

}  // namespace rovar::experiments
