// rovar tune-ekf
#include <glog/logging.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rovar/baselines/ekf.hpp"
#include "rovar/baselines/ekf_tuning.hpp"
#include "rovar/error.hpp"
#include "rovar/recording.hpp"

namespace rovar::app {

int RunTuneEkf(const Flags& flags) {
  const bool quick = flags.Has("quick");
  const uint64_t seed = flags.GetUint64("seed");
  auto progress = [](const std::string& line) { std::cerr << "tune-ekf: " << line << "\n"; };
  std::vector<std::string> names;
  const std::vector<Recording> recordings = TrainingRecordings(
      flags,
      [&](std::vector<std::string>* simulated) {
        return baselines::SimulateEkfTrainingRecordings(ResolvePath("config"), seed, quick,
                                                        simulated, progress);
      },
      progress, &names);
  const bool simulated = flags.GetAll("data").empty() && flags.positionals().empty();
  baselines::EkfTuningOptions options;
  if (flags.Has("from")) options.base = baselines::LoadEkfOptions(ResolvePath(flags.Get("from")));
  const std::string update = flags.Get("update");
  options.tune_update = update == "both";
  if (!options.tune_update && (flags.Has("update") || !flags.Has("from"))) {
    options.base.update = baselines::ParseEkfUpdate(update);
  }
  if (quick) {
    options.rounds = 1;
    options.steps = 2;
  }
  // The EKF's INFO line per run would drown the progress lines of the search.
  FLAGS_minloglevel = std::max(FLAGS_minloglevel, static_cast<int>(google::GLOG_WARNING));
  const baselines::EkfTuningResult result = baselines::TuneEkf(recordings, options, progress);
  std::cout << baselines::FormatEkfTuning(result, names);
  if (flags.Has("out")) {
    std::string comment = "Tuned by `rovar tune-ekf" + std::string(quick ? " --quick" : "") +
                          (simulated ? " --seed " + std::to_string(seed) : "") + "` on " +
                          std::to_string(recordings.size()) + " recording(s):\n";
    for (const std::string& name : names) comment += "  " + name + "\n";
    char line[160];
    std::snprintf(line, sizeof(line),
                  "objective (sum of the median ATE): %.4f m before, %.4f m after "
                  "(%d EKF evaluations)",
                  result.objective_before, result.objective_after, result.evaluations);
    comment += line;
    baselines::SaveEkfOptions(result.best, flags.Get("out"), comment);
    std::cout << "wrote " << flags.Get("out") << "\n";
  }
  return 0;
}

}  // namespace rovar::app
