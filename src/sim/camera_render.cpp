// The stereo camera renderer (camera_render.hpp): scene, rays and ray casting here
// (steps 1-4), image formation in camera_exposure.cpp (5-8), camera truth, sequences and
// PNG clips in camera_sequence.cpp. Per camera and frame:
//
// 1. Rays. Precomputed per pixel (construction): the unit ray r = (X, Y, Z) in the camera
//    frame (pinhole: (x, y, 1) normalised; fisheye: from cv::fisheye::undistortPoints;
//    a pixel whose ray does not project back onto it, beyond the model's field of view
//    or 90 deg from the axis, stays black and is left out of the auto exposure), its
//    horizontal norm rho = sqrt(X^2 + Z^2),
//    its azimuth bin b (pinhole: its column; fisheye: atan2(X, Z) in steps of 1/(4 fx)),
//    slope = -Y / rho (height gained per metre of horizontal distance t) and
//    depth_per_t = Z / rho (camera z per metre of t).
// 2. Walls. Per bin, the horizontal ray o + t d (o the camera's x-y, d the bin's azimuth
//    in the world) is intersected with every wall face that faces it (a wall is the box
//    of its segment widened by thickness: two long faces and two end caps); the hits are
//    sorted by t and cut after the first face that reaches the ceiling (nothing behind
//    it is visible). A pixel sees the first hit with 0 <= z = h + slope t <= top of face.
// 3. Otherwise the floor (slope < 0) or the ceiling at t = h / -slope or
//    (ceiling - h) / slope, at world point o + t d.
// 4. Albedo from the texture of the surface class and of the texture level at the point
//    (textures.hpp; clamped to [0.02, 0.98]), with a mip level lambda =
//    log2(footprint / texel), footprint = range * pixel angle / sqrt(cos incidence) (the
//    geometric mean of the two axes of the pixel's ellipse), pixel angle =
//    cos(theta)^1.5 / fx for the pinhole and 1 / fx for the fisheye. Radiance = albedo *
//    irradiance(point) (the lighting map, 5 cm cells).
// 5. Auto exposure (left image, 1/16 subsample): the product E g for which the mean of
//    the clipped noise-free image, min(255, radiance electrons_per_ms E g 255 /
//    full_well), is target_dn (bisection; a saturated window does not darken the rest),
//    at most max_exposure_ms max_gain; E (ms) within [min, max]_exposure_ms first, then
//    g within [1, max_gain].
// 6. Motion blur: image motion over the exposure from the body's forward speed v and yaw
//    rate w. In the camera frame V = (0, 0, v) (right camera: v + w baseline) and
//    Omega = (0, -w, 0); a static point P moves by dP/dt = -V - Omega x P. Pinhole:
//      du/dt = fx (x v / Z + (1 + x^2) w),  dv/dt = fy (y v / Z + x y w);
//    fisheye: J(P) dP/dt, J the projection's Jacobian (precomputed per pixel). Each pixel
//    averages the sharp radiance along its streak (centred: the pose is at mid-exposure)
//    with n = clamp(1 + floor(length / 1.5), 2, max_blur_samples) bilinear samples whose
//    spread matches the streak's variance; streaks under 0.8 px are left alone (their
//    sigma, L / sqrt(12) < 0.23 px, is small beside the lens blur's).
// 7. Lens blur: Gaussian, optics_sigma_px.
// 8. Sensor: electrons e = radiance * electrons_per_ms * E; with noise,
//      e += sqrt(e + read_noise_e^2) n,  n ~ N(0, 1) (shot noise, Gaussian approximation;
//    n from a fixed table of 2^18 deviates read from a seeded random offset per row);
//    DN = round(e * g * 255 / full_well), clipped to 0..255.
//
// Calibration of the RenderParams defaults (CameraRenderCalibration.Office1BrightVsDim
// prints it): ORB(1500) on the pair, stereo matches along rows (same octave, +-2 px,
// Hamming <= 50, ratio 0.9), office-1's corridor walking east at x 22.5..27: favorable
// (lighting 0.9) ~600 matches of ~1100 keypoints, practical (its dim zone, 0.15) ~210 of
// ~600: the paper's ~570 vs ~250. detail_gain sets the bright figure (the count is steep
// in it: 0.4 gives ~350, 0.6 ~900); light_gamma, electrons_per_ms and the exposure and
// gain limits set the dim one.

#include "rovar/sim/camera_render.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "camera_render_internal.hpp"
#include "rovar/error.hpp"
#include "textures.hpp"

namespace rovar::sim {

using internal::Face;
using internal::Finite;
using internal::Hit;
using internal::kFaceOffsetM;
using internal::kLightCellM;
using internal::kLightMarginM;
using internal::kMaxHits;
using internal::kMaxRangeM;
using internal::kMinHitM;
using internal::LightMap;
using internal::Mix64;
using internal::PixelRay;
using internal::ProjectFisheye;
using internal::Scratch;
using internal::SurfaceClass;
using internal::TexturePyramid;
using internal::ThreadScratch;

bool RenderParams::IsValid(std::string* error) const {
  std::ostringstream why;
  const double reals[] = {light_gamma,     electrons_per_ms, full_well_e,     read_noise_e,
                          target_mean_dn,  min_exposure_ms,  max_exposure_ms, max_gain,
                          optics_sigma_px, texel_m,          detail_gain};
  if (!std::all_of(std::begin(reals), std::end(reals), Finite)) {
    why << "every parameter must be finite";
  } else if (!(light_gamma > 0.0) || light_gamma > 10.0) {
    why << "light_gamma must be in (0, 10], got " << light_gamma;
  } else if (!(electrons_per_ms > 0.0) || !(full_well_e > 0.0) || read_noise_e < 0.0) {
    why << "electrons_per_ms and full_well_e must be > 0 and read_noise_e >= 0";
  } else if (!(target_mean_dn > 0.0) || target_mean_dn > 255.0) {
    why << "target_mean_dn must be in (0, 255], got " << target_mean_dn;
  } else if (!(min_exposure_ms > 0.0) || max_exposure_ms < min_exposure_ms ||
             max_exposure_ms > 1000.0) {
    why << "need 0 < min_exposure_ms <= max_exposure_ms <= 1000, got " << min_exposure_ms << ", "
        << max_exposure_ms;
  } else if (max_gain < 1.0 || max_gain > 1000.0) {
    why << "max_gain must be in [1, 1000], got " << max_gain;
  } else if (optics_sigma_px < 0.0 || optics_sigma_px > 5.0) {
    why << "optics_sigma_px must be in [0, 5], got " << optics_sigma_px;
  } else if (!(texel_m > 0.0) || texel_m > 1.0) {
    why << "texel_m must be in (0, 1], got " << texel_m;
  } else if (tile_texels < 16 || tile_texels > 4096 || (tile_texels & (tile_texels - 1)) != 0) {
    why << "tile_texels must be a power of two in 16..4096, got " << tile_texels;
  } else if (detail_gain < 0.0 || detail_gain > 10.0) {
    why << "detail_gain must be in [0, 10], got " << detail_gain;
  } else if (max_blur_samples < 2 || max_blur_samples > 256) {
    why << "max_blur_samples must be in 2..256, got " << max_blur_samples;
  }
  const std::string message = why.str();
  if (error != nullptr) *error = message.empty() ? "" : "RenderParams: " + message;
  return message.empty();
}

bool RenderOptions::IsValid(std::string* error) const {
  if (conditions != "favorable" && conditions != "practical") {
    if (error != nullptr) {
      *error = "RenderOptions: conditions must be favorable or practical, got '" + conditions + "'";
    }
    return false;
  }
  return params.IsValid(error);
}

void StereoRenderer::Impl::BuildFaces(const Environment& env) {
  const double texel = options.params.texel_m;
  const double period = texel * options.params.tile_texels;
  std::mt19937_64 rng(Mix64(options.texture_seed ^ 0xfacefaceULL));
  std::uniform_real_distribution<double> offset(0.0, period / texel);
  auto add = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double top) {
    const Eigen::Vector2d e = b - a;
    const double len = e.norm();
    if (len < 1e-6) return;
    Face f;
    f.p0x = static_cast<float>(a.x());
    f.p0y = static_cast<float>(a.y());
    f.ex = static_cast<float>(e.x());
    f.ey = static_cast<float>(e.y());
    f.nx = static_cast<float>(e.y() / len);  // right of a->b
    f.ny = static_cast<float>(-e.x() / len);
    f.length = static_cast<float>(len);
    f.top = static_cast<float>(top);
    f.s_off = static_cast<float>(offset(rng));
    f.z_off = static_cast<float>(offset(rng));
    faces.push_back(f);
  };
  for (const Wall& w : env.walls) {
    const double top = std::min(w.height_m, env.ceiling_m);
    const Eigen::Vector2d d = w.b - w.a;
    if (d.norm() < 1e-6 || top <= 0.0) continue;
    const Eigen::Vector2d u = d.normalized();
    const Eigen::Vector2d n(u.y(), -u.x());  // right of a->b
    const double half = 0.5 * std::max(0.0, w.thickness_m);
    if (half < 1e-4) {  // a thin wall: one face each way
      add(w.a, w.b, top);
      add(w.b, w.a, top);
      continue;
    }
    // Box corners counter-clockwise seen from above: faces have outward right normals
    // when walked clockwise.
    const Eigen::Vector2d c0 = w.a + half * n, c1 = w.b + half * n;
    const Eigen::Vector2d c2 = w.b - half * n, c3 = w.a - half * n;
    add(c0, c1, top);  // normal +n
    add(c1, c2, top);  // end cap at b, normal +u
    add(c2, c3, top);  // normal -n
    add(c3, c0, top);  // end cap at a, normal -u
  }
}

void StereoRenderer::Impl::BuildLightMap(const Environment& env) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const Room& r : env.rooms) {
    lo = lo.cwiseMin(r.min_xy);
    hi = hi.cwiseMax(r.max_xy);
  }
  for (const Wall& w : env.walls) {
    lo = lo.cwiseMin(w.a).cwiseMin(w.b);
    hi = hi.cwiseMax(w.a).cwiseMax(w.b);
  }
  lo.array() -= kLightMarginM;
  hi.array() += kLightMarginM;
  light.x0 = static_cast<float>(lo.x());
  light.y0 = static_cast<float>(lo.y());
  light.inv_cell = static_cast<float>(1.0 / kLightCellM);
  light.nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / kLightCellM));
  light.ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / kLightCellM));
  if (static_cast<double>(light.nx) * light.ny > 4e7) {
    throw DataError(env.file, 0, 0, "rooms", "floor plan too large for the camera renderer");
  }
  light.cells.resize(static_cast<size_t>(light.nx) * static_cast<size_t>(light.ny));
  for (int j = 0; j < light.ny; ++j) {
    for (int i = 0; i < light.nx; ++i) {
      const Eigen::Vector2d p(lo.x() + (i + 0.5) * kLightCellM, lo.y() + (j + 0.5) * kLightCellM);
      const double l = std::clamp(env.LightingAt(p, options.conditions), 0.0, 1.0);
      LightMap::Cell& cell = light.cells[static_cast<size_t>(j) * light.nx + i];
      // Irradiance over 255: the textures' albedo is in 0..255.
      cell.irradiance = static_cast<float>(std::pow(l, options.params.light_gamma) / 255.0);
      const double level = std::clamp(env.TextureAt(p), 0.0, 1.0);
      auto it = std::find(light.levels.begin(), light.levels.end(), level);
      if (it == light.levels.end()) it = light.levels.insert(light.levels.end(), level);
      cell.level = static_cast<int>(it - light.levels.begin());
    }
  }
}

void StereoRenderer::Impl::BuildRays() {
  const int w = camera.width, h = camera.height;
  const double texel = options.params.texel_m;
  rays.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  std::vector<cv::Vec3f> r(rays.size());
  std::vector<float> angle(rays.size());
  if (camera.model == vo::CameraModel::kPinhole) {
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const double x = (u - camera.cx) / camera.fx, y = (v - camera.cy) / camera.fy;
        const double norm = std::sqrt(1.0 + x * x + y * y);
        const size_t i = static_cast<size_t>(v) * w + u;
        r[i] = cv::Vec3f(static_cast<float>(x / norm), static_cast<float>(y / norm),
                         static_cast<float>(1.0 / norm));
        angle[i] = static_cast<float>(std::pow(1.0 / norm, 1.5) / camera.fx);
        rays[i].bin = u;
      }
    }
    bins.resize(static_cast<size_t>(w));
    for (int u = 0; u < w; ++u) {
      const double x = (u - camera.cx) / camera.fx;
      bins[static_cast<size_t>(u)] = Eigen::Vector2f(static_cast<float>(1.0 / std::hypot(1.0, x)),
                                                     static_cast<float>(-x / std::hypot(1.0, x)));
    }
  } else {
    std::vector<cv::Point2f> pixels(rays.size()), undistorted;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) pixels[static_cast<size_t>(v) * w + u] = cv::Point2f(u, v);
    }
    const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
    const cv::Vec4d d(camera.fisheye_k[0], camera.fisheye_k[1], camera.fisheye_k[2],
                      camera.fisheye_k[3]);
    cv::fisheye::undistortPoints(pixels, undistorted, k, d);
    // Pixels whose ray does not project back onto them (beyond the model's field of
    // view, or 90 deg from the axis) see nothing: they stay black.
    double az_min = 1e300, az_max = -1e300;
    std::vector<double> az(rays.size());
    std::vector<bool> valid(rays.size(), false);
    for (size_t i = 0; i < rays.size(); ++i) {
      const double x = undistorted[i].x, y = undistorted[i].y;
      const double norm = std::sqrt(1.0 + x * x + y * y);
      r[i] = cv::Vec3f(0.0f, 0.0f, 1.0f);
      angle[i] = static_cast<float>(1.0 / camera.fx);
      az[i] = 0.0;
      if (!Finite(norm)) continue;
      const cv::Vec3f ray(static_cast<float>(x / norm), static_cast<float>(y / norm),
                          static_cast<float>(1.0 / norm));
      float pu, pv;
      if (!ProjectFisheye(camera, ray, &pu, &pv) ||
          std::hypot(pu - pixels[i].x, pv - pixels[i].y) > 0.5f) {
        continue;
      }
      valid[i] = true;
      r[i] = ray;
      az[i] = std::atan2(x, 1.0);
      az_min = std::min(az_min, az[i]);
      az_max = std::max(az_max, az[i]);
    }
    if (!(az_max >= az_min)) {
      throw DataError("", 0, 0, "camera", "the fisheye model gives no valid pixel ray");
    }
    const double step = 0.25 / camera.fx;
    const int n_bins = static_cast<int>(std::ceil((az_max - az_min) / step)) + 1;
    bins.resize(static_cast<size_t>(n_bins));
    for (int b = 0; b < n_bins; ++b) {
      const double a = az_min + b * step;
      bins[static_cast<size_t>(b)] =
          Eigen::Vector2f(static_cast<float>(std::cos(a)), static_cast<float>(-std::sin(a)));
    }
    for (size_t i = 0; i < rays.size(); ++i) {
      rays[i].bin = valid[i] ? std::clamp(static_cast<int>(std::lround((az[i] - az_min) / step)), 0,
                                          n_bins - 1)
                             : -1;
    }
  }
  // Flow coefficients. A static point P (camera frame) moves by dP/dt = -V - Omega x P
  // with V = (0, 0, v), Omega = (0, -w, 0): dP/dt = (w Pz, 0, -v - w Px). Pinhole:
  //   du/dt = fx ((1 + x^2) w + x v / z),  dv/dt = fy (x y w + y v / z);
  // fisheye: J(P) dP/dt with the projection's Jacobian J(P) = J(r) / range, r the unit ray
  // and range = z / r_z (central differences of ProjectFisheye at r).
  const size_t n_px = rays.size();
  flow_au.assign(n_px, 0.0f);
  flow_av.assign(n_px, 0.0f);
  flow_bu.assign(n_px, 0.0f);
  flow_bv.assign(n_px, 0.0f);
  for (size_t i = 0; i < n_px; ++i) {
    if (rays[i].bin < 0) continue;
    if (camera.model == vo::CameraModel::kPinhole) {
      const double x = r[i][0] / r[i][2], y = r[i][1] / r[i][2];
      flow_au[i] = static_cast<float>(camera.fx * (1.0 + x * x));
      flow_bu[i] = static_cast<float>(camera.fx * x);
      flow_av[i] = static_cast<float>(camera.fy * x * y);
      flow_bv[i] = static_cast<float>(camera.fy * y);
      continue;
    }
    const float eps = 1e-4f;
    const cv::Vec3f ex(eps, 0, 0), ez(0, 0, eps);
    float u[4], v[4];
    if (!ProjectFisheye(camera, r[i] + ex, &u[0], &v[0]) ||
        !ProjectFisheye(camera, r[i] - ex, &u[1], &v[1]) ||
        !ProjectFisheye(camera, r[i] + ez, &u[2], &v[2]) ||
        !ProjectFisheye(camera, r[i] - ez, &u[3], &v[3])) {
      continue;
    }
    const float jux = (u[0] - u[1]) / (2 * eps), jvx = (v[0] - v[1]) / (2 * eps);
    const float juz = (u[2] - u[3]) / (2 * eps), jvz = (v[2] - v[3]) / (2 * eps);
    // du = (jux w Pz + juz (-v - w Px)) / range, Pz = range r_z, 1 / range = r_z / z.
    flow_au[i] = jux * r[i][2] - juz * r[i][0];
    flow_bu[i] = -juz * r[i][2];
    flow_av[i] = jvx * r[i][2] - jvz * r[i][0];
    flow_bv[i] = -jvz * r[i][2];
  }
  const double up = ceiling - cam_h;
  for (size_t i = 0; i < rays.size(); ++i) {
    const double x = r[i][0], y = r[i][1], z = r[i][2];
    const double rho = std::max(1e-9, std::sqrt(x * x + z * z));
    PixelRay& p = rays[i];
    p.slope = static_cast<float>(-y / rho);
    p.depth_per_t = static_cast<float>(z / rho);
    p.lam_wall = static_cast<float>(std::log2(angle[i] / rho / texel));
    // Floor (y > 0, looking down) or ceiling: range along the ray and incidence.
    const double drop = y > 0.0 ? cam_h : up;
    const double range = std::min<double>(kMaxRangeM, drop / std::max(1e-9, std::abs(y)));
    p.t_fc = static_cast<float>(range * rho);
    p.lam_fc =
        static_cast<float>(std::log2(angle[i] * range / texel) + 0.5 * std::log2(range / drop));
  }
}

StereoRenderer::StereoRenderer(const Environment& environment,
                               const vo::StereoCamera& camera,
                               const RenderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!camera.IsValid(&error)) throw DataError("", 0, 0, "camera", error);
  if (!options.IsValid(&error)) throw DataError("", 0, 0, "render options", error);
  if (environment.rooms.empty()) {
    throw DataError(environment.file, 0, 0, "rooms", "the camera renderer needs at least one room");
  }
  if (!Finite(environment.ceiling_m) || !(camera.height_m < environment.ceiling_m)) {
    std::ostringstream why;
    why << "camera height " << camera.height_m << " m must be under the ceiling ("
        << environment.ceiling_m << " m)";
    throw DataError(environment.file, 0, 0, "ceiling_m", why.str());
  }
  for (size_t i = 0; i < environment.walls.size(); ++i) {
    const Wall& w = environment.walls[i];
    if (!w.a.allFinite() || !w.b.allFinite() || !Finite(w.height_m) || !Finite(w.thickness_m)) {
      throw DataError(environment.file, 0, 0, "walls[" + std::to_string(i) + "]",
                      "wall coordinates must be finite");
    }
  }
  Impl& m = *impl_;
  m.camera = camera;
  m.options = options;
  m.cam_h = static_cast<float>(camera.height_m);
  m.ceiling = static_cast<float>(environment.ceiling_m);
  m.BuildFaces(environment);
  m.BuildLightMap(environment);
  const RenderParams& p = options.params;
  for (int c = 0; c < 3; ++c) {
    const internal::TextureLayers layers =
        internal::MakeTextureLayers(static_cast<SurfaceClass>(c), p.tile_texels, p.texel_m,
                                    p.detail_gain, Mix64(options.texture_seed + 17 * c));
    for (double level : m.light.levels) {
      m.textures[static_cast<size_t>(c)].push_back(internal::MakePyramid(layers, level));
    }
  }
  std::mt19937_64 rng(Mix64(options.texture_seed ^ 0xf1002ULL));
  std::uniform_real_distribution<float> offset(0.0f, static_cast<float>(p.tile_texels));
  m.floor_off[0] = offset(rng);
  m.floor_off[1] = offset(rng);
  m.ceiling_off[0] = offset(rng);
  m.ceiling_off[1] = offset(rng);
  m.BuildRays();
}

StereoRenderer::~StereoRenderer() = default;
StereoRenderer::StereoRenderer(StereoRenderer&&) noexcept = default;
StereoRenderer& StereoRenderer::operator=(StereoRenderer&&) noexcept = default;

const vo::StereoCamera& StereoRenderer::camera() const { return impl_->camera; }
const RenderOptions& StereoRenderer::options() const { return impl_->options; }

void StereoRenderer::Impl::Raw(const Eigen::Vector2d& o,
                               double yaw,
                               cv::Mat* radiance,
                               cv::Mat* depth) const {
  const int w = camera.width, h = camera.height;
  const size_t n_bins = bins.size();
  const float c = static_cast<float>(std::cos(yaw)), s = static_cast<float>(std::sin(yaw));
  const float ox = static_cast<float>(o.x()), oy = static_cast<float>(o.y());
  const float inv_texel = 1.0f / static_cast<float>(options.params.texel_m);
  Scratch& scratch = ThreadScratch();
  std::vector<Hit>& hits = scratch.hits;
  std::vector<int>& counts = scratch.counts;
  std::vector<Eigen::Vector2f>& dirs = scratch.dirs;
  hits.resize(n_bins * kMaxHits);
  counts.assign(n_bins, 0);
  dirs.resize(n_bins);
  for (size_t b = 0; b < n_bins; ++b) {
    const float dx = c * bins[b].x() - s * bins[b].y(), dy = s * bins[b].x() + c * bins[b].y();
    dirs[b] = Eigen::Vector2f(dx, dy);
    Hit* hs = &hits[b * kMaxHits];
    int n = 0;
    for (size_t fi = 0; fi < faces.size(); ++fi) {
      const Face& f = faces[fi];
      const float facing = dx * f.nx + dy * f.ny;
      if (facing >= 0.0f) continue;
      const float den = dx * f.ey - dy * f.ex;
      if (std::abs(den) < 1e-12f) continue;
      const float wx = f.p0x - ox, wy = f.p0y - oy;
      const float t = (wx * f.ey - wy * f.ex) / den;
      const float u = (wx * dy - wy * dx) / den;
      if (!(t > kMinHitM) || u < 0.0f || u > 1.0f) continue;
      if (n == kMaxHits && t >= hs[n - 1].t) continue;
      int k = n < kMaxHits ? n++ : n - 1;
      while (k > 0 && hs[k - 1].t > t) {
        hs[k] = hs[k - 1];
        --k;
      }
      Hit& hit = hs[k];
      hit.t = t;
      hit.top = f.top;
      hit.s_tex = u * f.length * inv_texel + f.s_off;
      hit.z_off = f.z_off;
      // Mip: log2(t / sqrt(cos incidence)) (+ the pixel's part, which has the texel).
      hit.lam = std::log2(t) - 0.5f * std::log2(std::max(-facing, 0.05f));
      hit.nx = f.nx;
      hit.ny = f.ny;
    }
    int kept = n;
    for (int k = 0; k < n; ++k) {
      if (hs[k].top >= ceiling - 1e-4f) {
        kept = k + 1;
        break;
      }
    }
    counts[b] = kept;
    for (int k = 0; k < kept; ++k) {
      Hit& hit = hs[k];
      const float px = ox + hit.t * dx + kFaceOffsetM * hit.nx;
      const float py = oy + hit.t * dy + kFaceOffsetM * hit.ny;
      light.At(px, py, &hit.light, &hit.level);
    }
  }

  radiance->create(h, w, CV_32F);
  depth->create(h, w, CV_32F);
  const TexturePyramid* wall = textures[static_cast<size_t>(SurfaceClass::kWall)].data();
  const TexturePyramid* floor = textures[static_cast<size_t>(SurfaceClass::kFloor)].data();
  const TexturePyramid* ceil = textures[static_cast<size_t>(SurfaceClass::kCeiling)].data();
  for (int v = 0; v < h; ++v) {
    float* rad = radiance->ptr<float>(v);
    float* dep = depth->ptr<float>(v);
    const PixelRay* row = &rays[static_cast<size_t>(v) * w];
    for (int u = 0; u < w; ++u) {
      const PixelRay& r = row[u];
      if (r.bin < 0) {  // outside the fisheye's field of view
        rad[u] = 0.0f;
        dep[u] = 0.0f;
        continue;
      }
      const Hit* hs = &hits[static_cast<size_t>(r.bin) * kMaxHits];
      const int n = counts[static_cast<size_t>(r.bin)];
      int k = 0;
      float z = 0.0f;
      for (; k < n; ++k) {
        z = cam_h + r.slope * hs[k].t;
        if (z >= 0.0f && z <= hs[k].top) break;
      }
      float albedo, irr, t;
      if (k < n) {
        const Hit& hit = hs[k];
        t = hit.t;
        irr = hit.light;
        albedo = wall[hit.level].Sample(hit.s_tex, z * inv_texel + hit.z_off, hit.lam + r.lam_wall);
      } else {
        t = r.t_fc;
        const Eigen::Vector2f& d = dirs[static_cast<size_t>(r.bin)];
        const float px = ox + t * d.x(), py = oy + t * d.y();
        int level;
        light.At(px, py, &irr, &level);
        if (r.slope < 0.0f) {
          albedo = floor[level].Sample(px * inv_texel + floor_off[0], py * inv_texel + floor_off[1],
                                       r.lam_fc);
        } else {
          albedo = ceil[level].Sample(px * inv_texel + ceiling_off[0],
                                      py * inv_texel + ceiling_off[1], r.lam_fc);
        }
      }
      rad[u] = albedo * irr;
      dep[u] = t * r.depth_per_t;
    }
  }
}

CameraView StereoRenderer::RenderView(double x, double y, double yaw, bool right) const {
  if (!Finite(x) || !Finite(y) || !Finite(yaw) || std::abs(x) > internal::kMaxCoordinateM ||
      std::abs(y) > internal::kMaxCoordinateM) {
    throw DataError("", 0, 0, "camera pose", "pose must be finite, |x|, |y| <= 1e4 m");
  }
  const Eigen::Rotation2Dd r(yaw);
  Eigen::Vector2d o(x, y);
  if (right) o += r * Eigen::Vector2d(0.0, -impl_->camera.baseline_m);
  CameraView view;
  impl_->Raw(o, yaw, &view.radiance, &view.depth);
  return view;
}

}  // namespace rovar::sim
