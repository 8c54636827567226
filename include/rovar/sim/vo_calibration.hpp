#pragma once
// Calibration of the formula-based VO model (rovar/sim/vo_model.hpp, the fast path)
// against the rendered camera and the ORB front end (rovar/sim/camera_render.hpp,
// rovar/vo/stereo_frontend.hpp): the keypoint curve
//   M = max_keypoints * l^gamma * (tf + (1 - tf) tex) / (1 + (|w| / w0)^2) / (1 + (v / v0)^2)
// is fitted to the matched keypoints M the front end reports on rendered frames, by least
// squares on log M, and the noise of log M about the curve gives the model's per-frame
// and slow scene terms.

#include <string>
#include <vector>

#include "rovar/sim/vo_model.hpp"

namespace rovar::sim {

// One tracked frame: what the camera experienced and the M the front end reported.
struct KeypointObservation {
  double lighting = 1.0;  // 0..1 at the camera
  double texture = 0.7;   // 0..1 at the camera
  double yaw_rate_rps = 0.0;
  double speed_mps = 0.0;
  int keypoints = 0;  // M (> 0; frames with M = 0 are not informative on a log scale)
  int sequence = 0;   // consecutive frames of one sequence share an id (for the noise split)
};

struct KeypointFitOptions {
  // Terms the observations may not excite enough to fit (e.g. only walking): fixed to
  // the base model's values when false.
  bool fit_texture = true;
  bool fit_turn_rate = true;
  bool fit_speed = true;
  // Observations with M under this are left out: the tracker is lost or about to be,
  // and the fitted curve is for the tracked regime.
  int min_keypoints = 20;
  bool IsValid(std::string* error) const;
};

struct KeypointFitReport {
  int observations = 0;          // used in the fit
  double rms_log = 0.0;          // rms of log M - log curve after the fit
  double frame_noise_log = 0.0;  // per-frame part (from successive differences)
  double scene_noise_log = 0.0;  // slow part: sqrt(rms^2 - frame^2), >= 0
  std::string summary;           // one line per fitted parameter: before -> after
};

// `base` with max_keypoints, lighting_gamma, texture_floor (and, as the options say,
// turn_rate_scale, blur_speed_scale) fitted, and keypoint_noise_frac /
// keypoint_scene_frac set from the residuals. Throws DataError when the options are
// invalid or fewer than 20 observations remain, or the lighting (or, with fit_texture,
// the texture) levels do not vary (the curve would be unobservable).
VoModelParams FitKeypointModel(const std::vector<KeypointObservation>& observations,
                               const VoModelParams& base,
                               const KeypointFitOptions& options = {},
                               KeypointFitReport* report = nullptr);

// The model's median M for an observation's conditions (the curve alone).
double CurveKeypoints(const VoModelParams& params, const KeypointObservation& observation);

}  // namespace rovar::sim
