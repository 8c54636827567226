// rovar simulate
#include <iostream>

#include "commands.hpp"
#include "rovar/error.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/sim_report.hpp"
#include "rovar/sim/simulator.hpp"

namespace rovar::app {

int RunSimulate(const Flags& flags) {
  const sim::UwbModelParams uwb = sim::LoadUwbModelParams(ResolvePath(flags.Get("uwb-model")));
  const sim::VoModelParams vo = sim::LoadVoModelParams(ResolvePath(flags.Get("vo-model")));
  if (flags.Has("report")) {
    sim::SimReportOptions options;
    options.data_dir = ResolvePath(flags.Get("data"));
    options.environments_dir = ResolvePath("config/environments");
    options.seed = flags.GetUint64("seed");
    const sim::SimReport report = sim::BuildSimReport(uwb, vo, options, &std::cerr);
    std::cout << sim::FormatSimReport(report);
    return 0;
  }
  sim::SimOptions options;
  options.conditions = flags.Get("conditions");
  options.motion = flags.Get("motion");
  options.agents = flags.GetInt("agents");
  options.seed = flags.GetUint64("seed");
  options.path = flags.GetOr("path", "");
  options.laps = flags.GetInt("laps");
  options.inter_agent_ranges = flags.Has("inter-agent");
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  const std::string out = flags.Get("out");
  const sim::Environment environment = sim::LoadEnvironment(ResolvePath(flags.Get("env")));
  const Recording recording = sim::Simulate(environment, uwb, vo, options);
  WriteRecording(recording, out);
  std::cout << "wrote " << out << ": " << recording.Agents().size() << " agent(s), "
            << recording.uwb.size() << " ranges, " << recording.vo.size() << " VO poses, "
            << recording.gt.size() << " GT poses (" << environment.name << ", "
            << options.conditions << ", " << options.motion << ", seed " << options.seed << ")\n";
  return 0;
}

}  // namespace rovar::app
