#pragma once
// The paper's EKF baseline (Sec. 6, "Baselines"): UWB + VO fused by an extended Kalman
// filter, per agent, at the UWB epochs (rf/epochs.hpp). The equations are at the top of
// src/baselines/ekf.cpp.
//
// State (the paper's): x, y (world frame, m), yaw (world frame, rad, in (-pi, pi]) and
// speed (m/s, along the heading), covariance P (4 x 4).
// Predict, epoch k-1 -> k (dt seconds):
//  - with VO (vo::ComputeVoFeatures between the epoch times, valid and not a reset):
//    (x, y) += R(yaw) d, yaw += dyaw, speed = |d| / dt, where (d, dyaw) is the
//    body-frame motion the VO measured;
//  - without VO (no vo.csv for the agent, VO lost, a re-initialisation, a gap): the
//    constant-speed model (x, y) += speed dt (cos yaw, sin yaw), yaw and speed held, with
//    the process noise variances times no_vo_noise_scale; for an agent without any VO,
//    once its fixes give it, the speed and heading noise of its own white-noise
//    acceleration a (graph::AccelerationEstimator, as the graph's constant-velocity
//    prior): a^2 dt for the speed, (a / max(speed, 0.5 m/s))^2 dt for the heading.
// Update, per epoch: "ranges": each selected UWB range is one scalar update of
// |p_tag - p_anchor| with the tag at the known height (meta.yaml tag_height_m; unknown:
// the height of the first fix), chi-square gated against the prediction; "fix": the
// epoch's multilateration fix over the selected anchors (the rf baseline's machinery) is
// one 2-D position update with its covariance, gated likewise.
// Initialisation: at the first successful multilateration fix (position and its
// covariance; yaw unknown, so position-only updates and a random-walk prediction). Yaw is
// set once the agent has moved init_min_path_m: with VO by a 2-D rotation fit
// (Procrustes) of the VO path onto the fixes since the first one (the last 30 s of them),
// without VO (or while it is lost) from the fixes' direction of motion (a straight-line
// fit over the last init_window_s).
// The filter restarts that way after max_rejected_epochs epochs in a row without an
// accepted measurement (it has lost the track).
//
// Units: metres, radians, seconds; times int64 ns.

#include <map>
#include <optional>
#include <string>
#include <utility>

#include "rovar/recording.hpp"
#include "rovar/rf/epochs.hpp"
#include "rovar/rf/multilateration.hpp"
#include "rovar/rf/rf_features.hpp"
#include "rovar/trajectory.hpp"
#include "rovar/vo/vo_features.hpp"

namespace rovar::baselines {

enum class EkfUpdate {
  kRanges,  // "ranges": one scalar update per UWB range
  kFix,     // "fix": one 2-D update with the epoch's multilateration fix
};
// "ranges" | "fix"; throws DataError listing the valid values.
EkfUpdate ParseEkfUpdate(const std::string& text);
const char* ToString(EkfUpdate update);

struct EkfOptions {
  // --- Settings kept in the EKF YAML (LoadEkfOptions / SaveEkfOptions) ---
  // Which measurement updates the filter: "ranges" or "fix".
  EkfUpdate update = EkfUpdate::kRanges;
  // Process noise, as white-noise densities: a prediction over dt seconds adds
  // sigma^2 dt to the variance. Position (x and y, each), m / sqrt(s).
  double position_sigma = 0.1;
  // Yaw, rad / sqrt(s).
  double yaw_sigma = 0.02;
  // Speed, (m/s) / sqrt(s).
  double speed_sigma = 0.5;
  // Intervals without VO motion (constant-speed model): the process noise variances are
  // multiplied by this (>= 1).
  double no_vo_noise_scale = 10.0;
  // "ranges": the sigma of one UWB range, m.
  double range_sigma_m = 0.15;
  // "ranges": > 0: the range noise estimated from the filter's own innovations nu
  // (measured - predicted) over the newest range_noise_window range updates tried
  // (gated ones too): a bias common to the anchors, their median, and the variance
  // 1.4826 MAD(nu)^2 - median(H P H^T), its sigma within [0.01 m, 10 range_sigma_m],
  // the bias within 10 range_sigma_m (innovation-based adaptive estimation, Mohamed and
  // Schwarz 1999); refitted every 25 updates once half the window is there. 0: fixed.
  int range_noise_window = 0;
  // "fix": the fix's covariance is the multilateration's (x, y) covariance with every
  // range at this sigma (its shape is the anchors' geometry), m.
  double fix_sigma_m = 0.15;
  // Chi-square gates on the normalised innovation squared: a range (1 dof; 9 = 3 sigma)
  // and a fix (2 dof; 13.8 = 99.9 %). Gated measurements are counted, not used.
  double range_gate_chi2 = 9.0;
  double fix_gate_chi2 = 13.8;
  // After this many epochs in a row whose measurements were all gated the filter restarts
  // (from the next successful fix, yaw unknown): 45 = 3 s at 15 Hz, longer than an NLoS
  // stretch the VO can bridge, short enough to recover from a lost track.
  int max_rejected_epochs = 45;
  // Yaw initialisation: the agent must have moved this far (the VO path from its first
  // kept fix, or between the window's first and last fix without VO), m, with at least
  // init_min_fixes fixes.
  double init_min_path_m = 1.5;
  int init_min_fixes = 5;
  // Without VO the heading comes from the fixes of the last init_window_s seconds, s.
  double init_window_s = 3.0;
  // While the yaw is unknown the position is a random walk with this speed sigma, m/s.
  double init_speed_sigma = 1.5;
  // Floor of the yaw sigma the initialisation reports, rad.
  double init_min_yaw_sigma = 0.02;

  // --- Not in the YAML (code-level settings, as the rf baseline's) ---
  // The epochs and the multilateration of the fixes (initialisation, "fix" mode;
  // range_sigma_m there is replaced by this struct's range_sigma_m / fix_sigma_m).
  // tag_height_m unset: the recording's meta.yaml height, else the first fix's height.
  rf::EpochOptions epochs;
  rf::MultilaterationOptions multilateration;
  vo::VoFeatureOptions vo;
  // The anchors of each epoch (both modes); empty: all anchors heard. With a selection
  // function the readings are annotated first (rf::AnnotateReadings), with wall_map's ray
  // casts when a map is given (not owned).
  rf::AnchorSelectionFn select;
  const sim::WallMap* wall_map = nullptr;

  bool IsValid(std::string* error) const;
  // Compares the YAML settings only (not the code-level ones above).
  bool SameSettings(const EkfOptions& other) const;
};

struct EkfReport {
  int agents = 0;             // agents with UWB epochs
  int epochs = 0;             // epochs seen (all agents)
  int points = 0;             // trajectory points written
  int duplicate_epochs = 0;   // epochs at or before the previous epoch time, skipped
  int ranges_superseded = 0;  // earlier ranges to an anchor heard again in an epoch: unused
  int vo_predictions = 0;     // predictions with the VO motion
  int cv_predictions = 0;     // predictions with the constant-speed model
  int ranges_used = 0;        // "ranges": accepted scalar updates
  int ranges_gated = 0;       // "ranges": rejected by the gate
  // "ranges" with range_noise_window: the last estimate per agent (bias m, sigma m).
  std::map<std::string, std::pair<double, double>> range_noise;
  int fixes_used = 0;         // "fix": accepted fix updates
  int fixes_gated = 0;        // "fix": rejected by the gate
  int fixes_failed = 0;       // epochs whose multilateration failed (where a fix was asked)
  int yaw_initialised = 0;    // yaw initialisations (first one and after restarts)
  int restarts = 0;           // restarts after max_rejected_epochs
  int agents_without_vo = 0;  // agents tracked with the constant-speed model throughout
  // Agents without VO: the white-noise acceleration estimated from their fixes (m/s^2 per
  // sqrt(Hz)), once there are enough; it sets the constant-speed model's speed and
  // heading noise.
  std::map<std::string, double> acceleration_mps2;
};

// One trajectory per agent with UWB ranges: a point per epoch from the first successful
// fix on, at the epoch time, z = the tag height, yaw = the state's (0 until it is
// initialised), with the (x, y) covariance. Agents whose fixes all fail get an empty
// trajectory. Never needs gt.csv. Throws DataError when uwb.csv is empty ("the recording
// has no uwb.csv ranges"), the options are invalid, or a stream is malformed (a range of
// an unknown anchor, VO times not increasing).
Trajectories Ekf(const Recording& recording,
                 const EkfOptions& options = {},
                 EkfReport* report = nullptr);

// Strict YAML of the settings above (every key once, no others; `update` is a string):
// DataError with file, line, column and key. Save writes every key with a comment, after
// `comment` (each of its lines as a "# " line; e.g. how the values were tuned).
EkfOptions LoadEkfOptions(const std::string& path);
void SaveEkfOptions(const EkfOptions& options,
                    const std::string& path,
                    const std::string& comment = "");

}  // namespace rovar::baselines
