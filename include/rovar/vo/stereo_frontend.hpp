#pragma once
// The ORB stereo visual-odometry front end (the paper's Sec. 4.2.2, in the manner of
// ORB-SLAM3's tracking) on OpenCV primitives:
//   1. rectify (fisheye: cv::fisheye undistortion to a pinhole model, once per frame);
//   2. ORB on the left image with a feature budget (paper: 1500, and 900 for real time),
//      and on the right image too in the descriptor stereo mode;
//   3. left-right matching along rows (rectified), in a disparity window from the depth
//      range, with a ratio test: either a SAD block search per left keypoint (kBlock, the
//      default) or ORB-SLAM3's Hamming matching of the two images' ORB features then SAD
//      sub-pixel refinement (kDescriptor); depth by triangulation, z = fx b / d, and
//      points outside [min_depth_m, max_depth_m] rejected;
//   4. matching the current left keypoints against the 3-D points of the current
//      keyframe (projected with a constant-velocity prediction; brute force as fallback);
//   5. cv::solvePnPRansac, then cv::solvePnPRefineLM on the inliers, then the inlier set
//      recomputed with the refined pose: M = the matched keypoints that survive this
//      outlier rejection (the paper's certainty feature);
//   6. keyframe selection (M falling against the keyframe, translation or rotation since
//      it), tracking-loss detection (M under loss_keypoints for loss_after_s) and
//      re-initialisation at a new origin once enough stereo points come back.
// A monocular + depth (RGB-D) input (TrackRgbd) skips step 3 and reads the depth map.
//
// Frames (rovar/vo/camera.hpp): the VO frame of a map is the body frame at the frame the
// map was initialised, put on the floor: x forward, y left, z up, origin on the floor
// under the left camera. Camera poses are T_vo_cam (left camera -> VO frame). The planar
// VoSample is the body pose in the VO frame's x-y plane: body = left camera with
// R_body_cam, yaw of the body x axis about VO z. After a re-initialisation a new VO
// frame starts (vo_frame counts them); its origin is unrelated to the previous one.
//
// Units: times int64 ns, lengths metres, angles radians, image coordinates pixels in the
// rectified (pinhole) images, stage times milliseconds of wall-clock time.
//
// The online loop never throws: a frame with empty or wrongly sized images or a time
// that does not increase is rejected (counted, `rejected` set) and leaves the state as it
// was. The constructor throws rovar::DataError for an invalid camera or options.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "rovar/types.hpp"
#include "rovar/vo/camera.hpp"

namespace rovar::vo {

// How the left keypoints find their right-image match (both along the same rectified
// row, with a disparity window and a ratio test).
enum class StereoMatching {
  kBlock,       // SAD block search along the row (ORB on the left image only; fastest)
  kDescriptor,  // ORB on both images, Hamming matching along the row, SAD sub-pixel
                // refinement (as ORB-SLAM3's stereo matching)
};

// "block" / "descriptor"; ParseStereoMatching returns false for anything else.
const char* StereoMatchingName(StereoMatching matching);
bool ParseStereoMatching(const std::string& name, StereoMatching* matching);

struct StereoFrontendOptions {
  // --- ORB (cv::ORB) ---
  int num_features = 900;         // feature budget per image (paper: 1500; 900 real time)
  double orb_scale_factor = 1.2;  // pyramid scale between levels (ORB-SLAM: 1.2)
  int orb_levels = 8;             // pyramid levels (ORB-SLAM: 8)
  int orb_fast_threshold = 20;    // FAST threshold, grey levels (ORB-SLAM: 20)
  int orb_edge_threshold = 19;    // image border without features, px (>= 16)

  // --- left-right (stereo) matching on rectified rows ---
  StereoMatching stereo_matching = StereoMatching::kBlock;
  // kDescriptor: ORB on the right image too, matched by Hamming distance.
  double stereo_row_tolerance_px = 2.0;  // |v_left - v_right| allowed, times the octave scale
  int stereo_max_hamming = 75;           // best descriptor distance accepted, bits of 256
  double stereo_ratio = 0.9;             // best / second-best Hamming distance must be below
  // kBlock: SAD search along the row for each left keypoint.
  double block_ratio = 0.8;               // best / best cost > 2 px away must be below
  double block_max_mean_abs_diff = 20.0;  // best SAD per pixel, grey levels
  // Both: the SAD window half size (sub-pixel disparity; the block search), px.
  int subpixel_half_window = 5;
  // Depth range: points outside are outliers (too close to trust the match, or too far to
  // give a usable disparity). Also sets the disparity window fx b / max .. fx b / min.
  double min_depth_m = 0.25;
  double max_depth_m = 8.0;

  // --- matching against the keyframe ---
  double search_radius_px = 15.0;  // around the predicted projection, times the octave scale
  int match_max_hamming = 80;      // best descriptor distance accepted, bits of 256
  double match_ratio = 0.85;       // best / second-best distance must be below
  int max_octave_difference = 2;   // pyramid levels between keyframe and current keypoint

  // --- pose (PnP) ---
  int ransac_iterations = 100;       // cv::solvePnPRansac iterationsCount (AP3P samples)
  double ransac_threshold_px = 4.0;  // cv::solvePnPRansac reprojectionError, px (one for all
                                     // octaves: about 2 px at octave 4)
  double ransac_confidence = 0.99;   // cv::solvePnPRansac confidence
  // After RANSAC: cv::solvePnPRefineLM on the inliers, then the inliers recomputed with
  // this reprojection tolerance times the keypoint's octave scale (ORB-SLAM: sqrt(5.99)
  // px at sigma 1 px), twice; the last inlier count is M.
  double inlier_reprojection_px = 2.5;
  int refine_iterations = 10;  // Levenberg-Marquardt iterations per refinement
  int min_pnp_inliers = 15;    // fewer inliers: the frame is not tracked
  // A solution implying faster motion than this since the previous frame is rejected
  // (people do not move at 8 m/s or turn at 2 turns/s; same as VoDeltaOptions).
  double max_speed_mps = 8.0;
  double max_yaw_rate_rps = 12.0;

  // --- keyframes ---
  // New keyframe when M falls under ratio x the M of the first frame tracked against the
  // current keyframe (ORB-SLAM: 0.75 of the reference keyframe's tracked points), ...
  double keyframe_match_ratio = 0.7;
  double keyframe_translation_m = 0.3;  // or when moved this far since the keyframe
  double keyframe_rotation_rad = 0.26;  // or turned this much (about 15 deg)

  // --- tracking loss and re-initialisation (the paper: tracking fails under ~100) ---
  int loss_keypoints = 100;     // M below this counts towards a loss
  double loss_after_s = 0.5;    // ... for this long: tracking lost, the map is dropped
  int init_keypoints = 150;     // stereo points needed to (re-)initialise a map
  double reinit_after_s = 0.3;  // ... for this long after a loss before re-initialising

  // --- fisheye rectification ---
  // The rectified pinhole camera has focal fx * scale (and fy * scale), the same image size
  // and principal point; 1.0 keeps the centre at the fisheye's resolution.
  double rectified_focal_scale = 1.0;

  // kDescriptor: run the left and right ORB extraction in parallel when OpenCV has more
  // than one thread (cv::getNumThreads() > 1); the result does not change.
  bool parallel_stereo_extraction = true;

  bool IsValid(std::string* error) const;
};

enum class TrackingState {
  kNotInitialized,  // no map yet (too few stereo points since the start)
  kTracking,        // pose estimated in the current VO frame (M may be low)
  kLost,            // lost: the pose holds its last value until re-initialisation
};

const char* TrackingStateName(TrackingState state);

// Wall-clock time of each stage for one frame, milliseconds.
struct FrontendStageTimes {
  double rectify_ms = 0.0;
  double extract_ms = 0.0;  // ORB on the left (and, kDescriptor, the right) image
  double stereo_ms = 0.0;   // left-right matching, sub-pixel, triangulation
  double match_ms = 0.0;    // matching against the keyframe
  double pose_ms = 0.0;     // PnP RANSAC + refinement + inlier check
  double total_ms = 0.0;    // the whole Track call
};

struct FrontendResult {
  int64_t t_ns = 0;
  TrackingState state = TrackingState::kNotInitialized;
  int vo_frame = -1;  // index of the VO frame (map): 0 the first, +1 per re-initialisation
  Eigen::Isometry3d T_vo_cam = Eigen::Isometry3d::Identity();  // left camera in VO frame
  // The planar body pose in the VO frame and M (agent left empty); only meaningful when
  // vo_frame >= 0. While lost it holds the last pose and keypoints stays < loss_keypoints.
  VoSample sample;
  // M. Tracking: the keyframe matches that survive the depth-range and PnP outlier
  // rejection; on the frame a map is initialised: its stereo points; not initialised or
  // lost: the stereo points capped at loss_keypoints - 1 (as the simulator's VO model).
  int keypoints = 0;
  int features = 0;          // ORB keypoints in the left image
  int stereo_points = 0;     // left keypoints with a stereo (or depth) 3-D point in range
  int keyframe_matches = 0;  // descriptor matches to the keyframe before PnP
  bool keyframe = false;     // this frame became the keyframe
  bool reset = false;        // first frame of a new VO frame after a tracking loss
  bool rejected = false;     // bad input; nothing was processed
  FrontendStageTimes times;
};

class StereoFrontend {
 public:
  // Throws rovar::DataError when camera or options are invalid.
  explicit StereoFrontend(const StereoCamera& camera, const StereoFrontendOptions& options = {});
  ~StereoFrontend();
  StereoFrontend(const StereoFrontend&) = delete;
  StereoFrontend& operator=(const StereoFrontend&) = delete;

  // One stereo pair, 8-bit grey (CV_8UC1) or BGR (CV_8UC3), camera.width x camera.height,
  // raw (fisheye) or already rectified (pinhole). Times must increase.
  FrontendResult Track(int64_t t_ns, const cv::Mat& left, const cv::Mat& right);

  // Monocular + depth: the image as for Track, depth CV_32FC1 in metres along the optical
  // axis (0 or non-finite: no depth), registered to the image (for a fisheye camera it is
  // rectified with nearest-neighbour sampling).
  FrontendResult TrackRgbd(int64_t t_ns, const cv::Mat& image, const cv::Mat& depth_m);

  // The rectified pinhole intrinsics the tracker works in (px).
  const StereoCamera& rectified_camera() const;
  TrackingState state() const;
  int resets() const;           // re-initialisations after a loss
  int rejected_frames() const;  // frames rejected for bad input

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The vo.csv stream of one agent from a sequence of results: one sample per frame from
// the first initialisation on (frames before it have no VO frame and are left out;
// rejected frames too), with `agent` filled in.
std::vector<VoSample> ToVoSamples(const std::vector<FrontendResult>& results,
                                  const std::string& agent);

// The planar body pose (x, y, yaw) in the VO frame for a left-camera pose T_vo_cam.
void PlanarPoseFromCamera(const Eigen::Isometry3d& T_vo_cam, double* x, double* y, double* yaw);

}  // namespace rovar::vo
