#pragma once
// `rovar vo-report`: the VO module's measurements on rendered sequences (the VO issue):
// the ORB front end on rendered stereo frames next to the formula-based VO model on the
// same motion - matched keypoints M in bright vs dim light, tracking and
// re-initialisations, VO-alone ATE, walking vs running - and the formula model's keypoint
// curve fitted to the rendered front end (sim::FitKeypointModel).
//
// Cases (practical conditions: each path crosses its environment's dim zone): quick,
// office-1 corridor walking; full, office-1 corridor walking and running, office-2
// hall_loop walking, home living_kitchen walking (unseen). One agent, one lap, seed-fixed.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rovar/sim/camera_render.hpp"
#include "rovar/sim/uwb_model.hpp"
#include "rovar/sim/vo_calibration.hpp"
#include "rovar/sim/vo_model.hpp"

namespace rovar::sim {

struct VoReportOptions {
  std::string environments_dir = "config/environments";
  bool quick = false;
  uint64_t seed = 1;
  int orb_features = 1500;       // the paper's Fig. 5 budget
  double bright_lighting = 0.8;  // frames at or above: "bright"
  double dim_lighting = 0.3;     // frames at or below: "dim"
  RenderParams render;           // the renderer's camera and scene (camera_render.yaml)
  std::function<void(const std::string&)> progress;
  bool IsValid(std::string* error) const;
};

struct VoReportRow {
  std::string case_name;  // "office-1 corridor walk"
  std::string source;     // "rendered" | "formula"
  int frames = 0;         // VO samples
  double tracked = 0.0;   // fraction of samples with M >= the loss threshold (100)
  int resets = 0;         // re-initialisations (rendered: the front end's; formula: VoOnly)
  double m_bright = 0.0, m_dim = 0.0;  // median M over bright / dim samples (NaN: none)
  int n_bright = 0, n_dim = 0;
  double ate_median = 0.0, ate_p90 = 0.0;  // VO alone (start-aligned), m
  double ms_per_frame = 0.0;               // rendered: render + track; formula: 0
};

struct VoReport {
  std::vector<VoReportRow> rows;
  VoModelParams fitted;  // `base` with the keypoint curve fitted to the rendered frames
  KeypointFitReport fit;
  std::vector<std::string> notes;
};

// Throws DataError when an environment cannot be loaded or the options are invalid.
VoReport BuildVoReport(const UwbModelParams& uwb,
                       const VoModelParams& base,
                       const VoReportOptions& options);

std::string FormatVoReport(const VoReport& report);

}  // namespace rovar::sim
