#include "vo/stereo_matching.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace rovar::vo::internal {
namespace {

// Best and second-best distance of a candidate search.
struct BestTwo {
  int best = INT_MAX, second = INT_MAX, index = -1;
  void Offer(int distance, int i) {
    if (distance < best) {
      second = best, best = distance, index = i;
    } else if (distance < second) {
      second = distance;
    }
  }
  // Under the threshold and, when a second candidate exists, under ratio x second.
  bool Accept(int max_distance, double ratio) const {
    if (index < 0 || best > max_distance) return false;
    return second == INT_MAX || best < ratio * second;
  }
};

// SAD of the (2w+1)^2 windows centred at (ul, v) in left and (ur, v) in right (the
// caller keeps both windows inside the images).
int SadScalar(const cv::Mat& left, const cv::Mat& right, int ul, int ur, int v, int w) {
  int sum = 0;
  for (int dy = -w; dy <= w; ++dy) {
    const uint8_t* a = left.ptr<uint8_t>(v + dy) + ul - w;
    const uint8_t* b = right.ptr<uint8_t>(v + dy) + ur - w;
    for (int dx = 0; dx <= 2 * w; ++dx) sum += std::abs(static_cast<int>(a[dx]) - b[dx]);
  }
  return sum;
}

// SAD costs of the left window at (ul, v) against the right windows at ur = ul - d for
// d in [d0, d1] into cost[d - d0] (the caller keeps all windows inside the images).
// Uses SSE2 (psadbw on 16-byte rows) when the window is
// at most 16 px wide and the 16-byte loads stay inside the rows.
void SadAlongRow(
    const cv::Mat& left, const cv::Mat& right, int ul, int v, int w, int d0, int d1, int* cost) {
#if defined(__SSE2__)
  const int width = 2 * w + 1;
  // The right windows start at ul - d - w; the rightmost one is at d = d0.
  if (width <= 16 && ul - w + 16 <= left.cols && ul - d0 - w + 16 <= right.cols) {
    alignas(16) uint8_t mask_bytes[16];
    for (int k = 0; k < 16; ++k) mask_bytes[k] = k < width ? 0xFF : 0x00;
    const __m128i mask = _mm_load_si128(reinterpret_cast<const __m128i*>(mask_bytes));
    __m128i patch[31];
    for (int dy = -w; dy <= w; ++dy) {
      const uint8_t* a = left.ptr<uint8_t>(v + dy) + ul - w;
      patch[dy + w] = _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a)), mask);
    }
    for (int d = d0; d <= d1; ++d) {
      __m128i acc = _mm_setzero_si128();
      for (int dy = -w; dy <= w; ++dy) {
        const uint8_t* b = right.ptr<uint8_t>(v + dy) + ul - d - w;
        const __m128i row =
            _mm_and_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(b)), mask);
        acc = _mm_add_epi64(acc, _mm_sad_epu8(patch[dy + w], row));
      }
      cost[d - d0] = _mm_cvtsi128_si32(acc) + _mm_cvtsi128_si32(_mm_srli_si128(acc, 8));
    }
    return;
  }
#endif
  for (int d = d0; d <= d1; ++d) cost[d - d0] = SadScalar(left, right, ul, ul - d, v, w);
}

// The parabola vertex offset (in (-1, 1)) through costs at -1, 0, +1 around a minimum.
double ParabolaOffset(double c_m, double c_0, double c_p) {
  const double denom = c_m - 2.0 * c_0 + c_p;
  return denom > 0.0 ? std::clamp(0.5 * (c_m - c_p) / denom, -1.0, 1.0) : 0.0;
}

// Sub-pixel right column for the left pixel (ul, v) around the integer guess ur0,
// searching +-range px; false when the window leaves the image or the minimum is on the
// border of the search (no clear optimum).
bool RefineDisparity(const cv::Mat& left,
                     const cv::Mat& right,
                     int ul,
                     int v,
                     int ur0,
                     int range,
                     int w,
                     double* ur) {
  constexpr int kMaxRange = 30;
  range = std::min(range, kMaxRange);
  if (v - w < 0 || v + w >= left.rows || ul - w < 0 || ul + w >= left.cols) return false;
  if (ur0 - range - w - 1 < 0 || ur0 + range + w + 1 >= right.cols) return false;
  // cost[k] for ur = ur0 + range + 1 - k, i.e. disparity d = ul - ur ascending.
  int cost[2 * kMaxRange + 3];
  const int d0 = ul - (ur0 + range + 1), d1 = ul - (ur0 - range - 1);
  SadAlongRow(left, right, ul, v, w, d0, d1, cost);
  int best = INT_MAX, best_k = 0;
  for (int k = 1; k <= 2 * range + 1; ++k) {
    if (cost[k] < best) best = cost[k], best_k = k;
  }
  if (best_k == 1 || best_k == 2 * range + 1) return false;
  const double d = d0 + best_k + ParabolaOffset(cost[best_k - 1], cost[best_k], cost[best_k + 1]);
  *ur = ul - d;
  return true;
}

}  // namespace

int Hamming256(const uint8_t* a, const uint8_t* b) {
  uint64_t x[4], y[4];
  std::memcpy(x, a, 32);
  std::memcpy(y, b, 32);
  return __builtin_popcountll(x[0] ^ y[0]) + __builtin_popcountll(x[1] ^ y[1]) +
         __builtin_popcountll(x[2] ^ y[2]) + __builtin_popcountll(x[3] ^ y[3]);
}

std::vector<double> OctaveScales(double scale_factor, int levels) {
  std::vector<double> scales(std::max(levels, 1), 1.0);
  for (size_t i = 1; i < scales.size(); ++i) scales[i] = scales[i - 1] * scale_factor;
  return scales;
}

static double ScaleOf(const std::vector<double>& scales, int octave) {
  return scales[std::clamp(octave, 0, static_cast<int>(scales.size()) - 1)];
}

int MatchStereo(const Features& left,
                const Features& right,
                const cv::Mat& left_image,
                const cv::Mat& right_image,
                const Pinhole& camera,
                const std::vector<double>& scales,
                const StereoFrontendOptions& options,
                std::vector<StereoPoint>* points) {
  const size_t n_left = left.keypoints.size();
  points->assign(n_left, StereoPoint{});
  if (n_left == 0 || right.keypoints.empty()) return 0;
  const double fb = camera.fx * camera.baseline_m;
  const double min_disparity = fb / options.max_depth_m;
  const double max_disparity = fb / options.min_depth_m;

  // Right keypoints by the rows they may match (row tolerance grows with the octave).
  std::vector<std::vector<int>> rows(camera.height);
  for (size_t j = 0; j < right.keypoints.size(); ++j) {
    const cv::KeyPoint& kp = right.keypoints[j];
    const double r = options.stereo_row_tolerance_px * ScaleOf(scales, kp.octave);
    const int r0 = std::max(0, static_cast<int>(std::floor(kp.pt.y - r)));
    const int r1 = std::min(camera.height - 1, static_cast<int>(std::ceil(kp.pt.y + r)));
    for (int row = r0; row <= r1; ++row) rows[row].push_back(static_cast<int>(j));
  }

  // Descriptor matching; one left keypoint per right keypoint.
  std::vector<int> match(n_left, -1), match_distance(n_left, INT_MAX);
  std::vector<int> owner(right.keypoints.size(), -1);
  for (size_t i = 0; i < n_left; ++i) {
    const cv::KeyPoint& kp = left.keypoints[i];
    const int row = std::clamp(static_cast<int>(std::lround(kp.pt.y)), 0, camera.height - 1);
    BestTwo best;
    const uint8_t* d_left = left.descriptors.ptr<uint8_t>(static_cast<int>(i));
    for (int j : rows[row]) {
      const cv::KeyPoint& kr = right.keypoints[j];
      if (std::abs(kr.octave - kp.octave) > 1) continue;
      const double disparity = kp.pt.x - kr.pt.x;
      if (disparity < min_disparity || disparity > max_disparity) continue;
      best.Offer(Hamming256(d_left, right.descriptors.ptr<uint8_t>(j)), j);
    }
    if (!best.Accept(options.stereo_max_hamming, options.stereo_ratio)) continue;
    const int j = best.index;
    if (owner[j] >= 0) {
      if (match_distance[owner[j]] <= best.best) continue;
      match[owner[j]] = -1;
    }
    owner[j] = static_cast<int>(i);
    match[i] = j;
    match_distance[i] = best.best;
  }

  // Sub-pixel disparity and triangulation.
  int valid = 0;
  const int w = options.subpixel_half_window;
  for (size_t i = 0; i < n_left; ++i) {
    if (match[i] < 0) continue;
    const cv::KeyPoint& kp = left.keypoints[i];
    const cv::KeyPoint& kr = right.keypoints[match[i]];
    const int ul = static_cast<int>(std::lround(kp.pt.x));
    const int v = static_cast<int>(std::lround(kp.pt.y));
    const int ur0 = static_cast<int>(std::lround(kr.pt.x - (kp.pt.x - ul)));
    const int range = 1 + static_cast<int>(std::ceil(ScaleOf(scales, kp.octave)));
    double ur = 0.0;
    if (!RefineDisparity(left_image, right_image, ul, v, ur0, range, w, &ur)) continue;
    const double disparity = ul - ur;
    if (!(disparity >= min_disparity && disparity <= max_disparity)) continue;
    const double z = fb / disparity;
    StereoPoint& p = (*points)[i];
    p.valid = true;
    p.disparity_px = disparity;
    p.p_c = Eigen::Vector3d((ul - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy, z);
    ++valid;
  }
  return valid;
}

int MatchStereoBlock(const Features& left,
                     const cv::Mat& left_image,
                     const cv::Mat& right_image,
                     const Pinhole& camera,
                     const StereoFrontendOptions& options,
                     std::vector<StereoPoint>* points) {
  const size_t n_left = left.keypoints.size();
  points->assign(n_left, StereoPoint{});
  const double fb = camera.fx * camera.baseline_m;
  const int w = options.subpixel_half_window;
  // Integer search window; one extra step each side for the parabola.
  const int d_lo = std::max(0, static_cast<int>(std::floor(fb / options.max_depth_m)) - 1);
  const int d_hi = static_cast<int>(std::ceil(fb / options.min_depth_m)) + 1;
  const double max_cost = options.block_max_mean_abs_diff * (2 * w + 1) * (2 * w + 1);
  std::vector<int> cost(d_hi - d_lo + 1);
  int valid = 0;
  for (size_t i = 0; i < n_left; ++i) {
    const cv::KeyPoint& kp = left.keypoints[i];
    const int ul = static_cast<int>(std::lround(kp.pt.x));
    const int v = static_cast<int>(std::lround(kp.pt.y));
    if (v - w < 0 || v + w >= left_image.rows || ul - w < 0 || ul + w >= left_image.cols) continue;
    const int d1 = std::min(d_hi, ul - w);  // the right window stays in the image
    if (d1 - d_lo < 4) continue;
    SadAlongRow(left_image, right_image, ul, v, w, d_lo, d1, cost.data());
    const int n = d1 - d_lo + 1;
    int best_k = 0;
    for (int k = 1; k < n; ++k) {
      if (cost[k] < cost[best_k]) best_k = k;
    }
    if (best_k == 0 || best_k == n - 1 || cost[best_k] > max_cost) continue;
    // Uniqueness: the best against the best outside its +-2 px neighbourhood.
    int second = INT_MAX;
    for (int k = 0; k < n; ++k) {
      if (std::abs(k - best_k) > 2) second = std::min(second, cost[k]);
    }
    if (second != INT_MAX && !(cost[best_k] < options.block_ratio * second)) continue;
    const double disparity =
        d_lo + best_k + ParabolaOffset(cost[best_k - 1], cost[best_k], cost[best_k + 1]);
    if (!(disparity >= fb / options.max_depth_m && disparity <= fb / options.min_depth_m)) continue;
    const double z = fb / disparity;
    StereoPoint& p = (*points)[i];
    p.valid = true;
    p.disparity_px = disparity;
    p.p_c = Eigen::Vector3d((ul - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy, z);
    ++valid;
  }
  return valid;
}

int PointsFromDepth(const Features& features,
                    const cv::Mat& depth_m,
                    const Pinhole& camera,
                    const StereoFrontendOptions& options,
                    std::vector<StereoPoint>* points) {
  points->assign(features.keypoints.size(), StereoPoint{});
  int valid = 0;
  for (size_t i = 0; i < features.keypoints.size(); ++i) {
    const cv::Point2f& pt = features.keypoints[i].pt;
    const int u = static_cast<int>(std::lround(pt.x)), v = static_cast<int>(std::lround(pt.y));
    if (u < 0 || v < 0 || u >= depth_m.cols || v >= depth_m.rows) continue;
    const double z = depth_m.at<float>(v, u);
    if (!std::isfinite(z) || z < options.min_depth_m || z > options.max_depth_m) continue;
    StereoPoint& p = (*points)[i];
    p.valid = true;
    p.disparity_px = camera.fx * camera.baseline_m / z;
    p.p_c =
        Eigen::Vector3d((pt.x - camera.cx) * z / camera.fx, (pt.y - camera.cy) * z / camera.fy, z);
    ++valid;
  }
  return valid;
}

Keyframe MakeKeyframe(const Features& features,
                      const std::vector<StereoPoint>& points,
                      const Eigen::Isometry3d& T_vo_cam) {
  Keyframe kf;
  kf.T_vo_cam = T_vo_cam;
  int n = 0;
  for (const StereoPoint& p : points) n += p.valid ? 1 : 0;
  kf.descriptors.create(n, 32, CV_8UC1);
  kf.p_kf.reserve(n);
  kf.octave.reserve(n);
  int row = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].valid) continue;
    kf.p_kf.push_back(points[i].p_c);
    kf.octave.push_back(features.keypoints[i].octave);
    features.descriptors.row(static_cast<int>(i)).copyTo(kf.descriptors.row(row++));
  }
  return kf;
}

FeatureGrid::FeatureGrid(const Features& features, int width, int height, int cell_px)
    : cell_(cell_px),
      cols_((width + cell_px - 1) / cell_px),
      rows_((height + cell_px - 1) / cell_px) {
  cells_.resize(static_cast<size_t>(cols_) * rows_);
  for (size_t i = 0; i < features.keypoints.size(); ++i) {
    const cv::Point2f& pt = features.keypoints[i].pt;
    const int c = std::clamp(static_cast<int>(pt.x / cell_), 0, cols_ - 1);
    const int r = std::clamp(static_cast<int>(pt.y / cell_), 0, rows_ - 1);
    cells_[r * cols_ + c].push_back(static_cast<int>(i));
  }
}

// Keeps, per current keypoint, the closest of the keyframe points matched to it.
static std::vector<PointMatch> UniqueMatches(const std::vector<int>& feature_of_point,
                                             const std::vector<int>& distance_of_point,
                                             size_t n_features) {
  std::vector<int> owner(n_features, -1);
  for (size_t p = 0; p < feature_of_point.size(); ++p) {
    const int f = feature_of_point[p];
    if (f < 0) continue;
    if (owner[f] < 0 || distance_of_point[p] < distance_of_point[owner[f]]) {
      owner[f] = static_cast<int>(p);
    }
  }
  std::vector<PointMatch> matches;
  for (size_t f = 0; f < n_features; ++f) {
    if (owner[f] >= 0) matches.push_back({owner[f], static_cast<int>(f)});
  }
  return matches;
}

std::vector<PointMatch> MatchByProjection(const Keyframe& keyframe,
                                          const Eigen::Isometry3d& T_cur_kf,
                                          const Features& current,
                                          const FeatureGrid& grid,
                                          const Pinhole& camera,
                                          const std::vector<double>& scales,
                                          const StereoFrontendOptions& options,
                                          double radius_scale) {
  const size_t n = keyframe.p_kf.size();
  std::vector<int> feature_of_point(n, -1), distance_of_point(n, INT_MAX);
  for (size_t p = 0; p < n; ++p) {
    const Eigen::Vector3d p_c = T_cur_kf * keyframe.p_kf[p];
    if (p_c.z() < 0.5 * options.min_depth_m) continue;
    const double u = camera.fx * p_c.x() / p_c.z() + camera.cx;
    const double v = camera.fy * p_c.y() / p_c.z() + camera.cy;
    if (u < 0 || v < 0 || u > camera.width - 1 || v > camera.height - 1) continue;
    const int octave = keyframe.octave[p];
    const double r = options.search_radius_px * radius_scale * ScaleOf(scales, octave);
    const uint8_t* d_kf = keyframe.descriptors.ptr<uint8_t>(static_cast<int>(p));
    BestTwo best;
    grid.ForEachNear(u, v, r, [&](int i) {
      const cv::KeyPoint& kp = current.keypoints[i];
      if (std::abs(kp.octave - octave) > options.max_octave_difference) return;
      const double du = kp.pt.x - u, dv = kp.pt.y - v;
      if (du * du + dv * dv > r * r) return;
      best.Offer(Hamming256(d_kf, current.descriptors.ptr<uint8_t>(i)), i);
    });
    if (!best.Accept(options.match_max_hamming, options.match_ratio)) continue;
    feature_of_point[p] = best.index;
    distance_of_point[p] = best.best;
  }
  return UniqueMatches(feature_of_point, distance_of_point, current.keypoints.size());
}

std::vector<PointMatch> MatchBruteForce(const Keyframe& keyframe,
                                        const Features& current,
                                        const StereoFrontendOptions& options) {
  const size_t n = keyframe.p_kf.size();
  std::vector<int> feature_of_point(n, -1), distance_of_point(n, INT_MAX);
  for (size_t p = 0; p < n; ++p) {
    const uint8_t* d_kf = keyframe.descriptors.ptr<uint8_t>(static_cast<int>(p));
    BestTwo best;
    for (size_t i = 0; i < current.keypoints.size(); ++i) {
      if (std::abs(current.keypoints[i].octave - keyframe.octave[p]) >
          options.max_octave_difference) {
        continue;
      }
      best.Offer(Hamming256(d_kf, current.descriptors.ptr<uint8_t>(static_cast<int>(i))),
                 static_cast<int>(i));
    }
    if (!best.Accept(options.match_max_hamming, options.match_ratio)) continue;
    feature_of_point[p] = best.index;
    distance_of_point[p] = best.best;
  }
  return UniqueMatches(feature_of_point, distance_of_point, current.keypoints.size());
}

}  // namespace rovar::vo::internal
