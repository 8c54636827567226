#pragma once
// The verbs of the `rovar` tool. Each parses its flags, loads its inputs, calls the
// library and prints; none holds logic of its own (STYLE.md section 1).

#include <functional>
#include <string>
#include <vector>

#include "flags.hpp"
#include "rovar/recording.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar::app {

// The default models rovar ships (data/models/; scripts/train_default.sh and
// scripts/train_selector.sh reproduce them).
inline constexpr const char* kShippedAnchorSelector = "data/models/anchor_selector.yml";
inline constexpr const char* kShippedFusionNet = "data/models/fusion_net.pt";
inline constexpr const char* kShippedBlackBoxNet = "data/models/bb_net.pt";

struct Command {
  std::string name;
  std::string summary;
  std::string usage;  // positional part, e.g. "DIR"
  std::vector<FlagSpec> flags;
  int (*run)(const Flags& flags);
};

// All verbs, in the order `rovar --help` lists them.
const std::vector<Command>& Commands();

// A path as given when it exists from the working directory; otherwise, when it is
// relative, the same path under the source tree (so the shipped config/ and
// ../shared/data are found from any directory). Returns the path as given when neither
// exists, so that the reader names it in its error.
std::string ResolvePath(const std::string& path);
// The environment YAML that --map names for `recording`: "auto" is
// config/environments/<meta.yaml environment>.yaml; anything else a path (ResolvePath).
// Throws DataError when "auto" meets a recording without an environment.
std::string EnvironmentMapPath(const std::string& map_flag,
                               const Recording& recording,
                               const std::string& recording_dir);

// The recordings a training verb (tune-ekf, train) works on: every --data folder (repeated
// or comma lists) and positional argument, read with a progress line each; when none is
// given, what `simulate` returns. `names` receives a name per recording.
std::vector<Recording> TrainingRecordings(
    const Flags& flags,
    const std::function<std::vector<Recording>(std::vector<std::string>* names)>& simulate,
    const std::function<void(const std::string&)>& progress,
    std::vector<std::string>* names);

// Whether `method` is one of the learned trackers (they need libtorch and a model file).
bool IsLearned(const std::string& method);

// The tracker settings `method` gets from the shared tracker flags (WithTrackerFlags in
// commands.cpp): the shipped models and configs unless the flags name others.
TrackerConfig ConfigFor(const std::string& method,
                        const Flags& flags,
                        const Recording& recording,
                        const std::string& recording_dir);

int RunSimulate(const Flags& flags);
int RunVoReport(const Flags& flags);
int RunInspect(const Flags& flags);
int RunTrack(const Flags& flags);
int RunEval(const Flags& flags);
int RunCompare(const Flags& flags);
int RunCalibrate(const Flags& flags);
int RunVersion(const Flags& flags);
int RunImport(const Flags& flags);
int RunNlosBenchmark(const Flags& flags);
int RunTrainSelector(const Flags& flags);
int RunRfReport(const Flags& flags);
int RunImportVo(const Flags& flags);
int RunVoDrift(const Flags& flags);
int RunTuneEkf(const Flags& flags);
int RunTrain(const Flags& flags);
int RunAttention(const Flags& flags);
int RunExperiment(const Flags& flags);
int RunStream(const Flags& flags);

}  // namespace rovar::app
