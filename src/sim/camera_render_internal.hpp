#pragma once
// Internals of the camera renderer (camera_render.hpp), shared by camera_render.cpp
// (scene, rays, ray casting), camera_exposure.cpp (exposure, motion blur, sensor) and
// camera_sequence.cpp. See camera_render.cpp for the model.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "rovar/sim/camera_render.hpp"
#include "textures.hpp"

namespace rovar::sim::internal {

constexpr int kMaxHits = 16;          // wall hits kept per bin
constexpr float kMinHitM = 0.02f;     // faces closer than this are ignored
constexpr float kMaxRangeM = 500.0f;  // floor/ceiling beyond this are clamped
constexpr double kLightCellM = 0.05;  // lighting map resolution
constexpr double kLightMarginM = 2.0;
constexpr double kMaxCoordinateM = 1e4;     // poses farther from the origin are rejected
constexpr float kFaceOffsetM = 0.03f;       // wall lighting is looked up this far in front
constexpr float kMinStreak2 = 0.8f * 0.8f;  // shorter motion-blur streaks are ignored (px^2)

inline bool Finite(double v) { return std::isfinite(v); }

// One wall face: p0 + s e (s in [0, 1]), outward normal n, texture offsets in texels.
struct Face {
  float p0x, p0y, ex, ey, nx, ny;
  float length, top;
  float s_off, z_off;
};

struct PixelRay {
  int32_t bin;        // azimuth bin; -1: no ray (outside the fisheye's field of view)
  float slope;        // dz / dt
  float t_fc;         // horizontal distance to the floor or the ceiling
  float lam_fc;       // floor/ceiling mip level (texels)
  float lam_wall;     // log2(pixel angle / rho / texel); add log2(t / sqrt(cos)) per hit
  float depth_per_t;  // camera z per metre of t
};

struct Hit {
  float t, top, s_tex, z_off, light, lam, nx, ny;
  int level;  // index of the texture level (LightMap::levels)
};

// Per-thread scratch buffers, reused from frame to frame (fresh pages of large buffers
// cost more than rendering into them).
struct Scratch {
  cv::Mat radiance[2], depth[2], blurred;
  std::vector<float> samples;  // auto exposure
  std::vector<Hit> hits;
  std::vector<int> counts;
  std::vector<Eigen::Vector2f> dirs;
};

inline Scratch& ThreadScratch() {
  thread_local Scratch scratch;
  return scratch;
}

// Irradiance and texture level on a grid over the floor plan (nearest cell, clamped).
// Texture levels are the environment's distinct values, by index.
struct LightMap {
  struct Cell {
    float irradiance;
    int level;  // index into `levels`
  };
  float x0 = 0.0f, y0 = 0.0f;
  float inv_cell = 1.0f;
  int nx = 0, ny = 0;
  std::vector<Cell> cells;  // row-major, ny x nx
  std::vector<double> levels;

  void At(float x, float y, float* irr, int* level) const {
    int i = static_cast<int>((x - x0) * inv_cell);
    int j = static_cast<int>((y - y0) * inv_cell);
    i = std::clamp(i, 0, nx - 1);
    j = std::clamp(j, 0, ny - 1);
    const Cell& c = cells[static_cast<size_t>(j) * static_cast<size_t>(nx) + i];
    *irr = c.irradiance;
    *level = c.level;
  }
};

// Kannala-Brandt projection as cv::fisheye::projectPoints (no skew); false behind.
inline bool ProjectFisheye(const vo::StereoCamera& c, const cv::Vec3f& p, float* u, float* v) {
  if (p[2] <= 1e-6f) return false;
  const double x = p[0] / p[2], y = p[1] / p[2];
  const double r = std::sqrt(x * x + y * y);
  const double th = std::atan(r), th2 = th * th;
  const double thd =
      th * (1.0 + th2 * (c.fisheye_k[0] +
                         th2 * (c.fisheye_k[1] + th2 * (c.fisheye_k[2] + th2 * c.fisheye_k[3]))));
  const double s = r > 1e-9 ? thd / r : 1.0;
  *u = static_cast<float>(c.fx * x * s + c.cx);
  *v = static_cast<float>(c.fy * y * s + c.cy);
  return true;
}

// Bilinear lookup; (x, y) must lie in [0, cols - 1) x [0, rows - 1).
inline float Bilinear(const float* data, size_t stride, float x, float y) {
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const float ax = x - static_cast<float>(ix), ay = y - static_cast<float>(iy);
  const float* r0 = data + static_cast<size_t>(iy) * stride + ix;
  const float* r1 = r0 + stride;
  const float top = r0[0] + ax * (r0[1] - r0[0]);
  const float bottom = r1[0] + ax * (r1[1] - r1[0]);
  return top + ay * (bottom - top);
}

}  // namespace rovar::sim::internal

namespace rovar::sim {

struct StereoRenderer::Impl {
  vo::StereoCamera camera;
  RenderOptions options;
  float cam_h = 0.0f, ceiling = 0.0f;
  std::vector<internal::Face> faces;
  internal::LightMap light;
  std::array<std::vector<internal::TexturePyramid>, 3> textures;  // by SurfaceClass, texture level
  float floor_off[2] = {0, 0}, ceiling_off[2] = {0, 0};
  std::vector<internal::PixelRay> rays;  // row-major
  // Image motion per pixel (motion blur): over a time dt with forward speed v and yaw
  // rate w, du = (w a_u + v b_u / z) dt, dv = (w a_v + v b_v / z) dt, z the camera depth.
  std::vector<float> flow_au, flow_av, flow_bu, flow_bv;
  std::vector<Eigen::Vector2f> bins;  // bin azimuth in the body frame (forward, left)

  void BuildFaces(const Environment& env);
  void BuildLightMap(const Environment& env);
  void BuildRays();
  // Radiance (albedo x irradiance) and camera depth of the camera at o with heading yaw.
  void Raw(const Eigen::Vector2d& o, double yaw, cv::Mat* radiance, cv::Mat* depth) const;
  // Motion blur of `sharp` into `out`; returns the longest streak (px).
  float Blur(const cv::Mat& sharp,
             const cv::Mat& depth,
             double v_mps,
             double w_rps,
             double exposure_s,
             cv::Mat* out) const;
  cv::Mat Sensor(const cv::Mat& radiance, double exposure_ms, double gain, uint64_t seed) const;
};

}  // namespace rovar::sim
