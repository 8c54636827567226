#include "rovar/vo/stereo_frontend.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "rovar/error.hpp"
#include "vo/stereo_matching.hpp"

namespace rovar::vo {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double RotationAngle(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(r).angle(); }

void ToRvecTvec(const Eigen::Isometry3d& T, cv::Mat* rvec, cv::Mat* tvec) {
  cv::Mat r(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = T.linear()(i, j);
  }
  cv::Rodrigues(r, *rvec);
  *tvec = (cv::Mat_<double>(3, 1) << T.translation().x(), T.translation().y(), T.translation().z());
}

Eigen::Isometry3d FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) T.linear()(i, j) = r.at<double>(i, j);
    T.translation()[i] = tvec.at<double>(i);
  }
  return T;
}

}  // namespace

const char* StereoMatchingName(StereoMatching matching) {
  return matching == StereoMatching::kBlock ? "block" : "descriptor";
}

bool ParseStereoMatching(const std::string& name, StereoMatching* matching) {
  if (name == "block") {
    *matching = StereoMatching::kBlock;
  } else if (name == "descriptor") {
    *matching = StereoMatching::kDescriptor;
  } else {
    return false;
  }
  return true;
}

bool StereoFrontendOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  auto in = [](double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; };
  if (num_features < 10 || num_features > 100000) {
    why << "num_features must be 10..100000, got " << num_features;
  } else if (!(orb_scale_factor > 1.0 && orb_scale_factor <= 2.0)) {
    why << "orb_scale_factor must be in (1, 2], got " << orb_scale_factor;
  } else if (orb_levels < 1 || orb_levels > 16) {
    why << "orb_levels must be 1..16, got " << orb_levels;
  } else if (orb_fast_threshold < 1 || orb_fast_threshold > 254) {
    why << "orb_fast_threshold must be 1..254, got " << orb_fast_threshold;
  } else if (orb_edge_threshold < 16 || orb_edge_threshold > 200) {
    why << "orb_edge_threshold must be 16..200 px, got " << orb_edge_threshold;
  } else if (!in(stereo_row_tolerance_px, 0.0, 20.0)) {
    why << "stereo_row_tolerance_px must be in [0, 20], got " << stereo_row_tolerance_px;
  } else if (stereo_max_hamming < 0 || stereo_max_hamming > 256) {
    why << "stereo_max_hamming must be 0..256, got " << stereo_max_hamming;
  } else if (!(stereo_ratio > 0.0 && stereo_ratio <= 1.0)) {
    why << "stereo_ratio must be in (0, 1], got " << stereo_ratio;
  } else if (stereo_matching != StereoMatching::kBlock &&
             stereo_matching != StereoMatching::kDescriptor) {
    why << "stereo_matching must be block or descriptor";
  } else if (!(block_ratio > 0.0 && block_ratio <= 1.0)) {
    why << "block_ratio must be in (0, 1], got " << block_ratio;
  } else if (!in(block_max_mean_abs_diff, 0.0, 255.0)) {
    why << "block_max_mean_abs_diff must be in [0, 255], got " << block_max_mean_abs_diff;
  } else if (subpixel_half_window < 1 || subpixel_half_window > 15) {
    why << "subpixel_half_window must be 1..15 px, got " << subpixel_half_window;
  } else if (!(min_depth_m > 0.0) || !std::isfinite(max_depth_m) || !(max_depth_m > min_depth_m)) {
    why << "the depth range needs 0 < min_depth_m < max_depth_m, got " << min_depth_m << " .. "
        << max_depth_m;
  } else if (!in(search_radius_px, 0.5, 500.0)) {
    why << "search_radius_px must be in [0.5, 500], got " << search_radius_px;
  } else if (match_max_hamming < 0 || match_max_hamming > 256) {
    why << "match_max_hamming must be 0..256, got " << match_max_hamming;
  } else if (!(match_ratio > 0.0 && match_ratio <= 1.0)) {
    why << "match_ratio must be in (0, 1], got " << match_ratio;
  } else if (max_octave_difference < 0) {
    why << "max_octave_difference must be >= 0, got " << max_octave_difference;
  } else if (ransac_iterations < 1) {
    why << "ransac_iterations must be >= 1, got " << ransac_iterations;
  } else if (!in(ransac_threshold_px, 1e-3, 100.0)) {
    why << "ransac_threshold_px must be in (0, 100], got " << ransac_threshold_px;
  } else if (!in(inlier_reprojection_px, 1e-3, 100.0)) {
    why << "inlier_reprojection_px must be in (0, 100], got " << inlier_reprojection_px;
  } else if (refine_iterations < 1 || refine_iterations > 1000) {
    why << "refine_iterations must be 1..1000, got " << refine_iterations;
  } else if (!(ransac_confidence > 0.0 && ransac_confidence < 1.0)) {
    why << "ransac_confidence must be in (0, 1), got " << ransac_confidence;
  } else if (min_pnp_inliers < 6) {
    why << "min_pnp_inliers must be >= 6, got " << min_pnp_inliers;
  } else if (!(max_speed_mps > 0.0) || !(max_yaw_rate_rps > 0.0)) {
    why << "max_speed_mps and max_yaw_rate_rps must be positive, got " << max_speed_mps << ", "
        << max_yaw_rate_rps;
  } else if (!in(keyframe_match_ratio, 0.0, 1.0)) {
    why << "keyframe_match_ratio must be in [0, 1], got " << keyframe_match_ratio;
  } else if (!(keyframe_translation_m > 0.0) || !(keyframe_rotation_rad > 0.0)) {
    why << "keyframe_translation_m and keyframe_rotation_rad must be positive, got "
        << keyframe_translation_m << ", " << keyframe_rotation_rad;
  } else if (loss_keypoints < 0) {
    why << "loss_keypoints must be >= 0, got " << loss_keypoints;
  } else if (!in(loss_after_s, 0.0, 3600.0) || !in(reinit_after_s, 0.0, 3600.0)) {
    why << "loss_after_s and reinit_after_s must be in [0, 3600] s, got " << loss_after_s << ", "
        << reinit_after_s;
  } else if (init_keypoints < std::max(loss_keypoints, min_pnp_inliers)) {
    why << "init_keypoints (" << init_keypoints
        << ") must be >= loss_keypoints and min_pnp_inliers";
  } else if (!in(rectified_focal_scale, 0.1, 10.0)) {
    why << "rectified_focal_scale must be in [0.1, 10], got " << rectified_focal_scale;
  }
  const std::string message = why.str();
  if (error != nullptr) *error = message.empty() ? "" : "StereoFrontendOptions: " + message;
  return message.empty();
}

const char* TrackingStateName(TrackingState state) {
  switch (state) {
    case TrackingState::kNotInitialized:
      return "not_initialized";
    case TrackingState::kTracking:
      return "tracking";
    case TrackingState::kLost:
      return "lost";
  }
  return "unknown";
}

void PlanarPoseFromCamera(const Eigen::Isometry3d& T_vo_cam, double* x, double* y, double* yaw) {
  const Eigen::Matrix3d R_vo_body = T_vo_cam.linear() * RotationBodyFromCamera().transpose();
  *x = T_vo_cam.translation().x();
  *y = T_vo_cam.translation().y();
  *yaw = std::atan2(R_vo_body(1, 0), R_vo_body(0, 0));
}

struct StereoFrontend::Impl {
  StereoCamera camera;     // as given
  StereoCamera rectified;  // the pinhole model tracked in
  internal::Pinhole pinhole;
  StereoFrontendOptions options;
  std::vector<double> scales;
  cv::Ptr<cv::ORB> orb_left, orb_right;  // two instances: extraction may run in parallel
  cv::Mat map1, map2;                    // fisheye rectification maps (empty: pinhole)
  cv::Mat valid_mask;                    // rectified pixels with image data (empty: all)
  cv::Mat K;                             // rectified camera matrix, CV_64F

  TrackingState state = TrackingState::kNotInitialized;
  int vo_frame = -1;
  int resets = 0;
  int rejected = 0;
  bool have_time = false;
  int64_t last_t_ns = 0;
  Eigen::Isometry3d T_vo_last = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d velocity = Eigen::Isometry3d::Identity();  // T_prev_cur of the last step
  internal::Keyframe keyframe;
  std::optional<int64_t> low_since_ns, good_since_ns;

  // Grey, rectified copy of `in`; false when the image is unusable.
  bool Prepare(const cv::Mat& in, cv::Mat* out, int interpolation) const;
  void Extract(const cv::Mat& image, const cv::Ptr<cv::ORB>& orb, internal::Features* f) const;
  FrontendResult Reject(int64_t t_ns, const char* why);
  // The tracking state machine on one frame's left features and 3-D points.
  void Step(int64_t t_ns,
            const internal::Features& left,
            const std::vector<internal::StereoPoint>& points,
            FrontendResult* result);
  void Initialise(const internal::Features& left,
                  const std::vector<internal::StereoPoint>& points,
                  bool reset,
                  FrontendResult* result);
  void TrackFrame(int64_t t_ns,
                  const internal::Features& left,
                  const std::vector<internal::StereoPoint>& points,
                  FrontendResult* result);
  // PnP on the matches; true with T_cur_kf and the inlier count when the pose is usable.
  bool EstimatePose(const std::vector<internal::PointMatch>& matches,
                    const internal::Features& left,
                    const Eigen::Isometry3d& T_cur_kf_guess,
                    Eigen::Isometry3d* T_cur_kf,
                    int* inliers) const;
};

StereoFrontend::StereoFrontend(const StereoCamera& camera, const StereoFrontendOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!camera.IsValid(&error)) throw DataError("StereoFrontend: " + error);
  if (!options.IsValid(&error)) throw DataError("StereoFrontend: " + error);
  Impl& m = *impl_;
  m.camera = camera;
  m.options = options;
  m.rectified = camera;
  m.rectified.model = CameraModel::kPinhole;
  m.rectified.fisheye_k.setZero();
  if (camera.model == CameraModel::kFisheye) {
    m.rectified.fx *= options.rectified_focal_scale;
    m.rectified.fy *= options.rectified_focal_scale;
  }
  m.pinhole = {m.rectified.fx,    m.rectified.fy,    m.rectified.cx,    m.rectified.cy,
               camera.baseline_m, m.rectified.width, m.rectified.height};
  m.K = (cv::Mat_<double>(3, 3) << m.rectified.fx, 0, m.rectified.cx, 0, m.rectified.fy,
         m.rectified.cy, 0, 0, 1);
  if (camera.model == CameraModel::kFisheye) {
    const cv::Mat K_raw =
        (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
    const cv::Mat D = (cv::Mat_<double>(4, 1) << camera.fisheye_k[0], camera.fisheye_k[1],
                       camera.fisheye_k[2], camera.fisheye_k[3]);
    const cv::Size size(camera.width, camera.height);
    cv::fisheye::initUndistortRectifyMap(K_raw, D, cv::Mat::eye(3, 3, CV_64F), m.K, size, CV_16SC2,
                                         m.map1, m.map2);
    // Pixels that fall outside the fisheye image carry no data: keep features off them.
    cv::Mat ones(size, CV_8UC1, cv::Scalar(255)), valid;
    cv::remap(ones, valid, m.map1, m.map2, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    if (static_cast<size_t>(cv::countNonZero(valid)) < valid.total()) {
      cv::erode(valid, m.valid_mask, cv::Mat(), cv::Point(-1, -1), 8);
    }
  }
  m.scales = internal::OctaveScales(options.orb_scale_factor, options.orb_levels);
  for (cv::Ptr<cv::ORB>* orb : {&m.orb_left, &m.orb_right}) {
    *orb = cv::ORB::create(options.num_features, static_cast<float>(options.orb_scale_factor),
                           options.orb_levels, options.orb_edge_threshold, 0, 2,
                           cv::ORB::HARRIS_SCORE, 31, options.orb_fast_threshold);
  }
}

StereoFrontend::~StereoFrontend() = default;

const StereoCamera& StereoFrontend::rectified_camera() const { return impl_->rectified; }
TrackingState StereoFrontend::state() const { return impl_->state; }
int StereoFrontend::resets() const { return impl_->resets; }
int StereoFrontend::rejected_frames() const { return impl_->rejected; }

bool StereoFrontend::Impl::Prepare(const cv::Mat& in, cv::Mat* out, int interpolation) const {
  if (in.empty() || in.cols != camera.width || in.rows != camera.height) return false;
  cv::Mat grey;
  if (in.type() == CV_8UC1 || in.type() == CV_32FC1) {
    grey = in;
  } else if (in.type() == CV_8UC3) {
    cv::cvtColor(in, grey, cv::COLOR_BGR2GRAY);
  } else {
    return false;
  }
  if (map1.empty()) {
    *out = grey;
  } else {
    cv::remap(grey, *out, map1, map2, interpolation, cv::BORDER_CONSTANT, 0);
  }
  return true;
}

void StereoFrontend::Impl::Extract(const cv::Mat& image,
                                   const cv::Ptr<cv::ORB>& orb,
                                   internal::Features* f) const {
  orb->detectAndCompute(image, valid_mask, f->keypoints, f->descriptors);  // empty: no mask
}

FrontendResult StereoFrontend::Impl::Reject(int64_t t_ns, const char* why) {
  ++rejected;
  LOG_EVERY_N(WARNING, 100) << "StereoFrontend: frame rejected (" << why << "), " << rejected
                            << " so far";
  FrontendResult r;
  r.t_ns = t_ns;
  r.state = state;
  r.vo_frame = vo_frame;
  r.T_vo_cam = T_vo_last;
  r.rejected = true;
  PlanarPoseFromCamera(T_vo_last, &r.sample.x, &r.sample.y, &r.sample.yaw);
  r.sample.t_ns = t_ns;
  return r;
}

FrontendResult StereoFrontend::Track(int64_t t_ns, const cv::Mat& left, const cv::Mat& right) {
  Impl& m = *impl_;
  const Clock::time_point t0 = Clock::now();
  if (m.have_time && t_ns <= m.last_t_ns) return m.Reject(t_ns, "time does not increase");
  cv::Mat left_r, right_r;
  if (left.type() == CV_32FC1 || right.type() == CV_32FC1 ||
      !m.Prepare(left, &left_r, cv::INTER_LINEAR) ||
      !m.Prepare(right, &right_r, cv::INTER_LINEAR)) {
    return m.Reject(t_ns, "stereo images must be 8-bit grey or BGR of the camera's size");
  }
  FrontendResult r;
  r.times.rectify_ms = MsSince(t0);

  Clock::time_point t1 = Clock::now();
  internal::Features f_left, f_right;
  const bool descriptor = m.options.stereo_matching == StereoMatching::kDescriptor;
  if (!descriptor) {
    m.Extract(left_r, m.orb_left, &f_left);
  } else if (m.options.parallel_stereo_extraction && cv::getNumThreads() > 1) {
    cv::parallel_for_(
        cv::Range(0, 2),
        [&](const cv::Range& range) {
          for (int k = range.start; k < range.end; ++k) {
            if (k == 0) m.Extract(left_r, m.orb_left, &f_left);
            if (k == 1) m.Extract(right_r, m.orb_right, &f_right);
          }
        },
        2);
  } else {
    m.Extract(left_r, m.orb_left, &f_left);
    m.Extract(right_r, m.orb_right, &f_right);
  }
  r.times.extract_ms = MsSince(t1);

  t1 = Clock::now();
  std::vector<internal::StereoPoint> points;
  if (descriptor) {
    internal::MatchStereo(f_left, f_right, left_r, right_r, m.pinhole, m.scales, m.options,
                          &points);
  } else {
    internal::MatchStereoBlock(f_left, left_r, right_r, m.pinhole, m.options, &points);
  }
  r.times.stereo_ms = MsSince(t1);

  m.Step(t_ns, f_left, points, &r);
  r.times.total_ms = MsSince(t0);
  return r;
}

FrontendResult StereoFrontend::TrackRgbd(int64_t t_ns,
                                         const cv::Mat& image,
                                         const cv::Mat& depth_m) {
  Impl& m = *impl_;
  const Clock::time_point t0 = Clock::now();
  if (m.have_time && t_ns <= m.last_t_ns) return m.Reject(t_ns, "time does not increase");
  cv::Mat image_r, depth_r;
  if (image.type() == CV_32FC1 || depth_m.type() != CV_32FC1 ||
      !m.Prepare(image, &image_r, cv::INTER_LINEAR) ||
      !m.Prepare(depth_m, &depth_r, cv::INTER_NEAREST)) {
    return m.Reject(t_ns, "RGB-D needs an 8-bit image and a CV_32FC1 depth of the camera's size");
  }
  FrontendResult r;
  r.times.rectify_ms = MsSince(t0);

  Clock::time_point t1 = Clock::now();
  internal::Features f_left;
  m.Extract(image_r, m.orb_left, &f_left);
  r.times.extract_ms = MsSince(t1);

  t1 = Clock::now();
  std::vector<internal::StereoPoint> points;
  internal::PointsFromDepth(f_left, depth_r, m.pinhole, m.options, &points);
  r.times.stereo_ms = MsSince(t1);

  m.Step(t_ns, f_left, points, &r);
  r.times.total_ms = MsSince(t0);
  return r;
}

void StereoFrontend::Impl::Step(int64_t t_ns,
                                const internal::Features& left,
                                const std::vector<internal::StereoPoint>& points,
                                FrontendResult* r) {
  r->t_ns = t_ns;
  r->features = static_cast<int>(left.keypoints.size());
  r->stereo_points = static_cast<int>(
      std::count_if(points.begin(), points.end(), [](const auto& p) { return p.valid; }));
  const int capped = std::min(r->stereo_points, std::max(options.loss_keypoints - 1, 0));
  switch (state) {
    case TrackingState::kNotInitialized:
      if (r->stereo_points >= options.init_keypoints) {
        Initialise(left, points, /*reset=*/false, r);
      } else {
        r->keypoints = capped;
      }
      break;
    case TrackingState::kLost:
      if (r->stereo_points >= options.init_keypoints) {
        if (!good_since_ns) good_since_ns = t_ns;
        if (NsToSeconds(t_ns - *good_since_ns) >= options.reinit_after_s) {
          Initialise(left, points, /*reset=*/true, r);
          break;
        }
      } else {
        good_since_ns.reset();
      }
      r->keypoints = capped;
      break;
    case TrackingState::kTracking:
      TrackFrame(t_ns, left, points, r);
      break;
  }
  have_time = true;
  last_t_ns = t_ns;
  r->state = state;
  r->vo_frame = vo_frame;
  r->T_vo_cam = T_vo_last;
  r->sample.t_ns = t_ns;
  r->sample.keypoints = r->keypoints;
  PlanarPoseFromCamera(T_vo_last, &r->sample.x, &r->sample.y, &r->sample.yaw);
}

void StereoFrontend::Impl::Initialise(const internal::Features& left,
                                      const std::vector<internal::StereoPoint>& points,
                                      bool reset,
                                      FrontendResult* r) {
  ++vo_frame;
  if (reset) ++resets;
  T_vo_last = WorldFromLeftCamera(0.0, 0.0, 0.0, rectified);
  velocity.setIdentity();
  keyframe = internal::MakeKeyframe(left, points, T_vo_last);
  state = TrackingState::kTracking;
  low_since_ns.reset();
  good_since_ns.reset();
  r->keyframe = true;
  r->reset = reset;
  r->keypoints = r->stereo_points;
  VLOG(1) << "StereoFrontend: VO frame " << vo_frame << " initialised with " << r->stereo_points
          << " points";
}

void StereoFrontend::Impl::TrackFrame(int64_t t_ns,
                                      const internal::Features& left,
                                      const std::vector<internal::StereoPoint>& points,
                                      FrontendResult* r) {
  Clock::time_point t0 = Clock::now();
  const Eigen::Isometry3d T_vo_pred = T_vo_last * velocity;
  const Eigen::Isometry3d T_cur_kf_pred = T_vo_pred.inverse() * keyframe.T_vo_cam;
  const internal::FeatureGrid grid(left, pinhole.width, pinhole.height, 32);
  std::vector<internal::PointMatch> matches = internal::MatchByProjection(
      keyframe, T_cur_kf_pred, left, grid, pinhole, scales, options, 1.0);
  // Too few around the prediction (a sudden motion): match without it.
  const size_t enough =
      static_cast<size_t>(std::max(3 * options.min_pnp_inliers, options.loss_keypoints));
  if (matches.size() < enough) {
    std::vector<internal::PointMatch> brute = internal::MatchBruteForce(keyframe, left, options);
    if (brute.size() > matches.size()) matches.swap(brute);
  }
  r->keyframe_matches = static_cast<int>(matches.size());
  r->times.match_ms = MsSince(t0);

  t0 = Clock::now();
  Eigen::Isometry3d T_cur_kf = T_cur_kf_pred;
  int inliers = 0;
  bool ok = EstimatePose(matches, left, T_cur_kf_pred, &T_cur_kf, &inliers);
  const Eigen::Isometry3d T_vo_cur = keyframe.T_vo_cam * T_cur_kf.inverse();
  const Eigen::Isometry3d step = T_vo_last.inverse() * T_vo_cur;
  if (ok) {
    const double dt_s = std::max(NsToSeconds(t_ns - last_t_ns), 1e-3);
    if (step.translation().norm() > options.max_speed_mps * dt_s ||
        RotationAngle(step.linear()) > options.max_yaw_rate_rps * dt_s) {
      ok = false;
    }
  }
  r->times.pose_ms = MsSince(t0);
  r->keypoints = ok ? inliers : 0;
  if (ok) {
    velocity = step;
    T_vo_last = T_vo_cur;
  } else {
    velocity.setIdentity();
  }

  // Loss: M under loss_keypoints (or no pose) for loss_after_s.
  if (!ok || r->keypoints < options.loss_keypoints) {
    if (!low_since_ns) low_since_ns = t_ns;
    if (NsToSeconds(t_ns - *low_since_ns) >= options.loss_after_s) {
      state = TrackingState::kLost;
      keyframe = internal::Keyframe{};
      velocity.setIdentity();
      good_since_ns.reset();
      r->keypoints = std::min(r->keypoints, std::max(options.loss_keypoints - 1, 0));
      LOG(INFO) << "StereoFrontend: tracking lost at t = " << NsToSeconds(t_ns) << " s (VO frame "
                << vo_frame << ")";
      return;
    }
  } else {
    low_since_ns.reset();
  }
  if (!ok) return;

  // Keyframe selection.
  const Eigen::Isometry3d T_kf_cur = keyframe.T_vo_cam.inverse() * T_vo_cur;
  if (keyframe.reference_matches < 0) keyframe.reference_matches = r->keypoints;
  const bool need = r->keypoints < options.keyframe_match_ratio * keyframe.reference_matches ||
                    T_kf_cur.translation().norm() > options.keyframe_translation_m ||
                    RotationAngle(T_kf_cur.linear()) > options.keyframe_rotation_rad;
  if (need && r->stereo_points >= options.min_pnp_inliers) {
    keyframe = internal::MakeKeyframe(left, points, T_vo_cur);
    r->keyframe = true;
  }
}

bool StereoFrontend::Impl::EstimatePose(const std::vector<internal::PointMatch>& matches,
                                        const internal::Features& left,
                                        const Eigen::Isometry3d& T_cur_kf_guess,
                                        Eigen::Isometry3d* T_cur_kf,
                                        int* inliers) const {
  *inliers = 0;
  if (static_cast<int>(matches.size()) < options.min_pnp_inliers) return false;
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  std::vector<double> tolerance_sq;  // per match, px^2
  object.reserve(matches.size());
  image.reserve(matches.size());
  for (const internal::PointMatch& m : matches) {
    const Eigen::Vector3d& p = keyframe.p_kf[m.point];
    object.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
    const cv::KeyPoint& kp = left.keypoints[m.feature];
    image.push_back(kp.pt);
    const double tol = options.inlier_reprojection_px *
                       scales[std::clamp(kp.octave, 0, static_cast<int>(scales.size()) - 1)];
    tolerance_sq.push_back(tol * tol);
  }
  cv::Mat rvec, tvec;
  ToRvecTvec(T_cur_kf_guess, &rvec, &tvec);
  std::vector<int> inlier_index;
  const bool found =
      cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, true,
                         options.ransac_iterations, static_cast<float>(options.ransac_threshold_px),
                         options.ransac_confidence, inlier_index, cv::SOLVEPNP_AP3P);
  if (!found || static_cast<int>(inlier_index.size()) < options.min_pnp_inliers) return false;

  // Refine on the inliers, recompute the inlier set with the refined pose, twice.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<cv::Point3f> object_in;
    std::vector<cv::Point2f> image_in;
    for (int i : inlier_index) object_in.push_back(object[i]), image_in.push_back(image[i]);
    cv::solvePnPRefineLM(object_in, image_in, K, cv::noArray(), rvec, tvec,
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT,
                                          options.refine_iterations, 1e-7));
    const Eigen::Isometry3d T = FromRvecTvec(rvec, tvec);
    inlier_index.clear();
    for (size_t i = 0; i < matches.size(); ++i) {
      const Eigen::Vector3d p_c = T * keyframe.p_kf[matches[i].point];
      if (p_c.z() <= 0.0) continue;
      const double du = pinhole.fx * p_c.x() / p_c.z() + pinhole.cx - image[i].x;
      const double dv = pinhole.fy * p_c.y() / p_c.z() + pinhole.cy - image[i].y;
      if (du * du + dv * dv <= tolerance_sq[i]) inlier_index.push_back(static_cast<int>(i));
    }
    if (static_cast<int>(inlier_index.size()) < options.min_pnp_inliers) return false;
  }
  *T_cur_kf = FromRvecTvec(rvec, tvec);
  *inliers = static_cast<int>(inlier_index.size());
  return T_cur_kf->matrix().allFinite();
}

std::vector<VoSample> ToVoSamples(const std::vector<FrontendResult>& results,
                                  const std::string& agent) {
  std::vector<VoSample> samples;
  samples.reserve(results.size());
  for (const FrontendResult& r : results) {
    if (r.rejected || r.vo_frame < 0) continue;
    VoSample s = r.sample;
    s.agent = agent;
    samples.push_back(s);
  }
  return samples;
}

}  // namespace rovar::vo
