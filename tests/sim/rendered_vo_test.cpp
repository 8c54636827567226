// The VO module end to end on images: the ORB front end (rovar/vo/stereo_frontend.hpp)
// on frames rendered by the simulator (rovar/sim/camera_render.hpp), and
// `rovar simulate --camera render` (sim::Simulate with camera "render").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "rovar/baselines/vo_only.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/sim/camera_render.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/motion.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/vo/stereo_frontend.hpp"
#include "rovar/vo/vo_deltas.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::sim {
namespace {

using rovar::testing::SourcePath;

// office-1 with one short straight path through the bright open plan (x 3 -> 3 + length).
Environment OfficeWithShortPath(double length_m) {
  Environment env = LoadEnvironment(SourcePath("config/environments/office-1.yaml"));
  Path path;
  path.name = "short";
  path.waypoints = {{3.0, 9.75}, {3.0 + length_m, 9.75}};
  env.paths = {path};
  return env;
}

TEST(RenderedVo, FrontendRecoversTheKnownMotionOnRenderedFrames) {
  const Environment env = OfficeWithShortPath(4.0);
  std::mt19937_64 rng(3);
  MotionOptions motion_options;
  const AgentMotion motion(env.paths.front(), motion_options, rng);
  const vo::StereoCamera camera;
  RenderOptions render;
  const StereoRenderer renderer(env, camera, render);
  // 2 s of walking (60 frames at 30 Hz).
  const std::vector<VoTruth> truths = CameraTruthAlong(env, motion, "favorable", camera.rate_hz,
                                                       motion.start_ns() + SecondsToNs(2.0));
  ASSERT_GE(truths.size(), 55u);
  vo::StereoFrontend frontend(camera);
  std::vector<vo::FrontendResult> results;
  for (size_t k = 0; k < truths.size(); ++k) {
    const StereoFrame frame = renderer.Render(truths[k], static_cast<int64_t>(k));
    results.push_back(frontend.Track(truths[k].t_ns, frame.left, frame.right));
  }
  // Tracked from the first frame on, never reset.
  int first = -1;
  for (size_t k = 0; k < results.size(); ++k) {
    EXPECT_FALSE(results[k].rejected);
    EXPECT_FALSE(results[k].reset) << k;
    if (first < 0 && results[k].state == vo::TrackingState::kTracking) first = static_cast<int>(k);
  }
  ASSERT_GE(first, 0);
  ASSERT_LE(first, 2);
  EXPECT_EQ(frontend.resets(), 0);
  // The planar motion from the first tracked frame to the last, in the first frame's body
  // frame, against the truth.
  const VoTruth& a = truths[first];
  const VoTruth& b = truths.back();
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const double gx = c * (b.x - a.x) + s * (b.y - a.y);
  const double gy = -s * (b.x - a.x) + c * (b.y - a.y);
  const VoSample& va = results[first].sample;
  const VoSample& vb = results.back().sample;
  const double vc = std::cos(va.yaw), vs = std::sin(va.yaw);
  const double ex = vc * (vb.x - va.x) + vs * (vb.y - va.y);
  const double ey = -vs * (vb.x - va.x) + vc * (vb.y - va.y);
  const double path = std::hypot(gx, gy);
  ASSERT_GT(path, 1.2) << "walking from standing";
  const double error = std::hypot(ex - gx, ey - gy);
  const double yaw_error = std::abs(vo::WrapAngle((vb.yaw - va.yaw) - (b.yaw - a.yaw)));
  EXPECT_LT(error / path, 0.03);
  EXPECT_LT(yaw_error, 1.5 * M_PI / 180.0);
  int min_m = 1 << 30;
  for (size_t k = first; k < results.size(); ++k) min_m = std::min(min_m, results[k].keypoints);
  EXPECT_GT(min_m, 150) << "a bright textured room";
  std::printf("[ rendered ] %.2f m walked: position error %.2f%%, yaw error %.2f deg, min M %d\n",
              path, 100.0 * error / path, yaw_error * 180.0 / M_PI, min_m);
}

TEST(RenderedVo, SimulateWithTheRenderedCamera) {
  const Environment env = OfficeWithShortPath(1.5);
  const UwbModelParams uwb = LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  const VoModelParams vo = LoadVoModelParams(SourcePath("config/sim/vo_model.yaml"));
  SimOptions options;
  options.camera = "render";
  options.seed = 5;
  testing::TempDir dir;
  options.rendered.frames_dir = dir.File("frames");
  options.rendered.frames_max = 2;
  RenderedVoReport report;
  const Recording rec = Simulate(env, uwb, vo, options, &report);
  ASSERT_EQ(report.size(), 1u);
  const RenderedVoAgentReport& r = report.at("a0");
  EXPECT_GT(r.frames, 25);
  EXPECT_GE(r.tracked, r.frames - 2);
  EXPECT_EQ(r.resets, 0);
  EXPECT_EQ(static_cast<int>(r.observations.size()), r.tracked);
  EXPECT_GT(r.median_keypoints, 150.0);
  ASSERT_GE(static_cast<int>(rec.vo.size()), r.frames - 2);
  for (const VoSample& s : rec.vo) EXPECT_EQ(s.agent, "a0");
  EXPECT_TRUE(std::filesystem::exists(dir.File("frames/left_000000.png")));
  EXPECT_TRUE(std::filesystem::exists(dir.File("frames/right_000001.png")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("frames/left_000002.png")));
  // The vo baseline runs on it, close to GT over 1.5 m.
  const eval::ErrorStats ate =
      eval::ComputeStats(eval::PooledAteErrors(baselines::VoOnly(rec), rec));
  EXPECT_LT(ate.p90, 0.15);

  // Same seed, same recording.
  options.rendered.frames_dir.clear();
  const Recording again = Simulate(env, uwb, vo, options);
  ASSERT_EQ(again.vo.size(), rec.vo.size());
  for (size_t i = 0; i < rec.vo.size(); ++i) {
    EXPECT_EQ(again.vo[i].t_ns, rec.vo[i].t_ns);
    EXPECT_EQ(again.vo[i].x, rec.vo[i].x);
    EXPECT_EQ(again.vo[i].keypoints, rec.vo[i].keypoints);
  }
  options.camera = "picture";
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("camera"), std::string::npos) << why;
}

}  // namespace
}  // namespace rovar::sim
