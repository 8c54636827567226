#pragma once
// Procedural surface textures for the camera renderer (internal to src/sim; see
// camera_render.cpp). A texture is a periodic square tile in world units made of two
// layers, sampled in world coordinates so that a surface point looks the same from every
// view and from both cameras:
//   base:   albedo (0..1), smooth and low in contrast (few corners);
//   detail: zero-mean-ish, corner-rich (posters, tiles, blobs, fine noise), added as
//           albedo = base + texture_level * detail.
// The renderer builds one 8-bit albedo pyramid per (surface class, texture level present
// in the environment); a 2x2 box filter per level keeps the period exact, for mip-mapped
// lookups.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace rovar::sim::internal {

enum class SurfaceClass { kWall = 0, kFloor = 1, kCeiling = 2 };

// The two layers of a surface class's texture at level-0 resolution (CV_32F).
struct TextureLayers {
  cv::Mat base, detail;
  double texel_m = 0.0;
};

// A texture for one texture level: albedo = clamp(base + level * detail, 0.02, 0.98),
// stored as 8-bit (1/255 steps) with its mip pyramid.
struct TexturePyramid {
  std::vector<cv::Mat> levels;  // CV_8U, continuous, level l is (size >> l) squared
  int size = 0;                 // texels per period at level 0 (a power of two)

  // Filtered lookup of the albedo (0..255) at level-0 texel coordinates (tx, ty)
  // (texel centres at integers, wrapping with the period; |tx|, |ty| < 2^16) and mip
  // level lambda (log2 of the footprint in texels; clamped). Inline: it runs per pixel.
  float Sample(float tx, float ty, float lambda) const {
    if (!(lambda > 0.0f)) return Bilinear(0, tx, ty);
    if (lambda >= static_cast<float>(last_)) return Bilinear(last_, tx, ty);
    // "Brilinear": one level within a quarter of a level of it, a linear blend of the
    // two in between (continuous in lambda, half the lookups of trilinear).
    const int l0 = static_cast<int>(lambda);
    const float f = lambda - static_cast<float>(l0);
    if (f <= 0.25f) return Bilinear(l0, tx, ty);
    if (f >= 0.75f) return Bilinear(l0 + 1, tx, ty);
    const float a = Bilinear(l0, tx, ty);
    return a + 2.0f * (f - 0.25f) * (Bilinear(l0 + 1, tx, ty) - a);
  }

  // Fills the per-level lookup tables; call after `levels` is complete.
  void Finish();

 private:
  static constexpr int kMaxLevels = 16;
  // Added to coordinates so that they are positive (a multiple of every level's size).
  static constexpr float kShift = 65536.0f;
  int last_ = 0;
  const uchar* data_[kMaxLevels] = {};
  int mask_[kMaxLevels] = {};
  int shift_[kMaxLevels] = {};  // log2 of the level's size
  float scale_[kMaxLevels] = {};
  float offset_[kMaxLevels] = {};  // 0.5 scale - 0.5 + kShift

  // Bilinear lookup in level l; (tx, ty) in level-0 texels.
  float Bilinear(int l, float tx, float ty) const {
    const float x = tx * scale_[l] + offset_[l], y = ty * scale_[l] + offset_[l];
    const int ix = static_cast<int>(x), iy = static_cast<int>(y);
    const float ax = x - static_cast<float>(ix), ay = y - static_cast<float>(iy);
    const int mask = mask_[l];
    const int x0 = ix & mask, x1 = (ix + 1) & mask;
    const uchar* r0 = data_[l] + ((iy & mask) << shift_[l]);
    const uchar* r1 = data_[l] + (((iy + 1) & mask) << shift_[l]);
    const float v00 = r0[x0], v01 = r0[x1], v10 = r1[x0], v11 = r1[x1];
    const float top = v00 + ax * (v01 - v00), bottom = v10 + ax * (v11 - v10);
    return top + ay * (bottom - top);
  }
};

// Builds the layers of one surface class. `size` must be a power of two >= 16;
// `detail_gain` scales the detail layer; deterministic in `seed`.
TextureLayers MakeTextureLayers(
    SurfaceClass surface, int size, double texel_m, double detail_gain, uint64_t seed);

// The albedo pyramid of `layers` at one texture level (0..1).
TexturePyramid MakePyramid(const TextureLayers& layers, double level);

// SplitMix64: a portable 64-bit mixing function for seeds.
uint64_t Mix64(uint64_t x);

}  // namespace rovar::sim::internal
