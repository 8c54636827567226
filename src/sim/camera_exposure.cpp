// Image formation of the camera renderer (camera_render.hpp; the model, steps 5-8, is
// described in camera_render.cpp): auto exposure, motion blur, lens blur, sensor noise.

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "camera_render_internal.hpp"
#include "rovar/error.hpp"
#include "rovar/sim/camera_render.hpp"

namespace rovar::sim {
namespace {

using internal::Bilinear;
using internal::Finite;
using internal::kMaxCoordinateM;
using internal::kMinStreak2;
using internal::Mix64;
using internal::PixelRay;
using internal::Scratch;
using internal::ThreadScratch;

// A fixed table of standard normal deviates; a frame's noise reads it from a random
// offset per row (with a random sign), which is as good as fresh draws for the images
// and about ten times faster.
constexpr int kNoiseTableBits = 18;
const std::vector<float>& NormalTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(size_t{1} << kNoiseTableBits);
    std::mt19937_64 rng(0x6e6f697365ULL);
    std::normal_distribution<float> normal(0.0f, 1.0f);
    for (float& v : t) v = normal(rng);
    return t;
  }();
  return table;
}

}  // namespace

float StereoRenderer::Impl::Blur(const cv::Mat& sharp,
                                 const cv::Mat& depth,
                                 double v_mps,
                                 double w_rps,
                                 double exposure_s,
                                 cv::Mat* out) const {
  const int w = camera.width, h = camera.height;
  out->create(h, w, CV_32F);
  CHECK(sharp.isContinuous()) << "radiance must be continuous";
  const float ve = static_cast<float>(v_mps * exposure_s);
  const float we = static_cast<float>(w_rps * exposure_s);
  const int max_samples = options.params.max_blur_samples;
  const float u_max = static_cast<float>(w) - 1.001f, v_max = static_cast<float>(h) - 1.001f;
  const float* data = sharp.ptr<float>(0);
  const size_t stride = static_cast<size_t>(w);
  // spread[n]: the span of the n sample points as a fraction of the streak.
  std::vector<float> spread(static_cast<size_t>(max_samples) + 1, 0.0f);
  for (int n = 2; n <= max_samples; ++n) {
    spread[static_cast<size_t>(n)] = static_cast<float>((n - 1.0) / std::sqrt(n * n - 1.0));
  }
  std::vector<float> du(stride), dv(stride), len2(stride);
  float longest2 = 0.0f;
  for (int v = 0; v < h; ++v) {
    const float* src = sharp.ptr<float>(v);
    const float* dep = depth.ptr<float>(v);
    float* dst = out->ptr<float>(v);
    // The streak of every pixel of the row (a loop the compiler vectorises).
    const size_t row = static_cast<size_t>(v) * stride;
    const float* au = &flow_au[row];
    const float* av = &flow_av[row];
    const float* bu = &flow_bu[row];
    const float* bv = &flow_bv[row];
    for (size_t u = 0; u < stride; ++u) {
      const float inv_z = 1.0f / std::max(dep[u], 1e-3f);
      du[u] = we * au[u] + ve * bu[u] * inv_z;
      dv[u] = we * av[u] + ve * bv[u] * inv_z;
      len2[u] = du[u] * du[u] + dv[u] * dv[u];
    }
    for (size_t u = 0; u < stride; ++u) {
      longest2 = std::max(longest2, len2[u]);
      if (len2[u] < kMinStreak2) {
        dst[u] = src[u];
        continue;
      }
      // n samples at the midpoints of n equal parts of the streak, spread by
      // n / sqrt(n^2 - 1) so that their variance is the streak's (L^2 / 12): two samples
      // serve streaks up to 3 px. The ends are clamped into the image (the segment stays
      // inside: the image is convex).
      const float len = std::sqrt(len2[u]);
      const int n = std::clamp(1 + static_cast<int>(len * (1.0f / 1.5f)), 2, max_samples);
      const float half = 0.5f * spread[static_cast<size_t>(n)];
      const float uf = static_cast<float>(u), vf = static_cast<float>(v);
      const float u0 = std::clamp(uf - half * du[u], 0.0f, u_max);
      const float v0 = std::clamp(vf - half * dv[u], 0.0f, v_max);
      const float u1 = std::clamp(uf + half * du[u], 0.0f, u_max);
      const float v1 = std::clamp(vf + half * dv[u], 0.0f, v_max);
      if (n == 2) {
        dst[u] = 0.5f * (Bilinear(data, stride, u0, v0) + Bilinear(data, stride, u1, v1));
        continue;
      }
      const float step = 1.0f / static_cast<float>(n - 1);
      const float su = (u1 - u0) * step, sv = (v1 - v0) * step;
      float sum = 0.0f;
      for (int k = 0; k < n; ++k) {
        sum += Bilinear(data, stride, u0 + static_cast<float>(k) * su,
                        v0 + static_cast<float>(k) * sv);
      }
      dst[u] = sum / static_cast<float>(n);
    }
  }
  return std::sqrt(longest2);
}

cv::Mat StereoRenderer::Impl::Sensor(const cv::Mat& radiance,
                                     double exposure_ms,
                                     double gain,
                                     uint64_t seed) const {
  const RenderParams& p = options.params;
  const int w = camera.width, h = camera.height;
  const std::vector<float>& table = NormalTable();
  const uint64_t mask = (uint64_t{1} << kNoiseTableBits) - 1;
  uint64_t state = seed;
  const float to_e = static_cast<float>(p.electrons_per_ms * exposure_ms);
  const float to_dn = static_cast<float>(gain * 255.0 / p.full_well_e);
  const float read2 = static_cast<float>(p.read_noise_e * p.read_noise_e);
  cv::Mat out(h, w, CV_8U);
  for (int v = 0; v < h; ++v) {
    const float* rad = radiance.ptr<float>(v);
    uchar* dst = out.ptr<uchar>(v);
    if (!options.sensor_noise) {
      for (int u = 0; u < w; ++u) dst[u] = cv::saturate_cast<uchar>(rad[u] * to_e * to_dn);
      continue;
    }
    state = Mix64(state);
    const uint64_t start = state & mask;
    const float sign = (state >> 63) != 0 ? -1.0f : 1.0f;
    for (int u = 0; u < w; ++u) {
      const float n = sign * table[(start + static_cast<uint64_t>(u)) & mask];
      float e = std::max(0.0f, rad[u]) * to_e;
      e += std::sqrt(e + read2) * n;
      dst[u] = cv::saturate_cast<uchar>(e * to_dn);
    }
  }
  return out;
}

StereoFrame StereoRenderer::Render(const VoTruth& truth, int64_t frame_index) const {
  if (!Finite(truth.x) || !Finite(truth.y) || !Finite(truth.yaw) || !Finite(truth.speed_mps) ||
      !Finite(truth.yaw_rate_rps) || std::abs(truth.x) > kMaxCoordinateM ||
      std::abs(truth.y) > kMaxCoordinateM) {
    std::ostringstream why;
    why << "frame " << frame_index
        << ": pose and motion must be finite, |x|, |y| <= " << kMaxCoordinateM << " m (x "
        << truth.x << ", y " << truth.y << ", yaw " << truth.yaw << ", speed " << truth.speed_mps
        << ", yaw rate " << truth.yaw_rate_rps << ")";
    throw DataError("", 0, 0, "camera truth", why.str());
  }
  const Impl& m = *impl_;
  const RenderParams& p = m.options.params;
  StereoFrame frame;
  frame.index = frame_index;
  frame.truth = truth;
  const Eigen::Rotation2Dd rot(truth.yaw);
  const Eigen::Vector2d o_left(truth.x, truth.y);
  const Eigen::Vector2d o_right = o_left + rot * Eigen::Vector2d(0.0, -m.camera.baseline_m);
  Scratch& scratch = ThreadScratch();
  cv::Mat* rad = scratch.radiance;
  cv::Mat* dep = scratch.depth;
  m.Raw(o_left, truth.yaw, &rad[0], &dep[0]);
  m.Raw(o_right, truth.yaw, &rad[1], &dep[1]);

  // Auto exposure on the left image: the exposure x gain product whose clipped image
  // (1/16 subsample, noise-free) has the target mean, found by bisection in log space;
  // then exposure first, gain second.
  std::vector<float>& samples = scratch.samples;
  samples.clear();
  for (int v = 2; v < rad[0].rows; v += 4) {
    const float* row = rad[0].ptr<float>(v);
    const PixelRay* rays_row = &m.rays[static_cast<size_t>(v) * rad[0].cols];
    for (int u = 2; u < rad[0].cols; u += 4) {
      if (rays_row[u].bin >= 0) samples.push_back(row[u]);
    }
  }
  const double dn_per_ms = p.electrons_per_ms * 255.0 / p.full_well_e;  // per unit radiance
  auto clipped_mean = [&](double product) {
    const float k = static_cast<float>(dn_per_ms * product);
    double sum = 0.0;
    for (const float r : samples) sum += std::min(255.0f, k * r);
    return sum / static_cast<double>(std::max<size_t>(1, samples.size()));
  };
  const double max_product = p.max_exposure_ms * p.max_gain;
  double product = max_product;
  if (clipped_mean(max_product) > p.target_mean_dn) {
    double lo = std::log(p.min_exposure_ms), hi = std::log(max_product);
    if (clipped_mean(p.min_exposure_ms) >= p.target_mean_dn) hi = lo;
    for (int it = 0; it < 24 && hi - lo > 1e-3; ++it) {
      const double mid = 0.5 * (lo + hi);
      (clipped_mean(std::exp(mid)) < p.target_mean_dn ? lo : hi) = mid;
    }
    product = std::exp(hi);
  }
  frame.exposure_ms = std::clamp(product, p.min_exposure_ms, p.max_exposure_ms);
  frame.gain = std::clamp(product / frame.exposure_ms, 1.0, p.max_gain);

  cv::Mat* images[2] = {&frame.left, &frame.right};
  for (int side = 0; side < 2; ++side) {
    cv::Mat img = rad[side];
    if (m.options.motion_blur && (truth.speed_mps != 0.0 || truth.yaw_rate_rps != 0.0)) {
      const double v = truth.speed_mps + (side == 1 ? truth.yaw_rate_rps * m.camera.baseline_m : 0);
      const float longest =
          m.Blur(img, dep[side], v, truth.yaw_rate_rps, 1e-3 * frame.exposure_ms, &scratch.blurred);
      if (side == 0) frame.max_blur_px = longest;
      img = scratch.blurred;
    }
    if (p.optics_sigma_px > 0.05) {
      const int k = std::max(3, 2 * static_cast<int>(std::ceil(2.0 * p.optics_sigma_px)) + 1);
      cv::GaussianBlur(img, img, cv::Size(k, k), p.optics_sigma_px, p.optics_sigma_px,
                       cv::BORDER_REPLICATE);
    }
    const uint64_t seed =
        Mix64(m.options.noise_seed ^ Mix64(static_cast<uint64_t>(frame_index) * 2 + side));
    *images[side] = m.Sensor(img, frame.exposure_ms, frame.gain, seed);
  }
  return frame;
}

}  // namespace rovar::sim
