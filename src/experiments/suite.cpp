#include "rovar/experiments/suite.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/eval/report.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/trajectory.hpp"

namespace rovar::experiments {

namespace fs = std::filesystem;

namespace {

// The environments of each set, by file name (the trained set is what the shipped models
// and configs were tuned on).
const std::map<std::string, std::vector<std::string>>& SetEnvironments() {
  static const std::map<std::string, std::vector<std::string>> envs = {
      {"trained", {"office-1", "office-2"}}, {"unseen", {"office-3", "home"}}};
  return envs;
}

}  // namespace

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

SuiteResult RunPaperSuite(const SuiteOptions& options,
                          const ConfigFn& config,
                          const ProgressFn& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const fs::path config_dir(options.config_dir);
  const sim::UwbModelParams uwb =
      sim::LoadUwbModelParams((config_dir / "sim" / "uwb_model.yaml").string());
  const sim::VoModelParams vo =
      sim::LoadVoModelParams((config_dir / "sim" / "vo_model.yaml").string());
  std::map<std::string, sim::Environment> environments;
  for (const auto& [set, names] : SetEnvironments()) {
    for (const std::string& name : names) {
      environments.emplace(
          name, sim::LoadEnvironment((config_dir / "environments" / (name + ".yaml")).string()));
    }
  }

  SuiteResult result;
  result.conditions = PaperConditions();
  result.methods = options.methods;
  const int per_condition = options.quick ? 1 : 3;
  const int total = static_cast<int>(result.conditions.size()) * per_condition;
  int done = 0;
  uint64_t seed = options.seed;
  for (size_t c = 0; c < result.conditions.size(); ++c) {
    const Condition& condition = result.conditions[c];
    for (int k = 0; k < per_condition; ++k) {
      const std::vector<std::string>& names = SetEnvironments().at(condition.set);
      const sim::Environment& environment = environments.at(names[(c + k) % names.size()]);
      sim::SimOptions sim;
      sim.conditions = condition.conditions;
      sim.motion = condition.motion;
      sim.seed = seed++;
      sim.laps = options.quick ? 1 : 2;
      const std::string name = environment.name + "-" + condition.conditions + "-" +
                               condition.motion + "-" + std::to_string(sim.seed);
      const Recording recording = sim::Simulate(environment, uwb, vo, sim);
      result.recordings[condition.Name()].push_back(name);
      for (const std::string& method : options.methods) {
        const Trajectories estimate =
            TrackerRegistry::Instance().Create(method, config(method, recording))->Track(recording);
        WriteTrajectories(estimate,
                          (fs::path(options.out_dir) / "tracks" / name / method).string());
        const std::vector<double> errors = eval::PooledAteErrors(estimate, recording);
        std::vector<double>& pooled = result.stats[condition.Name()][method].errors;
        pooled.insert(pooled.end(), errors.begin(), errors.end());
      }
      ++done;
      if (progress) {
        const double t = elapsed();
        progress("[" + std::to_string(done) + "/" + std::to_string(total) + "] " +
                 condition.Name() + ": " + name + " tracked by " +
                 std::to_string(options.methods.size()) + " trackers; " + FormatElapsed(t) +
                 " elapsed, ~" + FormatElapsed(t / done * (total - done)) + " left");
      }
    }
  }
  for (auto& [condition, trackers] : result.stats) {
    for (auto& [method, stats] : trackers) {
      const eval::ErrorStats s = eval::ComputeStats(stats.errors);
      stats.median = s.median;
      stats.p90 = s.p90;
    }
  }
  result.seconds = elapsed();
  return result;
}

}  // namespace rovar::experiments
