#pragma once
// The simulator that stands in for the paper's testbeds (DESIGN.md, "Simulator"):
// environment + channel model + VO model + motion -> a Recording with uwb, vo, gt,
// uwb_truth (and inter-agent ranges on request). Deterministic for a given seed.

#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "rovar/recording.hpp"
#include "rovar/sim/camera_render.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/imu_model.hpp"
#include "rovar/sim/uwb_model.hpp"
#include "rovar/sim/vo_calibration.hpp"
#include "rovar/sim/vo_model.hpp"
#include "rovar/vo/camera.hpp"
#include "rovar/vo/stereo_frontend.hpp"

namespace rovar::sim {

// The VO stream from rendered camera frames: per agent, each frame of its camera truth
// is rendered (StereoRenderer) and tracked by the ORB front end (vo::StereoFrontend); the
// front end's planar poses and M are the agent's vo.csv (frames before its first
// initialisation are left out). The camera rate is SimOptions::vo_rate_hz.
struct RenderedVoOptions {
  vo::StereoCamera camera;
  RenderOptions render;  // conditions come from SimOptions; seeds are set per agent
  vo::StereoFrontendOptions frontend;
  // Write the first frames_max stereo pairs of agent a0 (every frames_every-th) as PNG
  // into frames_dir (left_NNNNNN.png, right_NNNNNN.png); empty: none.
  std::string frames_dir;
  int frames_max = 60;
  int frames_every = 1;
  // A line per agent every ~10% of its frames (render + track take ~50 ms a frame).
  std::function<void(const std::string&)> progress;

  bool IsValid(std::string* error) const;
};

// What the rendered VO did, per agent (empty for the formula model).
struct RenderedVoAgentReport {
  int frames = 0;
  int tracked = 0;                         // frames in the tracking state
  int resets = 0;                          // re-initialisations after a loss
  double median_keypoints = 0.0;           // over tracked frames
  double render_ms = 0.0, track_ms = 0.0;  // mean per frame
  // Every tracked frame: the camera truth and the M the front end reported (what
  // FitKeypointModel takes; sequence = the agent's index).
  std::vector<KeypointObservation> observations;
};
using RenderedVoReport = std::map<std::string, RenderedVoAgentReport>;

struct SimOptions {
  std::string conditions = "favorable";  // "favorable" | "practical"
  std::string motion = "walk";           // "walk" | "run"
  int agents = 1;                        // 1..3, same path, alternating directions
  uint64_t seed = 1;
  std::string path;  // path name; empty = the environment's first
  int laps = 1;
  double uwb_rate_hz = 15.0;  // ranging epochs (all anchors in turn)
  double vo_rate_hz = 30.0;
  double gt_rate_hz = 50.0;
  double agent_start_spacing_s = 2.0;  // start-time offset between agents
  bool inter_agent_ranges = false;     // emit inter_agent_uwb.csv
  // The VO stream: "model" (the formula-based VoSimulator, the fast path) or "render"
  // (rendered frames through the ORB front end, with `rendered`).
  // "none": no VO stream (an agent without a camera).
  std::string camera = "model";
  RenderedVoOptions rendered;
  // > 0: every agent's IMU at this rate into imu.csv (sim/imu_model.hpp, `imu` for the
  // rest of its parameters); 0: no imu.csv.
  double imu_rate_hz = 0.0;
  ImuModelParams imu;
  // The time constant of each tag-anchor link's range error, s (RangeErrorMemory, 0 to
  // 3600): 0 draws each range's error afresh (white, the default).
  double range_error_time_constant_s = 0.0;

  bool IsValid(std::string* error) const;
};

Recording Simulate(const Environment& environment,
                   const UwbModelParams& uwb_params,
                   const VoModelParams& vo_params,
                   const SimOptions& options,
                   RenderedVoReport* rendered_report = nullptr);

}  // namespace rovar::sim
