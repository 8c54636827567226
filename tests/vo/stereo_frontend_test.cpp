#include "rovar/vo/stereo_frontend.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/recording.hpp"
#include "rovar/vo/vo_deltas.hpp"
#include "testing/temp_dir.hpp"
#include "vo/synthetic_stereo.hpp"

namespace rovar::vo {
namespace {

using rovar::testing::SyntheticRoom;
using rovar::testing::SyntheticStereo;

constexpr double kPi = 3.14159265358979323846;
constexpr double kRateHz = 30.0;

// Half the T265's resolution keeps the tests fast; same 90 deg field of view.
StereoCamera SmallPinhole() {
  StereoCamera camera;
  camera.width = 424;
  camera.height = 400;
  camera.fx = camera.fy = 212.0;
  camera.cx = 211.5;
  camera.cy = 199.5;
  return camera;
}

// A T265-like fisheye (Kannala-Brandt), at half resolution.
StereoCamera SmallFisheye() {
  StereoCamera camera = SmallPinhole();
  camera.model = CameraModel::kFisheye;
  camera.fx = camera.fy = 143.0;
  camera.fisheye_k = Eigen::Vector4d(-0.004, 0.037, -0.035, 0.0056);
  return camera;
}

// The body pose (world) at frame i of a walk: forward at speed_mps while turning.
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

Pose2 WalkPose(int i, double speed_mps, double yaw_rate_rps) {
  // Closed form of a constant-speed, constant-turn-rate arc from (-1.5, -0.5, 0).
  const double t = i / kRateHz;
  Pose2 p;
  p.yaw = yaw_rate_rps * t;
  if (std::abs(yaw_rate_rps) < 1e-12) {
    p.x = speed_mps * t;
  } else {
    p.x = speed_mps / yaw_rate_rps * std::sin(p.yaw);
    p.y = speed_mps / yaw_rate_rps * (1.0 - std::cos(p.yaw));
  }
  p.x -= 1.5;
  p.y -= 0.5;
  return p;
}

// The pose of b in the body frame of a (planar).
Pose2 Relative(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(b.yaw - a.yaw)};
}

int64_t FrameNs(int i) { return static_cast<int64_t>(std::llround(i * 1e9 / kRateHz)); }

struct RunStats {
  std::vector<FrontendResult> results;
  double max_position_error_m = 0.0;  // against the truth relative to the first frame
  double max_yaw_error_rad = 0.0;
  double path_m = 0.0;
  int keyframes = 0;
  int min_keypoints = 1 << 30;
};

// Tracks frames [0, n) of the walk and compares with the truth in the VO frame (the body
// at frame 0).
RunStats RunWalk(StereoFrontend* frontend,
                 const SyntheticStereo& scene,
                 int n,
                 double speed_mps,
                 double yaw_rate_rps,
                 bool rgbd = false) {
  RunStats stats;
  const Pose2 origin = WalkPose(0, speed_mps, yaw_rate_rps);
  Pose2 previous = origin;
  for (int i = 0; i < n; ++i) {
    const Pose2 truth = WalkPose(i, speed_mps, yaw_rate_rps);
    cv::Mat left, right, depth;
    if (rgbd) {
      scene.Render(truth.x, truth.y, truth.yaw, i, &left, nullptr, &depth);
      stats.results.push_back(frontend->TrackRgbd(FrameNs(i), left, depth));
    } else {
      scene.Render(truth.x, truth.y, truth.yaw, i, &left, &right);
      stats.results.push_back(frontend->Track(FrameNs(i), left, right));
    }
    const FrontendResult& r = stats.results.back();
    const Pose2 expected = Relative(origin, truth);
    stats.max_position_error_m = std::max(
        stats.max_position_error_m, std::hypot(r.sample.x - expected.x, r.sample.y - expected.y));
    stats.max_yaw_error_rad =
        std::max(stats.max_yaw_error_rad, std::abs(WrapAngle(r.sample.yaw - expected.yaw)));
    stats.path_m += std::hypot(truth.x - previous.x, truth.y - previous.y);
    previous = truth;
    stats.keyframes += r.keyframe ? 1 : 0;
    stats.min_keypoints = std::min(stats.min_keypoints, r.keypoints);
  }
  return stats;
}

void Print(const char* name, const RunStats& s) {
  double total_ms = 0.0, stereo_fraction = 0.0;
  for (const FrontendResult& r : s.results) {
    total_ms += r.times.total_ms;
    stereo_fraction += static_cast<double>(r.stereo_points) / std::max(r.features, 1);
  }
  std::printf(
      "%s: %zu frames, path %.2f m, max error %.3f m (%.2f%% of path), yaw %.3f deg, "
      "min M %d, M last %d, stereo/features %.2f, keyframes %d, %.1f ms/frame\n",
      name, s.results.size(), s.path_m, s.max_position_error_m,
      100.0 * s.max_position_error_m / std::max(s.path_m, 1e-9), s.max_yaw_error_rad * 180.0 / kPi,
      s.min_keypoints, s.results.empty() ? 0 : s.results.back().keypoints,
      stereo_fraction / std::max<size_t>(s.results.size(), 1), s.keyframes,
      total_ms / std::max<size_t>(s.results.size(), 1));
}

TEST(StereoFrontendOptions, DefaultsAreValidAndBadValuesAreNamed) {
  StereoFrontendOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  EXPECT_EQ(options.num_features, 900);

  options.num_features = 3;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("num_features"), std::string::npos) << error;

  options = {};
  options.min_depth_m = 5.0;
  options.max_depth_m = 2.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("min_depth_m"), std::string::npos) << error;

  options = {};
  options.stereo_ratio = 1.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("stereo_ratio"), std::string::npos) << error;

  options = {};
  options.init_keypoints = 50;  // under loss_keypoints: would re-initialise into a loss
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("init_keypoints"), std::string::npos) << error;
}

TEST(StereoFrontend, RejectsInvalidCameraOrOptionsWithAClearMessage) {
  StereoCamera camera = SmallPinhole();
  camera.baseline_m = 0.0;
  try {
    StereoFrontend frontend(camera);
    FAIL() << "no error for a zero baseline";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("baseline_m"), std::string::npos) << e.what();
  }
  StereoFrontendOptions options;
  options.ransac_confidence = 1.0;
  try {
    StereoFrontend frontend(SmallPinhole(), options);
    FAIL() << "no error for ransac_confidence 1";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("ransac_confidence"), std::string::npos) << e.what();
  }
}

// A 2 s walk at 1.2 m/s turning 12 deg/s (2.4 m and 24 deg), checked against the truth.
void ExpectWalkRecovered(const StereoFrontendOptions& options, const char* name) {
  const SyntheticStereo scene(SyntheticRoom{}, SmallPinhole());
  StereoFrontend frontend(SmallPinhole(), options);
  const RunStats stats = RunWalk(&frontend, scene, 61, 1.2, 12.0 * kPi / 180.0);
  Print(name, stats);
  for (const FrontendResult& r : stats.results) {
    ASSERT_EQ(r.state, TrackingState::kTracking) << "t " << NsToSeconds(r.t_ns);
    EXPECT_EQ(r.vo_frame, 0);
    EXPECT_FALSE(r.reset);
    EXPECT_FALSE(r.rejected);
    EXPECT_LE(r.keypoints, std::max(r.keyframe_matches, r.stereo_points));
    EXPECT_LE(r.stereo_points, r.features);
    EXPECT_LE(r.features, options.num_features);
    EXPECT_GT(r.times.total_ms, 0.0);
  }
  EXPECT_TRUE(stats.results.front().keyframe);
  EXPECT_EQ(stats.results.front().keypoints, stats.results.front().stereo_points);
  EXPECT_GT(stats.min_keypoints, 150) << "M after outlier rejection";
  EXPECT_GE(stats.keyframes, 4) << "2.4 m and 24 deg: new keyframes on the way";
  EXPECT_LE(stats.keyframes, 30) << "not one every other frame";
  EXPECT_LT(stats.max_position_error_m, 0.03 * stats.path_m) << "path " << stats.path_m << " m";
  EXPECT_LT(stats.max_yaw_error_rad, 1.0 * kPi / 180.0);
  // Outlier rejection removes some matches: M stays under the matches it started from.
  int rejected_matches = 0;
  for (const FrontendResult& r : stats.results) {
    if (!r.keyframe || r.keyframe_matches > 0) rejected_matches += r.keyframe_matches - r.keypoints;
  }
  EXPECT_GT(rejected_matches, 0);
}

TEST(StereoFrontend, RecoversAKnownWalkWithBlockStereo) {
  ExpectWalkRecovered(StereoFrontendOptions{}, "pinhole walk, block stereo");
}

TEST(StereoFrontend, RecoversAKnownWalkWithDescriptorStereo) {
  StereoFrontendOptions options;
  options.stereo_matching = StereoMatching::kDescriptor;
  ExpectWalkRecovered(options, "pinhole walk, descriptor stereo");
}

TEST(StereoMatching, NamesRoundTrip) {
  for (StereoMatching m : {StereoMatching::kBlock, StereoMatching::kDescriptor}) {
    StereoMatching parsed = StereoMatching::kBlock;
    ASSERT_TRUE(ParseStereoMatching(StereoMatchingName(m), &parsed));
    EXPECT_EQ(parsed, m);
  }
  StereoMatching parsed = StereoMatching::kBlock;
  EXPECT_FALSE(ParseStereoMatching("sgbm", &parsed));
}

// A right image whose top half shows another room: the left keypoints there have no true
// match, and the row search must reject (nearly all of) them.
TEST(StereoFrontend, RejectsStereoMatchesThatDoNotAgree) {
  SyntheticRoom other_room;
  other_room.seed = 99;
  const SyntheticStereo scene(SyntheticRoom{}, SmallPinhole());
  const SyntheticStereo other(other_room, SmallPinhole());
  cv::Mat left, right, other_left, other_right;
  scene.Render(0.0, 0.0, 0.2, 0, &left, &right);
  other.Render(0.0, 0.0, 0.2, 0, &other_left, &other_right);
  cv::Mat corrupted = right.clone();
  const cv::Rect top(0, 0, right.cols, right.rows / 2);
  other_right(top).copyTo(corrupted(top));
  for (StereoMatching mode : {StereoMatching::kBlock, StereoMatching::kDescriptor}) {
    SCOPED_TRACE(StereoMatchingName(mode));
    StereoFrontendOptions options;
    options.stereo_matching = mode;
    StereoFrontend good(SmallPinhole(), options), bad(SmallPinhole(), options);
    const FrontendResult r_good = good.Track(FrameNs(0), left, right);
    const FrontendResult r_bad = bad.Track(FrameNs(0), left, corrupted);
    std::printf("%s: stereo points %d of %d (good pair), %d of %d (top half wrong)\n",
                StereoMatchingName(mode), r_good.stereo_points, r_good.features,
                r_bad.stereo_points, r_bad.features);
    EXPECT_GT(r_good.stereo_points, 0.5 * r_good.features);
    EXPECT_LT(r_bad.stereo_points, 0.65 * r_good.stereo_points);
    EXPECT_GT(r_bad.stereo_points, 0.25 * r_good.stereo_points);
  }
}

TEST(StereoFrontend, LosesTrackingInTheDarkAndReinitialisesAtANewOrigin) {
  SyntheticStereo scene(SyntheticRoom{}, SmallPinhole());
  StereoFrontend frontend(SmallPinhole());  // loss: M < 100 for 0.5 s; re-init after 0.3 s
  const double speed = 1.2, turn = 0.1;
  const int dark_from = 15, dark_to = 45, n = 85;  // frames [15, 45) black (1 s)
  std::vector<FrontendResult> results;
  int reset_frame = -1;
  Pose2 reset_truth;
  double max_error_after_reset = 0.0, max_yaw_error_after_reset = 0.0;
  for (int i = 0; i < n; ++i) {
    const Pose2 truth = WalkPose(i, speed, turn);
    scene.room().brightness = (i >= dark_from && i < dark_to) ? 0.0 : 1.0;
    cv::Mat left, right;
    scene.Render(truth.x, truth.y, truth.yaw, i, &left, &right);
    results.push_back(frontend.Track(FrameNs(i), left, right));
    const FrontendResult& r = results.back();
    if (r.reset) {
      ASSERT_EQ(reset_frame, -1) << "one reset only";
      reset_frame = i;
      reset_truth = truth;
    }
    if (reset_frame >= 0) {
      const Pose2 expected = Relative(reset_truth, truth);
      max_error_after_reset = std::max(
          max_error_after_reset, std::hypot(r.sample.x - expected.x, r.sample.y - expected.y));
      max_yaw_error_after_reset =
          std::max(max_yaw_error_after_reset, std::abs(WrapAngle(r.sample.yaw - expected.yaw)));
    }
  }
  // Tracking before the dark, M under the threshold in it, lost 0.5 s after it began.
  for (int i = 0; i < dark_from; ++i) EXPECT_EQ(results[i].state, TrackingState::kTracking);
  for (int i = dark_from; i < dark_to; ++i) EXPECT_LT(results[i].keypoints, 100) << i;
  const int lost_frame = dark_from + 15;  // 0.5 s at 30 Hz
  EXPECT_EQ(results[lost_frame - 1].state, TrackingState::kTracking);
  EXPECT_EQ(results[lost_frame].state, TrackingState::kLost);
  // While lost the pose holds.
  EXPECT_EQ(results[dark_to - 1].sample.x, results[lost_frame].sample.x);
  // Re-initialised 0.3 s after the light came back, in VO frame 1, at the origin.
  EXPECT_EQ(reset_frame, dark_to + 9);
  EXPECT_EQ(frontend.resets(), 1);
  ASSERT_GE(reset_frame, 0);
  const FrontendResult& reset = results[reset_frame];
  EXPECT_EQ(reset.vo_frame, 1);
  EXPECT_TRUE(reset.keyframe);
  EXPECT_EQ(reset.state, TrackingState::kTracking);
  EXPECT_NEAR(reset.sample.x, 0.0, 1e-9);
  EXPECT_NEAR(reset.sample.y, 0.0, 1e-9);
  EXPECT_NEAR(reset.sample.yaw, 0.0, 1e-9);
  for (int i = dark_to; i < reset_frame; ++i) EXPECT_EQ(results[i].state, TrackingState::kLost);
  // The new origin is tracked as well as the first.
  const double path_after = speed * (n - 1 - reset_frame) / kRateHz;
  EXPECT_LT(max_error_after_reset, 0.03 * path_after);
  EXPECT_LT(max_yaw_error_after_reset, 1.0 * kPi / 180.0);
  for (int i = reset_frame; i < n; ++i) EXPECT_GT(results[i].keypoints, 100) << i;

  // The vo.csv stream: every frame (initialised at frame 0), the loss visible in M, and the
  // jump to the new origin marked as a reset by the VO deltas.
  const std::vector<VoSample> samples = ToVoSamples(results, "a0");
  ASSERT_EQ(samples.size(), results.size());
  EXPECT_EQ(samples[0].agent, "a0");
  EXPECT_EQ(samples[reset_frame].t_ns, FrameNs(reset_frame));
  const std::vector<VoDelta> deltas = BodyDeltas(samples);
  int delta_resets = 0;
  for (const VoDelta& d : deltas) delta_resets += d.reset ? 1 : 0;
  EXPECT_EQ(delta_resets, 1);
  EXPECT_TRUE(deltas[reset_frame - 1].reset);

  // ... and it writes as vo.csv: a header and one line per sample.
  const rovar::testing::TempDir dir;
  WriteVoCsv(samples, dir.File("vo.csv"));
  const std::string csv = rovar::testing::ReadFile(dir.File("vo.csv"));
  EXPECT_EQ(csv.rfind("t,agent,x,y,yaw,keypoints\n", 0), 0u) << csv.substr(0, 80);
  EXPECT_EQ(static_cast<size_t>(std::count(csv.begin(), csv.end(), '\n')), samples.size() + 1);
}

TEST(StereoFrontend, WaitsForTextureBeforeInitialising) {
  SyntheticStereo scene(SyntheticRoom{}, SmallPinhole());
  StereoFrontend frontend(SmallPinhole());
  std::vector<FrontendResult> results;
  for (int i = 0; i < 6; ++i) {
    scene.room().contrast = i < 3 ? 0.0 : 1.0;  // blank walls, then texture
    cv::Mat left, right;
    scene.Render(0.0, 0.0, 0.0, i, &left, &right);
    results.push_back(frontend.Track(FrameNs(i), left, right));
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(results[i].state, TrackingState::kNotInitialized);
    EXPECT_EQ(results[i].vo_frame, -1);
    EXPECT_LT(results[i].stereo_points, 150);
  }
  EXPECT_EQ(results[3].state, TrackingState::kTracking);
  EXPECT_EQ(results[3].vo_frame, 0);
  EXPECT_FALSE(results[3].reset) << "the first map is no reset";
  EXPECT_EQ(frontend.resets(), 0);
  const std::vector<VoSample> samples = ToVoSamples(results, "b");
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0].t_ns, FrameNs(3));
  for (const VoSample& s : samples) {
    EXPECT_NEAR(s.x, 0.0, 0.01);  // standing still
    EXPECT_NEAR(s.y, 0.0, 0.01);
    EXPECT_GT(s.keypoints, 150);
  }
}

TEST(StereoFrontend, RejectsBadFramesWithoutChangingState) {
  SyntheticStereo scene(SyntheticRoom{}, SmallPinhole());
  StereoFrontend frontend(SmallPinhole());
  cv::Mat left, right;
  scene.Render(0.0, 0.0, 0.0, 0, &left, &right);
  std::vector<FrontendResult> results;
  results.push_back(frontend.Track(FrameNs(1), left, right));
  ASSERT_EQ(results.back().state, TrackingState::kTracking);
  results.push_back(frontend.Track(FrameNs(2), cv::Mat(), right));                       // empty
  results.push_back(frontend.Track(FrameNs(2), left(cv::Rect(0, 0, 100, 100)), right));  // size
  cv::Mat left_float;
  left.convertTo(left_float, CV_32F);
  results.push_back(frontend.Track(FrameNs(2), left_float, right));  // type
  results.push_back(frontend.Track(FrameNs(1), left, right));        // time repeats
  results.push_back(frontend.TrackRgbd(FrameNs(2), left, left));     // depth not float
  for (size_t i = 1; i < results.size(); ++i) {
    EXPECT_TRUE(results[i].rejected) << i;
    EXPECT_EQ(results[i].state, TrackingState::kTracking);
    EXPECT_EQ(results[i].vo_frame, 0);
  }
  EXPECT_EQ(frontend.rejected_frames(), 5);
  results.push_back(frontend.Track(FrameNs(2), left, right));
  EXPECT_FALSE(results.back().rejected);
  EXPECT_EQ(results.back().state, TrackingState::kTracking);
  EXPECT_GT(results.back().keypoints, 150);
  EXPECT_EQ(ToVoSamples(results, "a").size(), 2u);
}

TEST(StereoFrontend, TracksAFisheyeCameraThroughRectification) {
  const SyntheticStereo scene(SyntheticRoom{}, SmallFisheye());
  StereoFrontend frontend(SmallFisheye());
  EXPECT_EQ(frontend.rectified_camera().model, CameraModel::kPinhole);
  EXPECT_DOUBLE_EQ(frontend.rectified_camera().fx, 143.0);
  const RunStats stats = RunWalk(&frontend, scene, 46, 1.2, -12.0 * kPi / 180.0);
  Print("fisheye walk", stats);
  for (const FrontendResult& r : stats.results) {
    ASSERT_EQ(r.state, TrackingState::kTracking) << "t " << NsToSeconds(r.t_ns);
  }
  EXPECT_GT(stats.min_keypoints, 100);
  EXPECT_LT(stats.max_position_error_m, 0.03 * stats.path_m) << "path " << stats.path_m << " m";
  EXPECT_LT(stats.max_yaw_error_rad, 1.0 * kPi / 180.0);
}

TEST(StereoFrontend, TracksMonocularPlusDepth) {
  const SyntheticStereo scene(SyntheticRoom{}, SmallPinhole());
  StereoFrontend frontend(SmallPinhole());
  const RunStats stats = RunWalk(&frontend, scene, 31, 1.2, 20.0 * kPi / 180.0, /*rgbd=*/true);
  Print("rgbd walk", stats);
  for (const FrontendResult& r : stats.results) {
    ASSERT_EQ(r.state, TrackingState::kTracking) << "t " << NsToSeconds(r.t_ns);
  }
  EXPECT_GT(stats.min_keypoints, 150);
  EXPECT_LT(stats.max_position_error_m, 0.03 * stats.path_m) << "path " << stats.path_m << " m";
  EXPECT_LT(stats.max_yaw_error_rad, 1.0 * kPi / 180.0);
}

TEST(PlanarPoseFromCamera, FollowsTheBodyConventionsOfCameraHpp) {
  StereoCamera camera;
  double x = 0, y = 0, yaw = 0;
  PlanarPoseFromCamera(WorldFromLeftCamera(1.5, -2.0, 0.7, camera), &x, &y, &yaw);
  EXPECT_NEAR(x, 1.5, 1e-12);
  EXPECT_NEAR(y, -2.0, 1e-12);
  EXPECT_NEAR(yaw, 0.7, 1e-12);
}

}  // namespace
}  // namespace rovar::vo
