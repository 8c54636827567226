#pragma once
// Formula-based visual-odometry model (the fast path; the rendered-camera front end of
// the VO issue calibrates it). Stepped at the camera rate with the agent's true motion
// and the scene's lighting and texture, it returns the pose an ORB-SLAM3-like VO would
// output in its own frame (unknown origin and yaw offset) and the matched keypoints M.
// Parameters live in config/sim/vo_model.yaml.

#include <cstdint>
#include <random>
#include <string>

#include "rovar/types.hpp"

namespace rovar::sim {

struct VoModelParams {
  // Matched keypoints (the paper's M), see vo_model.cpp for the equations:
  //   M = max_keypoints * f(lighting) * g(texture) * h(turn rate) * b(speed) * exp(z + e)
  // with z a slow AR(1) scene factor and e white per-frame noise (so the median is the
  // product of the curves).
  double max_keypoints = 817.0;       // M at lighting 1, texture 1, standing still
  double lighting_gamma = 0.53;       // f(l) = l^gamma, l in [0, 1]
  double texture_floor = 0.35;        // g(t) = floor + (1 - floor) t, t in [0, 1]
  double turn_rate_scale = 2.5;       // h(w) = 1 / (1 + (|w| / scale)^2), rad/s
  double blur_speed_scale = 4.0;      // b(v) = 1 / (1 + (v / scale)^2), m/s
  double keypoint_noise_frac = 0.08;  // std of e (log units), per frame
  double keypoint_scene_frac = 0.10;  // stationary std of z (log units)
  double keypoint_scene_tau_s = 2.0;  // correlation time of z, s
  // Noise inflation by keypoints: k(M) = min(max_inflation, 1 + (ref_keypoints / M)^p).
  double ref_keypoints = 300.0;
  double keypoint_power = 2.0;  // p
  double max_inflation = 10.0;
  // Per-frame noise, each times k(M): displacement sigma = sigma_per_m * step length (m,
  // per body axis), heading sigma = yaw_sigma_per_rad * |step turn| (rad).
  double sigma_per_m = 0.045;
  double yaw_sigma_per_rad = 0.01;
  // Slow drifts, random walks while moving: heading (rad/sqrt(s), times k(M)) and the
  // displacement scale factor (1/sqrt(s)).
  double heading_drift_rad_per_sqrt_s = 0.0045;
  double scale_drift_per_sqrt_s = 0.001;
  // The VO frame: the first pose (and the pose after each re-initialisation) is drawn
  // with its origin uniform in +-origin_range_m and its yaw uniform in (-pi, pi].
  double origin_range_m = 5.0;
  // Tracking loss: under loss_keypoints for loss_after_s -> lost; re-initialise at a new
  // origin once keypoints recover above reinit_keypoints for reinit_after_s.
  double loss_keypoints = 100.0;
  double loss_after_s = 0.5;
  double reinit_keypoints = 150.0;
  double reinit_after_s = 0.3;

  bool IsValid(std::string* error) const;
  bool operator==(const VoModelParams& other) const;
};

VoModelParams LoadVoModelParams(const std::string& path);
void SaveVoModelParams(const VoModelParams& params, const std::string& path);

// What the camera experiences at one frame.
struct VoTruth {
  int64_t t_ns = 0;
  double x = 0.0, y = 0.0, yaw = 0.0;  // true body pose, world frame
  double speed_mps = 0.0;
  double yaw_rate_rps = 0.0;
  double lighting = 1.0;
  double texture = 0.7;
};

class VoSimulator {
 public:
  VoSimulator(VoModelParams params, std::string agent, uint64_t seed);

  // Advances one frame (calls must come in strictly increasing time at the camera rate)
  // and returns the VO pose in the agent's current VO frame with the reported M. While
  // tracking is lost the pose holds its last value and M stays under loss_keypoints.
  VoSample Step(const VoTruth& truth);

  bool tracking() const { return tracking_; }
  int resets() const { return resets_; }

 private:
  VoModelParams params_;
  std::string agent_;
  std::mt19937_64 rng_;
  // State (see vo_model.cpp).
  bool initialised_ = false;
  bool tracking_ = true;
  int resets_ = 0;
  VoTruth last_truth_;
  double vo_x_ = 0.0, vo_y_ = 0.0, vo_yaw_ = 0.0;  // output pose, VO frame
  double scale_ = 1.0;                             // displacement scale factor
  double scene_z_ = 0.0;                           // slow keypoint factor (log)
  double low_since_s_ = -1.0, good_since_s_ = -1.0;

  // Draws a fresh VO frame: the current true pose becomes a random pose in it.
  void StartNewFrame();
  // The noisy keypoint count M of this frame (advances the scene factor z).
  double DrawKeypoints(const VoTruth& truth, double dt_s);
};

}  // namespace rovar::sim
