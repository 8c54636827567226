#pragma once
// Internal to the stereo front end (src/vo/stereo_frontend.cpp): ORB extraction,
// left-right matching along rectified rows with triangulation, and matching of the
// current keypoints against a keyframe's 3-D points. Pixels are rectified pinhole pixels;
// 3-D points are in the (left) camera frame, metres.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "rovar/vo/stereo_frontend.hpp"

namespace rovar::vo::internal {

// ORB keypoints and their 32-byte descriptors (one row each, CV_8UC1).
struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};

// The rectified pinhole intrinsics and baseline.
struct Pinhole {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  double baseline_m = 0.0;
  int width = 0, height = 0;
};

// Hamming distance between two 32-byte ORB descriptors.
int Hamming256(const uint8_t* a, const uint8_t* b);

// The scale of each pyramid level: scale[o] = scale_factor^o.
std::vector<double> OctaveScales(double scale_factor, int levels);

// A 3-D point for a left keypoint, or none (valid false).
struct StereoPoint {
  bool valid = false;
  Eigen::Vector3d p_c = Eigen::Vector3d::Zero();  // left camera frame, m
  double disparity_px = 0.0;
};

// Left-right matching of ORB features on rectified rows (StereoMatching::kDescriptor) (see
// StereoFrontendOptions): candidates within the row tolerance and the disparity window from the
// depth range, octave within one level, best Hamming under the threshold and under ratio x the
// second best; one left keypoint per right keypoint (the closest wins); sub-pixel disparity by SAD
// on the full-resolution images (rejected when the SAD minimum lies on the search border); depth
// outside the range rejected. Returns the number of valid points.
int MatchStereo(const Features& left,
                const Features& right,
                const cv::Mat& left_image,
                const cv::Mat& right_image,
                const Pinhole& camera,
                const std::vector<double>& scales,
                const StereoFrontendOptions& options,
                std::vector<StereoPoint>* points);

// Left-right matching without right-image features (StereoMatching::kBlock): for each
// left keypoint, SAD of a (2 subpixel_half_window + 1)^2 window along the same row over
// the disparity window of the depth range; the minimum must be under
// block_max_mean_abs_diff per pixel, inside the window (not on its border), and under
// block_ratio x the best cost more than 2 px away; sub-pixel by a parabola.
int MatchStereoBlock(const Features& left,
                     const cv::Mat& left_image,
                     const cv::Mat& right_image,
                     const Pinhole& camera,
                     const StereoFrontendOptions& options,
                     std::vector<StereoPoint>* points);

// Depth-map points (RGB-D): the depth at each keypoint's pixel, kept inside the range.
int PointsFromDepth(const Features& features,
                    const cv::Mat& depth_m,
                    const Pinhole& camera,
                    const StereoFrontendOptions& options,
                    std::vector<StereoPoint>* points);

// The map points of a keyframe: the valid stereo points of its left image.
struct Keyframe {
  Eigen::Isometry3d T_vo_cam = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> p_kf;  // keyframe camera frame, m
  std::vector<int> octave;
  cv::Mat descriptors;         // one row per point
  int reference_matches = -1;  // M of the first frame tracked against it (-1: none yet)
};

Keyframe MakeKeyframe(const Features& features,
                      const std::vector<StereoPoint>& points,
                      const Eigen::Isometry3d& T_vo_cam);

struct PointMatch {
  int point = 0;    // index into Keyframe::p_kf
  int feature = 0;  // index into the current Features
};

// The current left keypoints in a grid of cells, for radius search.
class FeatureGrid {
 public:
  FeatureGrid(const Features& features, int width, int height, int cell_px);
  // Calls f(index) for every keypoint in the cells touching the square of half-size r.
  template <typename F>
  void ForEachNear(double u, double v, double r, F f) const {
    const int c0 = std::max(0, static_cast<int>((u - r) / cell_));
    const int c1 = std::min(cols_ - 1, static_cast<int>((u + r) / cell_));
    const int r0 = std::max(0, static_cast<int>((v - r) / cell_));
    const int r1 = std::min(rows_ - 1, static_cast<int>((v + r) / cell_));
    for (int rr = r0; rr <= r1; ++rr) {
      for (int cc = c0; cc <= c1; ++cc) {
        for (int i : cells_[rr * cols_ + cc]) f(i);
      }
    }
  }

 private:
  int cell_ = 1, cols_ = 0, rows_ = 0;
  std::vector<std::vector<int>> cells_;
};

// Keyframe points projected with the predicted pose T_cur_kf and matched to the current
// keypoints around the projection (radius search_radius_px x octave scale), Hamming
// threshold and ratio test, one point per keypoint (the closest wins).
std::vector<PointMatch> MatchByProjection(const Keyframe& keyframe,
                                          const Eigen::Isometry3d& T_cur_kf,
                                          const Features& current,
                                          const FeatureGrid& grid,
                                          const Pinhole& camera,
                                          const std::vector<double>& scales,
                                          const StereoFrontendOptions& options,
                                          double radius_scale);

// All keyframe points against all current keypoints (no prediction), the same tests.
std::vector<PointMatch> MatchBruteForce(const Keyframe& keyframe,
                                        const Features& current,
                                        const StereoFrontendOptions& options);

}  // namespace rovar::vo::internal
