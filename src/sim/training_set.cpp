#include "rovar/sim/training_set.hpp"

#include <algorithm>
#include <filesystem>

#include "rovar/error.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"

namespace rovar::sim {

namespace fs = std::filesystem;

bool TrainingSetOptions::IsValid(std::string* error) const {
  const char* why = nullptr;
  if (set.empty() || conditions.empty() || motions.empty()) {
    why = "set, conditions and motions must not be empty";
  } else if (rounds < 1 || max_environments < 0 || max_paths < 0 || agents < 1 || agents > 3 ||
             laps < 1) {
    why = "rounds >= 1, max_environments >= 0, max_paths >= 0, agents in 1..3, laps >= 1";
  }
  if (why == nullptr) return true;
  if (error) *error = std::string("TrainingSetOptions: ") + why;
  return false;
}

std::vector<Recording> SimulateTrainingSet(
    const std::string& config_dir,
    const TrainingSetOptions& options,
    std::vector<std::string>* names,
    const std::function<void(const std::string&)>& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  const fs::path config(config_dir);
  const fs::path env_dir = config / "environments";
  if (!fs::is_directory(env_dir)) {
    throw DataError(env_dir.string(), 0, 0, "", "no environments folder to simulate in");
  }
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(env_dir)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<Environment> environments;
  for (const std::string& file : files) {
    Environment environment = LoadEnvironment(file);
    if (environment.set == options.set) environments.push_back(std::move(environment));
  }
  if (environments.empty()) {
    throw DataError(env_dir.string(), 0, 0, "", "no environment of the " + options.set + " set");
  }
  if (options.max_environments > 0 &&
      static_cast<int>(environments.size()) > options.max_environments) {
    environments.resize(options.max_environments);
  }
  const UwbModelParams uwb = LoadUwbModelParams((config / "sim" / "uwb_model.yaml").string());
  const VoModelParams vo = LoadVoModelParams((config / "sim" / "vo_model.yaml").string());
  std::vector<Recording> out;
  if (names) names->clear();
  uint64_t next_seed = options.seed;
  for (int round = 0; round < options.rounds; ++round) {
    for (const Environment& environment : environments) {
      const size_t paths = options.max_paths > 0
                               ? std::min<size_t>(options.max_paths, environment.paths.size())
                               : environment.paths.size();
      for (const std::string& condition : options.conditions) {
        for (size_t p = 0; p < paths; ++p) {
          for (const std::string& motion : options.motions) {
            SimOptions sim;
            sim.conditions = condition;
            sim.motion = motion;
            sim.agents = options.agents;
            sim.seed = next_seed++;
            sim.path = environment.paths[p].name;
            sim.laps = options.laps;
            const std::string name = environment.name + "/" + condition + "/" + sim.path + "/" +
                                     motion + "/seed " + std::to_string(sim.seed);
            if (progress) progress("simulate " + name);
            out.push_back(Simulate(environment, uwb, vo, sim));
            if (names) names->push_back(name);
          }
        }
      }
    }
  }
  return out;
}

}  // namespace rovar::sim
