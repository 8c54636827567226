#pragma once
// What the suite's stages share (internal to src/experiments).

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "rovar/experiments/suite.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"

namespace rovar::experiments {

// A simulated recording of the main stage with its condition.
struct SuiteRecording {
  Condition condition;
  std::string name;
  Recording recording;
};

class SuiteContext {
 public:
  SuiteContext(const SuiteOptions& options, const ConfigFn& config, const ProgressFn& progress);

  const SuiteOptions& options() const { return options_; }
  TrackerConfig Config(const std::string& method, const Recording& recording) const {
    return config_(method, recording);
  }
  // "STAGE [k/n] what; m:ss elapsed (suite), ~m:ss left (stage)": the time left is
  // left_s when >= 0, else the stage's mean per item so far times the items left.
  void Progress(const std::string& stage,
                int done,
                int total,
                const std::string& what,
                double left_s = -1.0) const;
  void Say(const std::string& line) const;
  double Elapsed() const;

  const sim::Environment& Environment(const std::string& name) const;
  // The environments of a set ("trained" | "unseen"), in a fixed order.
  static const std::vector<std::string>& SetEnvironments(const std::string& set);
  Recording Simulate(const sim::Environment& environment, const sim::SimOptions& sim) const;

 private:
  SuiteOptions options_;
  ConfigFn config_;
  ProgressFn progress_;
  sim::UwbModelParams uwb_;
  sim::VoModelParams vo_;
  std::map<std::string, sim::Environment> environments_;
  std::chrono::steady_clock::time_point start_;
  mutable std::map<std::string, std::chrono::steady_clock::time_point> stage_start_;
};

// Runs `method` (with `config`) on a recording; throws what the tracker throws.
Trajectories RunTracker(const std::string& method,
                        const TrackerConfig& config,
                        const Recording& recording);

// Fig. 13: 2 and 3 agents on trained and unseen practical walks.
std::vector<MultiAgentResult> RunMultiAgentStage(const SuiteContext& context);

// Fig. 8: FusionNet's attention on office-1 practical, the open_loop path.
AttentionFigure RunAttentionStage(const SuiteContext& context);

// Figs. 14 and 15 over the main stage's recordings: the ablations (quick: the setting
// switches only) and, with train_models, the trained variants and the size curve.
void RunLearnedStudies(const SuiteContext& context,
                       const std::vector<SuiteRecording>& recordings,
                       SuiteResult* result);

// The public datasets of options.data_dir (a missing one is a note, not an error).
RealDataResult RunRealDataStage(const SuiteContext& context);

// Table 3 on `sample` (a main-stage recording) and Fig. 12 on frames rendered in office-1.
LatencyResult RunLatencyStage(const SuiteContext& context, const SuiteRecording& sample);

// Pooled stats of errors (sorted on return).
TrackerStats MakeStats(std::vector<double> errors);

}  // namespace rovar::experiments
