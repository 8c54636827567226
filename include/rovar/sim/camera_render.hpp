#pragma once
// Rendered camera frames (the VO issue's "rendered camera frames"): the 8-bit grey stereo
// pair that the camera of rovar/vo/camera.hpp (pinhole or cv::fisheye) sees on an agent
// at a body pose (x, y, yaw), so that keypoint counts, dim-light degradation and tracking
// loss come from real feature matching on images.
//
// Scene (2.5-D): the environment's walls are vertical boxes (the segment a-b widened by
// thickness_m, from the floor to min(height_m, ceiling_m)), over a floor at z = 0 and a
// ceiling at z = ceiling_m; nothing else. Each pixel's ray is cast in 2-D against the wall
// faces (one cast per image column for the pinhole model, per azimuth bin for the
// fisheye), and the nearest face whose height range the ray passes through is what the
// pixel sees; otherwise the floor or the ceiling.
//
// Surfaces are textured in world coordinates (walls: distance along the face and height;
// floor, ceiling: world x, y), deterministically from texture_seed, so the same spot
// looks the same from every view and from both cameras. Albedo = base + texture * detail
// (textures.hpp), `texture` the environment's texture level at the surface point (0: near
// blank walls).
//
// Light is evaluated per surface point, not per camera: the irradiance at a point is
// lighting^light_gamma, with lighting = Environment::LightingAt(point, conditions)
// (rooms, dimmed in the dim zones under practical conditions) on a 5 cm grid, not
// smoothed (light must not leak through walls). A wall face takes the lighting of the
// side it faces. So a dim zone seen from a bright room looks dark, as it would.
//
// Image formation per frame: auto exposure brings the left image's mean grey level
// (clipped, so a saturated window does not darken the rest) to a target, with exposure
// time first, then analogue gain, both limited (both cameras share them, as on a T265);
// motion blur integrates the image motion over the exposure (the pose given is the pose
// at mid-exposure; the body moves forward at speed_mps and turns at yaw_rate_rps); a
// Gaussian lens blur; then photo-electrons with shot noise and read noise, gain and 8-bit
// quantisation. Noise is seeded by (noise_seed, frame index, camera), so a render is
// exactly repeatable.

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "rovar/sim/environment.hpp"
#include "rovar/sim/motion.hpp"
#include "rovar/sim/vo_model.hpp"
#include "rovar/vo/camera.hpp"

namespace rovar::sim {

// The image formation model's constants, tuned so that ORB(1500) on office-1 gives about
// the paper's matched keypoints (~570 bright, ~250 dim); see camera_render.cpp.
struct RenderParams {
  // Light: irradiance = lighting^light_gamma (lighting 0..1 is the environment's scale;
  // a gamma > 1 makes "dim" mean less light: the dim zone of office-1, 0.15, gets 1/12
  // of the light of its 0.9 corridor).
  double light_gamma = 1.4;
  // Sensor: photo-electrons per ms of exposure from a white surface at irradiance 1;
  // electrons at 255 DN with gain 1 (full well); read noise (electrons, rms). A bright
  // office frame (~5 ms) then collects ~800 electrons per pixel (SNR ~30); one in the
  // dim zone ~210 at the longest exposure and the highest gain (SNR ~14, and darker).
  double electrons_per_ms = 400.0;
  double full_well_e = 2400.0;
  double read_noise_e = 5.0;
  // Auto exposure: target mean grey level (DN), exposure range (ms), maximum gain.
  double target_mean_dn = 110.0;
  double min_exposure_ms = 0.05;
  double max_exposure_ms = 16.0;
  double max_gain = 2.5;
  // Lens blur, Gaussian sigma in pixels (also hides the aliasing of wall edges).
  double optics_sigma_px = 0.6;
  // Textures: texel size (m), texels per tile side (power of two, the tile period is
  // texel_m * tile_texels), and the gain of the detail layer (the contrast of posters,
  // tiles, flecks; what sets how many corners FAST finds).
  double texel_m = 0.008;
  int tile_texels = 512;
  double detail_gain = 0.8;
  // Motion blur: at most this many samples along a streak.
  int max_blur_samples = 16;

  bool IsValid(std::string* error) const;
  bool operator==(const RenderParams& other) const;
};

// config/sim/camera_render.yaml: every RenderParams key once, no others (DataError with
// file, line and key otherwise, or when the values are not valid).
RenderParams LoadRenderParams(const std::string& path);
void SaveRenderParams(const RenderParams& params, const std::string& path);

struct RenderOptions {
  std::string conditions = "favorable";  // "favorable" | "practical" (dim zones)
  uint64_t texture_seed = 1;             // the world's textures
  uint64_t noise_seed = 1;               // per-frame sensor noise
  bool sensor_noise = true;              // false: noise-free (exposure and gain still apply)
  bool motion_blur = true;
  RenderParams params;

  bool IsValid(std::string* error) const;
};

// One rendered stereo pair.
struct StereoFrame {
  int64_t index = 0;    // frame number (seeds the noise)
  VoTruth truth;        // the camera truth it was rendered at (lighting, texture at the camera)
  cv::Mat left, right;  // CV_8UC1, camera.height x camera.width
  double exposure_ms = 0.0;
  double gain = 1.0;
  double max_blur_px = 0.0;  // longest motion-blur streak in the left image, px
};

// A noise-free, blur-free view of one camera (for tests and calibration).
struct CameraView {
  cv::Mat radiance;  // CV_32F, albedo x irradiance (0..1)
  cv::Mat depth;     // CV_32F, camera-frame z of the surface seen (m)
};

// Render and RenderView are const and may run on several threads at once (each thread
// has its own scratch buffers).
class StereoRenderer {
 public:
  // Precomputes the textures, the lighting map and the per-pixel rays. Throws
  // rovar::DataError when the camera, the options or the environment are unusable (no
  // rooms, camera height not under the ceiling, ...).
  StereoRenderer(const Environment& environment,
                 const vo::StereoCamera& camera,
                 const RenderOptions& options);
  ~StereoRenderer();
  StereoRenderer(StereoRenderer&&) noexcept;
  StereoRenderer& operator=(StereoRenderer&&) noexcept;

  // Renders the pair at truth's pose (x, y, yaw) with its speed and yaw rate. The
  // lighting and texture of `truth` are reported, not used (the scene's are). Throws
  // DataError on a non-finite pose or motion, or |x|, |y| > 10 km.
  StereoFrame Render(const VoTruth& truth, int64_t frame_index) const;

  // The ideal view (no exposure, blur or noise) of the left (right = false) or right
  // camera at a body pose.
  CameraView RenderView(double x, double y, double yaw, bool right) const;

  const vo::StereoCamera& camera() const;
  const RenderOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The camera truth at every frame of `motion` at rate_hz, on the simulator's grid:
// t_k = start + round(k * 1e9 / rate_hz) while t_k <= end (end_ns < 0: motion.end_ns()),
// with the lighting (for `conditions`) and texture where the agent is, as in
// sim::Simulate's VO stream.
std::vector<VoTruth> CameraTruthAlong(const Environment& environment,
                                      const AgentMotion& motion,
                                      const std::string& conditions,
                                      double rate_hz,
                                      int64_t end_ns = -1);

// Called once per rendered frame, in order; return false to stop.
using FrameCallback = std::function<bool(const StereoFrame& frame)>;

// Renders truths[k] as frame k (first_index + k) and calls on_frame for each. Returns
// the number of frames rendered.
int64_t RenderSequence(const StereoRenderer& renderer,
                       const std::vector<VoTruth>& truths,
                       const FrameCallback& on_frame,
                       int64_t first_index = 0);

// The whole chain for one agent: renderer, camera truth along `motion` at the camera's
// rate, render, callback.
int64_t RenderSequence(const Environment& environment,
                       const vo::StereoCamera& camera,
                       const RenderOptions& options,
                       const AgentMotion& motion,
                       const FrameCallback& on_frame);

// Writes DIR/left_NNNNNN.png and DIR/right_NNNNNN.png (NNNNNN = frame.index), creating
// DIR. Throws DataError when a file cannot be written.
void WriteStereoPng(const StereoFrame& frame, const std::string& dir);

// A short clip for a person to look at: every `every`-th frame (by index) up to
// max_frames, as WriteStereoPng. Returns the number of frames written.
int WriteClip(const std::vector<StereoFrame>& frames,
              const std::string& dir,
              int every = 1,
              int max_frames = 100);

}  // namespace rovar::sim
