// rovar simulate
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "rovar/error.hpp"
#include "rovar/io/output.hpp"
#include "rovar/sim/camera_render.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/sim_report.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/sim/vo_report.hpp"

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
  options.camera = flags.Get("camera");
  options.imu_rate_hz = flags.GetDouble("imu-rate");
  options.range_error_time_constant_s = flags.GetDouble("range-memory");
  if (options.camera == "render") {
    options.rendered.frontend.num_features = flags.GetInt("orb-features");
    options.rendered.render.params = sim::LoadRenderParams(ResolvePath(flags.Get("render-model")));
    options.rendered.frames_dir = flags.GetOr("frames", "");
    options.rendered.frames_max = flags.GetInt("frames-max");
    options.rendered.progress = [](const std::string& line) {
      std::cerr << "simulate: " << line << "\n";
    };
  } else if (flags.Has("frames")) {
    throw DataError("simulate: --frames needs --camera render");
  }
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  const std::string out = flags.Get("out");
  io::PrepareOutputFolder(out, flags.Has("force"), io::RecordingOutputFiles());
  const sim::Environment environment = sim::LoadEnvironment(ResolvePath(flags.Get("env")));
  sim::RenderedVoReport rendered;
  const Recording recording = sim::Simulate(environment, uwb, vo, options, &rendered);
  WriteRecording(recording, out);
  for (const auto& [agent, r] : rendered) {
    std::printf(
        "rendered VO %s: %d frames, %d tracked (%.1f%%), %d re-initialisation(s), "
        "median M %.0f, %.1f ms render + %.1f ms track per frame\n",
        agent.c_str(), r.frames, r.tracked, r.frames > 0 ? 100.0 * r.tracked / r.frames : 0.0,
        r.resets, r.median_keypoints, r.render_ms, r.track_ms);
  }
  if (!options.rendered.frames_dir.empty()) {
    std::cout << "frames of a0 as PNG in " << options.rendered.frames_dir << "\n";
  }
  std::cout << "wrote " << out << ": " << recording.Agents().size() << " agent(s), "
            << recording.uwb.size() << " ranges, " << recording.vo.size() << " VO poses, "
            << recording.imu.size() << " IMU samples, " << recording.gt.size() << " GT poses ("
            << environment.name << ", " << options.conditions << ", " << options.motion << ", seed "
            << options.seed << ")\n";
  return 0;
}

int RunVoReport(const Flags& flags) {
  const sim::UwbModelParams uwb = sim::LoadUwbModelParams(ResolvePath(flags.Get("uwb-model")));
  const sim::VoModelParams vo = sim::LoadVoModelParams(ResolvePath(flags.Get("vo-model")));
  sim::VoReportOptions options;
  options.environments_dir = ResolvePath("config/environments");
  options.quick = flags.Has("quick");
  options.seed = flags.GetUint64("seed");
  options.orb_features = flags.GetInt("orb-features");
  options.render = sim::LoadRenderParams(ResolvePath(flags.Get("render-model")));
  options.progress = [](const std::string& line) { std::cerr << "vo-report: " << line << "\n"; };
  const sim::VoReport report = sim::BuildVoReport(uwb, vo, options);
  std::cout << sim::FormatVoReport(report);
  if (flags.Has("fit-out")) {
    sim::SaveVoModelParams(report.fitted, flags.Get("fit-out"));
    std::cout << "wrote the fitted VO model to " << flags.Get("fit-out") << "\n";
  }
  return 0;
}

}  // namespace rovar::app
