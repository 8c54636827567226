#pragma once
// The paper's evaluation as one run (issue 7, first part): simulate the conditions the
// paper's Sec. 6 compares (trained and unseen environments x favourable and practical x
// walking and running), run every tracker on each recording, pool the errors per
// condition, and write DIR/report.md and a self-contained DIR/report.html with the
// median / p90 table and the error CDFs (the paper's Figs. 9 and 10), plotted by gnuplot
// as SVG. Trajectories stay TUM under DIR/tracks/ so evo can re-plot them.
//
// Deterministic: recording k of the suite is simulated with seed options.seed + k.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rovar/recording.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar::experiments {

struct SuiteOptions {
  bool quick = false;      // one 1-lap recording per condition; else 3 of 2 laps
  std::string config_dir;  // config/ (environments, sim models)
  std::string out_dir;
  std::vector<std::string> methods;  // trackers to run (the registry's names)
  uint64_t seed = 1000;
  std::string gnuplot = "gnuplot";  // the plotting program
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

struct SuiteResult {
  std::vector<Condition> conditions;
  std::map<std::string, std::vector<std::string>> recordings;  // condition -> names
  // condition name -> tracker -> pooled stats
  std::map<std::string, std::map<std::string, TrackerStats>> stats;
  std::vector<std::string> methods;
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
