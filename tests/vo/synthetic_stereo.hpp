#pragma once
// A small synthetic stereo generator for the front-end tests and bench/vo_bench.cpp
// (independent of the simulator's renderer, rovar/sim/camera_render.hpp): a textured
// box room ray cast per pixel (inverse mapping) through the pinhole or Kannala-Brandt
// model of rovar/vo/camera.hpp, the right image from the baseline.
//
// World frame: x-y the floor plane (z = 0), z up; the room is the box
// [x_min, x_max] x [y_min, y_max] x [0, z_max] in metres, seen from inside. The texture
// is procedural (hash noise, fixed by the seed): a smooth shading everywhere plus
// "posters" of blocky multi-scale detail on part of each wall, floor and ceiling tile, so
// that ORB finds a realistic, uneven spread of corners rather than noise everywhere.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "rovar/vo/camera.hpp"

namespace rovar::testing {

struct SyntheticRoom {
  double x_min = -4.0, x_max = 5.0;  // m
  double y_min = -3.5, y_max = 3.5;  // m
  double z_max = 3.0;                // ceiling height, m
  uint64_t seed = 7;
  double contrast = 1.0;         // 0: blank walls (no features), 1: full texture
  double brightness = 1.0;       // scales the grey levels (0 = black)
  double poster_density = 0.75;  // fraction of 0.6 m tiles carrying detail
  double noise_sigma = 1.5;      // sensor noise, grey levels (per pixel, per frame)
  int supersample = 1;           // rays per pixel per axis (anti-aliasing)
};

namespace synthetic_detail {

inline uint64_t Mix(uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline double Hash01(uint64_t seed, int plane, int64_t i, int64_t j, int layer) {
  uint64_t h =
      Mix(seed ^ (static_cast<uint64_t>(plane) << 56) ^ (static_cast<uint64_t>(layer) << 48));
  h = Mix(h ^ static_cast<uint64_t>(i));
  h = Mix(h ^ static_cast<uint64_t>(j));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// Smooth value noise (bilinear) with cells of `cell` metres, in [0, 1].
inline double Smooth(uint64_t seed, int plane, double u, double v, double cell, int layer) {
  const double fu = u / cell, fv = v / cell;
  const double iu = std::floor(fu), iv = std::floor(fv);
  const double a = fu - iu, b = fv - iv;
  const int64_t i = static_cast<int64_t>(iu), j = static_cast<int64_t>(iv);
  const double h00 = Hash01(seed, plane, i, j, layer), h10 = Hash01(seed, plane, i + 1, j, layer);
  const double h01 = Hash01(seed, plane, i, j + 1, layer);
  const double h11 = Hash01(seed, plane, i + 1, j + 1, layer);
  return (1 - b) * ((1 - a) * h00 + a * h10) + b * ((1 - a) * h01 + a * h11);
}

inline double Blocky(uint64_t seed, int plane, double u, double v, double cell, int layer) {
  return Hash01(seed, plane, static_cast<int64_t>(std::floor(u / cell)),
                static_cast<int64_t>(std::floor(v / cell)), layer);
}

}  // namespace synthetic_detail

// Grey level (0..255 before brightness) of the surface `plane` (0..5: x_min, x_max,
// y_min, y_max, floor, ceiling) at surface coordinates (u, v) in metres.
inline double RoomTexture(const SyntheticRoom& room, int plane, double u, double v) {
  using namespace synthetic_detail;
  const double shade = 40.0 * (Smooth(room.seed, plane, u, v, 1.7, 0) - 0.5);
  double detail = 0.0;
  const double tile = 0.6;
  const double tu = u / tile - std::floor(u / tile), tv = v / tile - std::floor(v / tile);
  const bool inside = tu > 0.08 && tu < 0.92 && tv > 0.08 && tv < 0.92;
  if (inside && Blocky(room.seed, plane, u, v, tile, 1) < room.poster_density) {
    const double scale = 0.5 + Blocky(room.seed, plane, u, v, tile, 2);  // per-poster scale
    detail = 90.0 * (Blocky(room.seed, plane, u + 0.013, v, 0.09 * scale, 3) - 0.5) +
             45.0 * (Blocky(room.seed, plane, u, v + 0.007, 0.035 * scale, 4) - 0.5);
  }
  return 128.0 + room.contrast * (shade + detail);
}

// Unit ray direction in the camera frame of pixel (u, v) under the camera's model.
inline Eigen::Vector3d PixelRay(const vo::StereoCamera& camera, double u, double v) {
  const double mx = (u - camera.cx) / camera.fx, my = (v - camera.cy) / camera.fy;
  if (camera.model == vo::CameraModel::kPinhole) return Eigen::Vector3d(mx, my, 1.0).normalized();
  const double theta_d = std::hypot(mx, my);
  if (theta_d < 1e-12) return Eigen::Vector3d::UnitZ();
  const Eigen::Vector4d& k = camera.fisheye_k;
  double theta = theta_d;  // Newton on theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8) = theta_d
  for (int it = 0; it < 20; ++it) {
    const double t2 = theta * theta;
    const double f = theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - theta_d;
    const double df = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
    theta -= f / df;
  }
  const double s = std::sin(theta) / theta_d;
  return Eigen::Vector3d(mx * s, my * s, std::cos(theta));
}

// Renders a camera of the given model in the room; the per-pixel rays are computed once.
class SyntheticStereo {
 public:
  SyntheticStereo(const SyntheticRoom& room, const vo::StereoCamera& camera)
      : room_(room), camera_(camera) {
    const int ss = std::max(1, room_.supersample);
    rays_.reserve(static_cast<size_t>(camera_.width) * camera_.height * ss * ss);
    for (int r = 0; r < camera_.height; ++r) {
      for (int c = 0; c < camera_.width; ++c) {
        for (int sy = 0; sy < ss; ++sy) {
          for (int sx = 0; sx < ss; ++sx) {
            rays_.push_back(
                PixelRay(camera_, c + (sx + 0.5) / ss - 0.5, r + (sy + 0.5) / ss - 0.5));
          }
        }
      }
    }
  }

  SyntheticRoom& room() { return room_; }
  const vo::StereoCamera& camera() const { return camera_; }

  // One view at pose T_w_c (camera frame of camera.hpp) as an 8-bit image; `depth`
  // (optional, CV_32FC1) gets the depth along the optical axis (pinhole) or the ray length
  // (fisheye) in metres. `noise_seed` varies the sensor noise between frames.
  void RenderView(const Eigen::Isometry3d& T_w_c,
                  uint64_t noise_seed,
                  cv::Mat* image,
                  cv::Mat* depth = nullptr) const {
    const int ss = std::max(1, room_.supersample);
    cv::Mat_<float> grey(camera_.height, camera_.width);
    if (depth != nullptr) depth->create(camera_.height, camera_.width, CV_32FC1);
    const Eigen::Matrix3d R = T_w_c.linear();
    const Eigen::Vector3d o = T_w_c.translation();
    const double lo[3] = {room_.x_min, room_.y_min, 0.0};
    const double hi[3] = {room_.x_max, room_.y_max, room_.z_max};
    const bool pinhole = camera_.model == vo::CameraModel::kPinhole;
    size_t k = 0;
    for (int r = 0; r < camera_.height; ++r) {
      for (int c = 0; c < camera_.width; ++c) {
        double sum = 0.0, z_sum = 0.0;
        for (int s = 0; s < ss * ss; ++s, ++k) {
          const Eigen::Vector3d& d_c = rays_[k];
          const Eigen::Vector3d d = R * d_c;
          double t_hit = 1e30;
          int axis = 0;
          for (int a = 0; a < 3; ++a) {
            if (std::abs(d[a]) < 1e-12) continue;
            const double t = ((d[a] > 0 ? hi[a] : lo[a]) - o[a]) / d[a];
            if (t > 0 && t < t_hit) t_hit = t, axis = a;
          }
          const Eigen::Vector3d p = o + t_hit * d;
          const int plane = 2 * axis + (d[axis] > 0 ? 1 : 0);
          const double su = axis == 0 ? p.y() : p.x(), sv = axis == 2 ? p.y() : p.z();
          sum += RoomTexture(room_, plane, su, sv);
          z_sum += pinhole ? t_hit * d_c.z() : t_hit;
        }
        grey(r, c) = static_cast<float>(sum / (ss * ss));
        if (depth != nullptr) depth->at<float>(r, c) = static_cast<float>(z_sum / (ss * ss));
      }
    }
    cv::GaussianBlur(grey, grey, cv::Size(3, 3), 0.6);  // optics
    if (room_.noise_sigma > 0.0) {
      cv::Mat_<float> noise(grey.size());
      cv::RNG rng(noise_seed * 2654435761ULL + 1);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, room_.noise_sigma);
      grey += noise;
    }
    grey.convertTo(*image, CV_8UC1, room_.brightness);
  }

  // The left and right images for a body at (x, y, yaw) on the floor (camera.hpp frames).
  void Render(double x,
              double y,
              double yaw,
              uint64_t frame,
              cv::Mat* left,
              cv::Mat* right,
              cv::Mat* depth_left = nullptr) const {
    const Eigen::Isometry3d T_w_l = vo::WorldFromLeftCamera(x, y, yaw, camera_);
    Eigen::Isometry3d T_l_r = Eigen::Isometry3d::Identity();
    T_l_r.translation() = Eigen::Vector3d(camera_.baseline_m, 0.0, 0.0);
    RenderView(T_w_l, 2 * frame, left, depth_left);
    if (right != nullptr) RenderView(T_w_l * T_l_r, 2 * frame + 1, right);
  }

 private:
  SyntheticRoom room_;
  vo::StereoCamera camera_;
  std::vector<Eigen::Vector3d> rays_;  // camera frame, per pixel and subsample
};

}  // namespace rovar::testing
