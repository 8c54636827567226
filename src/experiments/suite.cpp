#include "rovar/experiments/suite.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/trajectory.hpp"
#include "suite_internal.hpp"

namespace rovar::experiments {

namespace fs = std::filesystem;

std::string FormatElapsed(double seconds) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%d:%02d", static_cast<int>(seconds) / 60,
                static_cast<int>(seconds) % 60);
  return buffer;
}

bool SuiteOptions::IsValid(std::string* error) const {
  const char* why = nullptr;
  if (config_dir.empty() || out_dir.empty()) {
    why = "config_dir and out_dir must be given";
  } else if (methods.empty()) {
    why = "no trackers to run";
  } else if (learned && (net.empty() || bb_net.empty() || selector.empty())) {
    why = "the learned stages need the net, bb_net and selector files";
  } else if (std::any_of(fractions.begin(), fractions.end(),
                         [](double f) { return !(f > 0.0 && f < 1.0); })) {
    why = "training fractions must be in (0, 1) (1 is the shipped models)";
  } else if (training_rounds < 1) {
    why = "training_rounds must be >= 1";
  }
  if (why == nullptr) return true;
  if (error) *error = std::string("SuiteOptions: ") + why;
  return false;
}

std::vector<Condition> PaperConditions() {
  std::vector<Condition> out;
  for (const char* set : {"trained", "unseen"}) {
    for (const char* conditions : {"favorable", "practical"}) {
      for (const char* motion : {"walk", "run"}) out.push_back({set, conditions, motion});
    }
  }
  return out;
}

// ---- SuiteContext ----------------------------------------------------------------------

SuiteContext::SuiteContext(const SuiteOptions& options,
                           const ConfigFn& config,
                           const ProgressFn& progress)
    : options_(options),
      config_(config),
      progress_(progress),
      start_(std::chrono::steady_clock::now()) {
  const fs::path dir(options.config_dir);
  uwb_ = sim::LoadUwbModelParams((dir / "sim" / "uwb_model.yaml").string());
  vo_ = sim::LoadVoModelParams((dir / "sim" / "vo_model.yaml").string());
  for (const char* set : {"trained", "unseen"}) {
    for (const std::string& name : SetEnvironments(set)) {
      environments_.emplace(
          name, sim::LoadEnvironment((dir / "environments" / (name + ".yaml")).string()));
    }
  }
}

const std::vector<std::string>& SuiteContext::SetEnvironments(const std::string& set) {
  static const std::map<std::string, std::vector<std::string>> envs = {
      {"trained", {"office-1", "office-2"}}, {"unseen", {"office-3", "home"}}};
  return envs.at(set);
}

const sim::Environment& SuiteContext::Environment(const std::string& name) const {
  return environments_.at(name);
}

Recording SuiteContext::Simulate(const sim::Environment& environment,
                                 const sim::SimOptions& sim) const {
  return sim::Simulate(environment, uwb_, vo_, sim);
}

double SuiteContext::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void SuiteContext::Say(const std::string& line) const {
  if (progress_) progress_(line);
}

void SuiteContext::Progress(
    const std::string& stage, int done, int total, const std::string& what, double left_s) const {
  const auto now = std::chrono::steady_clock::now();
  const auto it = stage_start_.try_emplace(stage, now).first;
  if (done == 0) it->second = now;
  const double in_stage = std::chrono::duration<double>(now - it->second).count();
  std::string line = stage + " [" + std::to_string(done) + "/" + std::to_string(total) + "] " +
                     what + "; " + FormatElapsed(Elapsed()) + " elapsed";
  if (done > 0 && done < total) {
    line += ", stage ~" + FormatElapsed(left_s >= 0.0 ? left_s : in_stage / done * (total - done)) +
            " left";
  }
  Say(line);
}

Trajectories RunTracker(const std::string& method,
                        const TrackerConfig& config,
                        const Recording& recording) {
  return TrackerRegistry::Instance().Create(method, config)->Track(recording);
}

TrackerStats MakeStats(std::vector<double> errors) {
  std::sort(errors.begin(), errors.end());
  TrackerStats stats;
  const eval::ErrorStats s = eval::ComputeStats(errors);
  stats.errors = std::move(errors);
  stats.median = s.median;
  stats.p90 = s.p90;
  return stats;
}

// ---- the main stage ------------------------------------------------------------------

namespace {

std::vector<Eigen::Vector2d> Xy(const Trajectory& t) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(t.points.size());
  for (const TrajectoryPoint& p : t.points) out.emplace_back(p.p_w_b.x(), p.p_w_b.y());
  return out;
}

}  // namespace

SuiteResult RunPaperSuite(const SuiteOptions& options,
                          const ConfigFn& config,
                          const ProgressFn& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  const SuiteContext context(options, config, progress);

  SuiteResult result;
  result.conditions = PaperConditions();
  result.methods = options.methods;
  const int per_condition = options.quick ? 1 : 3;
  const int total = static_cast<int>(result.conditions.size()) * per_condition;
  std::vector<SuiteRecording> recordings;
  uint64_t seed = options.seed;
  context.Progress("track", 0, total, "simulating and tracking");
  for (size_t c = 0; c < result.conditions.size(); ++c) {
    const Condition& condition = result.conditions[c];
    for (int k = 0; k < per_condition; ++k) {
      const std::vector<std::string>& names = SuiteContext::SetEnvironments(condition.set);
      const sim::Environment& environment = context.Environment(names[(c + k) % names.size()]);
      sim::SimOptions sim;
      sim.conditions = condition.conditions;
      sim.motion = condition.motion;
      sim.seed = seed++;
      sim.laps = options.quick ? 1 : 2;
      const std::string name = environment.name + "-" + condition.conditions + "-" +
                               condition.motion + "-" + std::to_string(sim.seed);
      const Recording recording = context.Simulate(environment, sim);
      result.recordings[condition.Name()].push_back(name);
      // Fig. 11: the first practical run of each set (office-2's and home's loops).
      const bool figure =
          k == 0 && condition.conditions == "practical" && condition.motion == "run";
      TrajectoryFigure trajectories;
      for (const std::string& method : options.methods) {
        const Trajectories estimate = RunTracker(method, config(method, recording), recording);
        WriteTrajectories(estimate,
                          (fs::path(options.out_dir) / "tracks" / name / method).string());
        const std::vector<double> errors = eval::PooledAteErrors(estimate, recording);
        std::vector<double>& pooled = result.stats[condition.Name()][method].errors;
        pooled.insert(pooled.end(), errors.begin(), errors.end());
        if (figure && !estimate.empty()) {
          trajectories.tracks[method] = Xy(estimate.begin()->second);
          trajectories.agent = estimate.begin()->first;
        }
      }
      if (figure && !trajectories.agent.empty()) {
        trajectories.recording = name;
        trajectories.title = condition.set + " environment: " + name;
        for (const GtSample& g : eval::GtOfAgent(recording, trajectories.agent)) {
          trajectories.gt.emplace_back(g.x, g.y);
        }
        result.trajectories.push_back(std::move(trajectories));
      }
      recordings.push_back({condition, name, recording});
      context.Progress("track", static_cast<int>(recordings.size()), total,
                       condition.Name() + ": " + name + " tracked by " +
                           std::to_string(options.methods.size()) + " trackers");
    }
  }
  for (auto& [condition, trackers] : result.stats) {
    for (auto& [method, stats] : trackers) stats = MakeStats(std::move(stats.errors));
  }

  result.multi_agent = RunMultiAgentStage(context);
  if (options.learned) {
    result.attention = RunAttentionStage(context);
    RunLearnedStudies(context, recordings, &result);
  } else {
    result.notes.push_back(
        "The learned stages (attention, ablations, training size) need libtorch: skipped.");
  }
  result.real_data = RunRealDataStage(context);
  // Table 3 on the first trained practical walk.
  for (const SuiteRecording& r : recordings) {
    if (r.condition.Name() == "trained/practical/walk") {
      result.latency = RunLatencyStage(context, r);
      break;
    }
  }
  result.seconds = context.Elapsed();
  return result;
}

}  // namespace rovar::experiments
