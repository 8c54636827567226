// The suite's real-data stage: every public dataset in the data folder that has ranges
// and GT (io::ImportDataset), through rf, rovar-graph and, where the recording has an
// odometry stream, ekf; each dataset's own estimates on the same GT (the cucudasluv
// authors' LS / ESKF, the ISAS device's fix); and the NLoS-identification benchmark on
// the JaronFontaine DW1000 diagnostics.
#include <algorithm>
#include <filesystem>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/io/importers.hpp"
#include "rovar/rf/nlos_classifier.hpp"
#include "suite_internal.hpp"

namespace rovar::experiments {

namespace fs = std::filesystem;

namespace {

struct Run {
  std::string kind, run;
};

std::vector<Run> RealRuns(bool quick) {
  std::vector<Run> runs;
  for (int s = 1; s <= (quick ? 1 : 6); ++s)
    runs.push_back({"rcv", "sequence" + std::to_string(s)});
  if (!quick) {  // 40,000 poses a run: the full suite only
    runs.push_back({"lias", "fast"});
    runs.push_back({"lias", "mid"});
  }
  std::vector<std::string> cases = {"LOS/Trajectory_A/Case_1", "NLOS/Trajectory_A/Case_1"};
  if (!quick) cases.insert(cases.end(), {"LOS/Trajectory_B/Case_3", "NLOS/Trajectory_B/Case_3"});
  for (const std::string& c : cases) runs.push_back({"cucudasluv", c});
  runs.push_back({"librsf", ""});
  runs.push_back({"ntuviral", "eee_01"});
  if (!quick) {
    runs.push_back({"ntuviral", "nya_01"});
    runs.push_back({"ntuviral", "sbs_01"});
  }
  runs.push_back({"isas", "ISAS-Walk1"});
  return runs;
}

}  // namespace

RealDataResult RunRealDataStage(const SuiteContext& context) {
  const SuiteOptions& options = context.options();
  RealDataResult out;
  const std::vector<Run> runs = RealRuns(options.quick);
  const int total = static_cast<int>(runs.size()) + 1;
  int done = 0;
  context.Progress("real data", 0, total, options.data_dir);
  for (const Run& r : runs) {
    const std::string name = r.kind + (r.run.empty() ? "" : " " + r.run);
    io::ImportOptions import;
    import.run = r.run;
    Recording recording;
    Trajectories baselines;
    try {
      recording = io::ImportDataset(r.kind, options.data_dir, import, nullptr, &baselines);
    } catch (const DataError& e) {
      out.notes.push_back(name + " not imported: " + e.what());
      context.Progress("real data", ++done, total, name + " skipped");
      continue;
    }
    const bool odometry = !recording.vo.empty();
    for (const std::string method : {"rf", "ekf", "rovar-graph"}) {
      if (std::find(options.methods.begin(), options.methods.end(), method) ==
          options.methods.end()) {
        continue;
      }
      if (method == std::string("ekf") && !odometry) continue;
      const TrackerConfig config = context.Config(method, recording);
      try {
        const Trajectories estimate = RunTracker(method, config, recording);
        out.rows.push_back(
            {r.kind, r.run, method, MakeStats(eval::PooledAteErrors(estimate, recording))});
      } catch (const DataError& e) {
        out.notes.push_back(name + ", " + method + ": " + e.what());
      }
    }
    for (const auto& [baseline, trajectory] : baselines) {
      out.rows.push_back(
          {r.kind, r.run, baseline + " (dataset)",
           MakeStats(eval::PooledAteErrors({{trajectory.agent, trajectory}}, recording))});
    }
    context.Progress("real data", ++done, total, name);
  }
  const fs::path jaron =
      fs::path(options.data_dir) /
      "JaronFontaine+UWB-dataset-from-an-office-industrial-and-university-environment";
  try {
    rf::NlosBenchmarkOptions nlos;
    nlos.leave_one_location_out = !options.quick;
    out.nlos = rf::RunNlosBenchmark(jaron.string(), nlos);
  } catch (const DataError& e) {
    out.notes.push_back(std::string("NLoS identification not run: ") + e.what());
  }
  context.Progress("real data", ++done, total, "NLoS identification (JaronFontaine)");
  return out;
}

}  // namespace rovar::experiments
