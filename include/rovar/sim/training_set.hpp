#pragma once
// Simulated training sets: recordings of the environments of one set (trained or
// unseen) under config_dir/environments, for the tuning and training verbs (tune-ekf,
// train). Every (environment, conditions, path, motion) case is simulated `rounds`
// times with consecutive seeds from `seed`, one lap each, in the order: round,
// environment (file name order), conditions, path, motion.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rovar/recording.hpp"

namespace rovar::sim {

struct TrainingSetOptions {
  std::string set = "trained";  // environments whose `set:` is this
  std::vector<std::string> conditions = {"favorable", "practical"};
  std::vector<std::string> motions = {"walk"};
  int rounds = 2;
  int max_environments = 0;  // 0: all of the set
  int max_paths = 0;         // per environment; 0: all
  int agents = 1;
  int laps = 1;
  uint64_t seed = 1;
  bool IsValid(std::string* error) const;
};

// `names` (optional) receives "ENV/CONDITIONS/PATH/MOTION/seed S" per recording;
// `progress` (optional) is told each before it is simulated. Throws DataError when the
// folder has no environment of the set or the options are invalid.
std::vector<Recording> SimulateTrainingSet(
    const std::string& config_dir,
    const TrainingSetOptions& options,
    std::vector<std::string>* names = nullptr,
    const std::function<void(const std::string&)>& progress = {});

}  // namespace rovar::sim
