#include "rovar/sim/camera_render.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "testing/expect_yaml_error.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A square room [-half, half]^2 with walls on its sides (thickness_m) and, optionally, a
// wall across it at x = front_x (full height, from y = -half to half).
Environment TestRoom(
    double half, double lighting, double texture, double front_x = 0.0, double thickness_m = 0.12) {
  Environment env;
  env.name = "test-room";
  env.file = "test-room.yaml";
  env.ceiling_m = 2.8;
  Room room;
  room.name = "room";
  room.min_xy = Eigen::Vector2d(-half, -half);
  room.max_xy = Eigen::Vector2d(half, half);
  room.lighting = lighting;
  room.texture = texture;
  env.rooms.push_back(room);
  const Eigen::Vector2d c[4] = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  for (int i = 0; i < 4; ++i) {
    Wall w;
    w.a = c[i];
    w.b = c[(i + 1) % 4];
    w.thickness_m = thickness_m;
    w.height_m = 3.0;
    w.material = "drywall";
    env.walls.push_back(w);
  }
  if (front_x > 0.0) {
    Wall w;
    w.a = Eigen::Vector2d(front_x, -half);
    w.b = Eigen::Vector2d(front_x, half);
    w.thickness_m = thickness_m;
    w.height_m = 3.0;
    w.material = "drywall";
    env.walls.push_back(w);
  }
  return env;
}

VoTruth Pose(double x, double y, double yaw, double speed = 0.0, double yaw_rate = 0.0) {
  VoTruth t;
  t.x = x;
  t.y = y;
  t.yaw = yaw;
  t.speed_mps = speed;
  t.yaw_rate_rps = yaw_rate;
  return t;
}

struct OrbCounts {
  int left_keypoints = 0;
  int stereo_matches = 0;
};

// ORB(1500) on both images; a left keypoint is stereo-matched when the best right
// keypoint of the same octave within 2 px of its row and with a disparity in
// [-1, fx b / 0.3 m] is within Hamming 50 and better than 0.9 x the second best.
OrbCounts CountOrb(const StereoFrame& f, const vo::StereoCamera& camera) {
  auto orb = cv::ORB::create(1500);
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  orb->detectAndCompute(f.left, cv::noArray(), kl, dl);
  orb->detectAndCompute(f.right, cv::noArray(), kr, dr);
  const double max_disparity = camera.fx * camera.baseline_m / 0.3;
  OrbCounts out;
  out.left_keypoints = static_cast<int>(kl.size());
  for (size_t i = 0; i < kl.size(); ++i) {
    int best = 256, second = 256;
    for (size_t j = 0; j < kr.size(); ++j) {
      const double d = kl[i].pt.x - kr[j].pt.x;
      if (std::abs(kl[i].pt.y - kr[j].pt.y) > 2.0 || d < -1.0 || d > max_disparity ||
          kl[i].octave != kr[j].octave) {
        continue;
      }
      const int h = static_cast<int>(
          cv::norm(dl.row(static_cast<int>(i)), dr.row(static_cast<int>(j)), cv::NORM_HAMMING));
      if (h < best) {
        second = best;
        best = h;
      } else if (h < second) {
        second = h;
      }
    }
    if (best <= 50 && best < 0.9 * second) ++out.stereo_matches;
  }
  return out;
}

float BilinearAt(const cv::Mat& m, double x, double y) {
  cv::Mat patch;
  cv::getRectSubPix(m, cv::Size(1, 1), cv::Point2f(static_cast<float>(x), static_cast<float>(y)),
                    patch);
  return patch.at<float>(0, 0);
}

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= a.size();
  mb /= b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// Mean |Laplacian| of the image: a sharpness measure.
double Sharpness(const cv::Mat& image) {
  cv::Mat lap;
  cv::Laplacian(image, lap, CV_32F);
  return cv::mean(cv::abs(lap))[0];
}

TEST(CameraRender, SameSeedGivesIdenticalImages) {
  const Environment env = TestRoom(5.0, 0.8, 0.7);
  const vo::StereoCamera camera;
  RenderOptions options;
  const StereoRenderer a(env, camera, options);
  const StereoRenderer b(env, camera, options);
  const VoTruth pose = Pose(0.3, -0.5, 0.4, 1.4, 0.5);
  const StereoFrame fa = a.Render(pose, 12);
  const StereoFrame fb = b.Render(pose, 12);
  ASSERT_EQ(fa.left.type(), CV_8UC1);
  ASSERT_EQ(fa.left.rows, camera.height);
  ASSERT_EQ(fa.left.cols, camera.width);
  EXPECT_EQ(cv::norm(fa.left, fb.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(fa.right, fb.right, cv::NORM_INF), 0.0);
  EXPECT_EQ(fa.exposure_ms, fb.exposure_ms);
  // Another frame index (or noise seed) gives other noise on the same scene.
  const StereoFrame fc = a.Render(pose, 13);
  EXPECT_GT(cv::norm(fa.left, fc.left, cv::NORM_L1), 0.0);
  EXPECT_LT(std::abs(cv::mean(fa.left)[0] - cv::mean(fc.left)[0]), 0.5);
  options.noise_seed = 2;
  const StereoFrame fd = StereoRenderer(env, camera, options).Render(pose, 12);
  EXPECT_GT(cv::norm(fa.left, fd.left, cv::NORM_L1), 0.0);
}

TEST(CameraRender, PinholeWallAppearsWhereTheModelSays) {
  const double wall_x = 2.5, thickness = 0.2;
  const double face = wall_x - 0.5 * thickness;  // the face towards the camera
  const Environment env = TestRoom(10.0, 1.0, 0.8, wall_x, thickness);
  const vo::StereoCamera camera;
  const StereoRenderer renderer(env, camera, RenderOptions());
  const CameraView left = renderer.RenderView(0.0, 0.0, 0.0, false);
  const CameraView right = renderer.RenderView(0.0, 0.0, 0.0, true);
  const int u = 424;
  // Depth of the wall.
  EXPECT_NEAR(left.depth.at<float>(static_cast<int>(camera.cy), u), face, 1e-3);
  // Wall / floor boundary: the last wall row is floor(cy + fy h / d); the row below
  // sees the floor, at depth fy h / (v - cy).
  const double h = camera.height_m, up = env.ceiling_m - camera.height_m;
  const double v_floor = camera.cy + camera.fy * h / face;
  const int last_wall = static_cast<int>(std::floor(v_floor));
  EXPECT_NEAR(left.depth.at<float>(last_wall, u), face, 1e-4);
  const int below = last_wall + 1;
  EXPECT_NEAR(left.depth.at<float>(below, u), camera.fy * h / (below - camera.cy), 1e-4);
  EXPECT_GT(face - left.depth.at<float>(below, u), 1e-3);
  // Wall / ceiling boundary: the first wall row is ceil(cy - fy (ceiling - h) / d).
  const double v_ceiling = camera.cy - camera.fy * up / face;
  const int first_wall = static_cast<int>(std::ceil(v_ceiling));
  EXPECT_NEAR(left.depth.at<float>(first_wall, u), face, 1e-4);
  const int above = first_wall - 1;
  EXPECT_NEAR(left.depth.at<float>(above, u), camera.fy * up / (camera.cy - above), 1e-4);
  EXPECT_GT(face - left.depth.at<float>(above, u), 1e-3);

  // Stereo disparity of the wall: fx b / d, found by a sub-pixel search along rows
  // (coarse, then fine around the best).
  const double expected = camera.fx * camera.baseline_m / face;
  auto cost = [&](double d) {
    double sum = 0.0;
    for (int v = 250; v <= 550; v += 10) {
      const float* l = left.radiance.ptr<float>(v);
      const float* r = right.radiance.ptr<float>(v);
      for (int x = 250; x <= 600; ++x) {
        const double xr = x - d;
        const int i = static_cast<int>(std::floor(xr));
        const double a = xr - i;
        const double diff = l[x] - ((1.0 - a) * r[i] + a * r[i + 1]);
        sum += diff * diff;
      }
    }
    return sum;
  };
  double best_d = 0.0, best_cost = 1e300;
  for (double d = 5.0; d <= 25.0; d += 0.25) {
    if (const double c = cost(d); c < best_cost) {
      best_cost = c;
      best_d = d;
    }
  }
  const double coarse = best_d;
  for (double d = coarse - 0.3; d <= coarse + 0.3; d += 0.01) {
    if (const double c = cost(d); c < best_cost) {
      best_cost = c;
      best_d = d;
    }
  }
  EXPECT_NEAR(best_d, expected, 0.05) << "expected disparity " << expected << " px";
}

TEST(CameraRender, FisheyeWallBaseMatchesOpenCvProjection) {
  const double wall_x = 2.0, face = wall_x - 0.06;
  const Environment env = TestRoom(10.0, 1.0, 0.8, wall_x);
  vo::StereoCamera camera;
  camera.model = vo::CameraModel::kFisheye;
  camera.fx = camera.fy = 286.0;
  camera.fisheye_k << -0.0074, 0.043, -0.041, 0.0076;  // T265-like
  const StereoRenderer renderer(env, camera, RenderOptions());
  const CameraView view = renderer.RenderView(0.0, 0.0, 0.0, false);
  // The wall base straight ahead, (0, h, d) in the camera frame, through cv::fisheye.
  const std::vector<cv::Point3d> points = {{0.0, camera.height_m, face}};
  std::vector<cv::Point2d> projected;
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const cv::Vec4d d(camera.fisheye_k[0], camera.fisheye_k[1], camera.fisheye_k[2],
                    camera.fisheye_k[3]);
  cv::fisheye::projectPoints(points, projected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d);
  const int u = static_cast<int>(std::lround(projected[0].x));
  int last_wall = -1;
  for (int v = static_cast<int>(camera.cy); v < camera.height; ++v) {
    const float z = view.depth.at<float>(v, u);
    if (std::abs(z - face) < 0.01) last_wall = v;
  }
  EXPECT_NEAR(last_wall + 0.5, projected[0].y, 1.0);
  EXPECT_NEAR(view.depth.at<float>(static_cast<int>(camera.cy), u), face, 1e-2);
  // The corners lie outside this lens's field of view: black, no depth.
  EXPECT_EQ(view.radiance.at<float>(0, 0), 0.0f);
  EXPECT_EQ(view.depth.at<float>(camera.height - 1, camera.width - 1), 0.0f);
  EXPECT_GT(view.radiance.at<float>(static_cast<int>(camera.cy), 100), 0.0f);
}

TEST(CameraRender, WallFacesTakeTheLightOfTheirSide) {
  // Two rooms split by a wall at x = 0: bright to the west, dim to the east.
  Environment env = TestRoom(6.0, 1.0, 0.7);
  env.rooms[0].max_xy.x() = 0.0;
  Room east = env.rooms[0];
  east.name = "east";
  east.min_xy.x() = 0.0;
  east.max_xy.x() = 6.0;
  east.lighting = 0.2;
  env.rooms.push_back(east);
  Wall split;
  split.a = Eigen::Vector2d(0.0, -6.0);
  split.b = Eigen::Vector2d(0.0, 6.0);
  env.walls.push_back(split);
  const vo::StereoCamera camera;
  const StereoRenderer renderer(env, camera, RenderOptions());
  const cv::Rect wall_region(300, 300, 250, 150);
  const double from_west =
      cv::mean(renderer.RenderView(-2.0, 0.0, 0.0, false).radiance(wall_region))[0];
  const double from_east =
      cv::mean(renderer.RenderView(2.0, 0.0, kPi, false).radiance(wall_region))[0];
  const double expected = std::pow(0.2, RenderParams().light_gamma);  // irradiance ratio
  EXPECT_NEAR(from_east / from_west, expected, 0.3 * expected);
}

TEST(CameraRender, TextureIsFixedInTheWorld) {
  // A wall point seen from two poses 0.6 m apart looks the same: view 2 warped by the
  // known motion correlates with view 1, far better than unwarped.
  const double face = 3.0 - 0.06;
  const Environment env = TestRoom(10.0, 1.0, 1.0, 3.0);
  const vo::StereoCamera camera;
  const StereoRenderer renderer(env, camera, RenderOptions());
  const double step = 0.6;
  const CameraView v1 = renderer.RenderView(0.0, 0.2, 0.0, false);
  const CameraView v2 = renderer.RenderView(step, 0.2, 0.0, false);
  const double scale = face / (face - step);
  std::vector<double> a, warped, unwarped;
  for (int v = 300; v <= 500; v += 2) {
    for (int u = 250; u <= 600; u += 2) {
      a.push_back(v1.radiance.at<float>(v, u));
      warped.push_back(BilinearAt(v2.radiance, camera.cx + (u - camera.cx) * scale,
                                  camera.cy + (v - camera.cy) * scale));
      unwarped.push_back(v2.radiance.at<float>(v, u));
    }
  }
  const double c_warped = Correlation(a, warped), c_unwarped = Correlation(a, unwarped);
  EXPECT_GT(c_warped, 0.9);
  EXPECT_LT(c_unwarped, 0.5);
  std::printf("world-fixed texture: correlation %.3f warped, %.3f unwarped\n", c_warped,
              c_unwarped);
}

TEST(CameraRender, BlankRoomGivesFewKeypoints) {
  const vo::StereoCamera camera;
  const VoTruth pose = Pose(-1.0, 0.5, 0.3);
  const StereoFrame blank =
      StereoRenderer(TestRoom(4.0, 1.0, 0.0), camera, RenderOptions()).Render(pose, 0);
  const StereoFrame rich =
      StereoRenderer(TestRoom(4.0, 1.0, 1.0), camera, RenderOptions()).Render(pose, 0);
  const OrbCounts b = CountOrb(blank, camera), r = CountOrb(rich, camera);
  std::printf("texture 0: %d keypoints, %d stereo matches; texture 1: %d, %d\n", b.left_keypoints,
              b.stereo_matches, r.left_keypoints, r.stereo_matches);
  EXPECT_LT(b.left_keypoints, 150);
  EXPECT_GT(r.left_keypoints, 5 * std::max(1, b.left_keypoints));
  EXPECT_GT(r.stereo_matches, 300);
}

TEST(CameraRender, MotionBlurGrowsWithSpeedAndTurnRate) {
  const Environment env = TestRoom(5.0, 0.9, 0.8);
  const vo::StereoCamera camera;
  RenderOptions options;
  options.sensor_noise = false;
  const StereoRenderer renderer(env, camera, options);
  double last_sharpness = 1e300, last_blur = -1.0;
  for (const double speed : {0.0, 1.4, 3.0}) {
    const StereoFrame f = renderer.Render(Pose(-2.0, 0.0, 0.0, speed, speed / 3.0), 0);
    const double s = Sharpness(f.left);
    std::printf("speed %.1f m/s: sharpness %.2f, longest streak %.2f px, exposure %.2f ms\n", speed,
                s, f.max_blur_px, f.exposure_ms);
    EXPECT_LT(s, last_sharpness) << "speed " << speed;
    EXPECT_GT(f.max_blur_px, last_blur) << "speed " << speed;
    last_sharpness = s;
    last_blur = f.max_blur_px;
  }
  EXPECT_GT(last_blur, 2.0);
  // Turning on the spot blurs too; motion_blur = false turns it off.
  const double still = Sharpness(renderer.Render(Pose(-2.0, 0.0, 0.0), 0).left);
  EXPECT_LT(Sharpness(renderer.Render(Pose(-2.0, 0.0, 0.0, 0.0, 2.0), 0).left), 0.9 * still);
  options.motion_blur = false;
  const StereoFrame off =
      StereoRenderer(env, camera, options).Render(Pose(-2.0, 0.0, 0.0, 3.0, 1.0), 0);
  EXPECT_EQ(off.max_blur_px, 0.0);
  EXPECT_NEAR(Sharpness(off.left), still, 0.02 * still);
}

TEST(CameraRender, DimRoomIsDarkerNoisierAndHasFewerKeypoints) {
  const vo::StereoCamera camera;
  const VoTruth pose = Pose(-1.0, 0.5, 0.3);
  const StereoFrame bright =
      StereoRenderer(TestRoom(4.0, 0.9, 0.7), camera, RenderOptions()).Render(pose, 0);
  const StereoFrame dim =
      StereoRenderer(TestRoom(4.0, 0.15, 0.7), camera, RenderOptions()).Render(pose, 0);
  EXPECT_GT(dim.exposure_ms * dim.gain, 5.0 * bright.exposure_ms * bright.gain);
  EXPECT_LT(cv::mean(dim.left)[0], cv::mean(bright.left)[0]);
  const OrbCounts b = CountOrb(bright, camera), d = CountOrb(dim, camera);
  std::printf("bright room: %d keypoints, %d matches; dim room: %d, %d\n", b.left_keypoints,
              b.stereo_matches, d.left_keypoints, d.stereo_matches);
  EXPECT_LT(d.left_keypoints, b.left_keypoints);
  EXPECT_LT(d.stereo_matches, b.stereo_matches);
}

// The calibration evidence: office-1's corridor, eastern part, walking east: favorable
// (lighting 0.9) vs practical (the dim zone, lighting 0.15). The paper: ~570 vs ~250
// matched keypoints. Also prints the render time per stereo pair.
TEST(CameraRenderCalibration, Office1BrightVsDim) {
  const Environment env = LoadEnvironment(testing::SourcePath("config/environments/office-1.yaml"));
  const vo::StereoCamera camera;
  double mean_matches[2] = {0, 0}, mean_keypoints[2] = {0, 0};
  double render_ms = 0.0;
  int rendered = 0;
  const char* conditions[2] = {"favorable", "practical"};
  for (int c = 0; c < 2; ++c) {
    RenderOptions options;
    options.conditions = conditions[c];
    const StereoRenderer renderer(env, camera, options);
    const double xs[] = {22.5, 24.0, 25.5, 27.0};
    for (const double x : xs) {
      const auto start = std::chrono::steady_clock::now();
      const StereoFrame f = renderer.Render(Pose(x, 5.25, 0.0, 1.4, 0.0), rendered);
      render_ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      ++rendered;
      const OrbCounts counts = CountOrb(f, camera);
      mean_matches[c] += counts.stereo_matches / 4.0;
      mean_keypoints[c] += counts.left_keypoints / 4.0;
      std::printf(
          "%-9s x %.1f: exposure %5.2f ms gain %.2f mean %3.0f DN, keypoints %4d, "
          "stereo matches %4d\n",
          conditions[c], x, f.exposure_ms, f.gain, cv::mean(f.left)[0], counts.left_keypoints,
          counts.stereo_matches);
    }
  }
  // Light is per surface point: from the bright west corridor the dim zone's far end
  // looks dark under practical conditions, the near floor does not change.
  {
    RenderOptions favorable, practical;
    practical.conditions = "practical";
    const CameraView fv = StereoRenderer(env, camera, favorable).RenderView(12.0, 5.25, 0.0, false);
    const CameraView pv = StereoRenderer(env, camera, practical).RenderView(12.0, 5.25, 0.0, false);
    const cv::Rect far_end(400, 380, 48, 40), near_floor(300, 700, 248, 100);
    EXPECT_LT(cv::mean(pv.radiance(far_end))[0], 0.3 * cv::mean(fv.radiance(far_end))[0]);
    EXPECT_NEAR(cv::mean(pv.radiance(near_floor))[0], cv::mean(fv.radiance(near_floor))[0], 1e-6);
  }
  // Raw ORB stereo matches of single pairs (1500 features). The paper's ~570 vs ~250
  // are the front end's tracked M, which config/sim/camera_render.yaml is calibrated to
  // through `rovar vo-report` (565 vs 222); these raw matches are the renderer's own
  // regression figures at that calibration (959 vs 414 when it was set).
  std::printf(
      "office-1 corridor east: bright %.0f keypoints / %.0f stereo matches, dim %.0f / %.0f; "
      "render %.1f ms per stereo pair (848x800)\n",
      mean_keypoints[0], mean_matches[0], mean_keypoints[1], mean_matches[1], render_ms / rendered);
  EXPECT_GT(mean_matches[0], 800.0);
  EXPECT_LT(mean_matches[0], 1150.0);
  EXPECT_GT(mean_matches[1], 300.0);
  EXPECT_LT(mean_matches[1], 550.0);
  EXPECT_LT(mean_matches[1], 0.6 * mean_matches[0]);
  EXPECT_LT(mean_keypoints[1], mean_keypoints[0]);
}

TEST(CameraRender, CameraTruthFollowsTheSimulatorGrid) {
  const Environment env = LoadEnvironment(testing::SourcePath("config/environments/office-1.yaml"));
  std::mt19937_64 rng(7);
  MotionOptions motion_options;
  const AgentMotion motion(*env.FindPath("corridor"), motion_options, rng);
  const std::vector<VoTruth> truths = CameraTruthAlong(env, motion, "practical", 30.0);
  ASSERT_GT(truths.size(), 100u);
  EXPECT_EQ(truths.front().t_ns, motion.start_ns());
  EXPECT_LE(truths.back().t_ns, motion.end_ns());
  EXPECT_GT(truths.back().t_ns + 1'000'000'000 / 30, motion.end_ns());
  bool saw_dim = false;
  for (size_t k = 0; k < truths.size(); ++k) {
    const VoTruth& t = truths[k];
    EXPECT_EQ(t.t_ns, motion.start_ns() + std::llround(k * 1e9 / 30.0));
    const MotionState s = motion.At(t.t_ns);
    EXPECT_EQ(t.x, s.x);
    EXPECT_EQ(t.speed_mps, s.speed_mps);
    EXPECT_EQ(t.lighting, env.LightingAt(Eigen::Vector2d(t.x, t.y), "practical"));
    EXPECT_EQ(t.texture, env.TextureAt(Eigen::Vector2d(t.x, t.y)));
    saw_dim = saw_dim || t.lighting < 0.2;
  }
  EXPECT_TRUE(saw_dim);
}

TEST(CameraRender, SequenceCallbackAndClip) {
  const Environment env = TestRoom(5.0, 0.8, 0.7);
  vo::StereoCamera camera;
  camera.width = 160;
  camera.height = 120;
  camera.fx = camera.fy = 80.0;
  camera.cx = 79.5;
  camera.cy = 59.5;
  const StereoRenderer renderer(env, camera, RenderOptions());
  std::vector<VoTruth> truths;
  for (int k = 0; k < 10; ++k) truths.push_back(Pose(-2.0 + 0.05 * k, 0.0, 0.1 * k, 1.4, 0.3));
  std::vector<StereoFrame> frames;
  const int64_t n = RenderSequence(
      renderer, truths,
      [&](const StereoFrame& f) {
        frames.push_back(f);
        return frames.size() < 6;
      },
      100);
  EXPECT_EQ(n, 6);
  ASSERT_EQ(frames.size(), 6u);
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].index, 100 + static_cast<int64_t>(k));
    EXPECT_EQ(frames[k].truth.yaw, truths[k].yaw);
  }
  testing::TempDir dir;
  const std::string clip = dir.File("clip");
  EXPECT_EQ(WriteClip(frames, clip, 2, 2), 2);
  const cv::Mat read = cv::imread(clip + "/left_000100.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(cv::norm(read, frames[0].left, cv::NORM_INF), 0.0);
  EXPECT_FALSE(cv::imread(clip + "/right_000102.png").empty());
  EXPECT_TRUE(cv::imread(clip + "/left_000104.png").empty());  // max_frames 2
  testing::WriteFile(dir.File("file"), "x");
  EXPECT_THROW(WriteStereoPng(frames[0], dir.File("file") + "/sub"), DataError);
}

// Expects `f` to throw DataError whose message contains `text`.
template <typename F>
void ExpectError(F f, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "expected DataError containing '" << text << "'";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(CameraRender, CommittedParameterFileIsTheDefaults) {
  const RenderParams committed =
      LoadRenderParams(testing::SourcePath("config/sim/camera_render.yaml"));
  EXPECT_TRUE(committed == RenderParams());
  testing::TempDir dir;
  RenderParams params;
  params.detail_gain = 0.1 + 1.0 / 3.0;  // needs all 17 digits
  params.tile_texels = 256;
  SaveRenderParams(params, dir.File("render.yaml"));
  EXPECT_TRUE(LoadRenderParams(dir.File("render.yaml")) == params);
  EXPECT_FALSE(LoadRenderParams(dir.File("render.yaml")) == RenderParams());
}

TEST(CameraRender, ParameterFileErrorsNameTheKey) {
  testing::TempDir dir;
  SaveRenderParams(RenderParams(), dir.File("good.yaml"));
  const std::string good = testing::ReadFile(dir.File("good.yaml"));
  const auto expect_error = [](const std::string& yaml, const std::string& field,
                               const std::string& message) {
    testing::ExpectYamlError(
        yaml, [](const std::string& path) { LoadRenderParams(path); }, field, message);
  };
  expect_error(good + "gamma: 1\n", "gamma", "unknown key");
  expect_error(good + "detail_gain: 1\n", "detail_gain", "duplicate key");
  std::string text = good;
  size_t at = text.find("tile_texels:");
  text.replace(at, text.find('\n', at) - at, "tile_texels: 512.5");
  expect_error(text, "tile_texels", "expected an integer");
  text = good;
  at = text.find("read_noise_e:");
  text.erase(at, text.find('\n', at) - at + 1);
  expect_error(text, "read_noise_e", "missing key");
  text = good;
  at = text.find("max_gain:");
  text.replace(at, text.find('\n', at) - at, "max_gain: 0.5");
  expect_error(text, "", "max_gain must be in [1, 1000]");
}

TEST(CameraRender, InvalidInputsAreRejectedClearly) {
  const Environment env = TestRoom(5.0, 0.8, 0.7);
  const vo::StereoCamera good;
  RenderOptions options;
  vo::StereoCamera camera = good;
  camera.fx = 0.0;
  ExpectError([&] { const StereoRenderer r(env, camera, options); },
              "focal lengths must be positive");
  camera = good;
  camera.height_m = 3.0;
  ExpectError([&] { const StereoRenderer r(env, camera, options); }, "must be under the ceiling");
  Environment empty = env;
  empty.rooms.clear();
  ExpectError([&] { const StereoRenderer r(empty, good, options); }, "at least one room");
  options.conditions = "dusk";
  ExpectError([&] { const StereoRenderer r(env, good, options); }, "favorable or practical");
  options = RenderOptions();
  options.params.tile_texels = 500;
  ExpectError([&] { const StereoRenderer r(env, good, options); },
              "tile_texels must be a power of two");
  options = RenderOptions();
  options.params.max_exposure_ms = 0.01;
  ExpectError([&] { const StereoRenderer r(env, good, options); },
              "min_exposure_ms <= max_exposure_ms");
  options = RenderOptions();
  options.params.light_gamma = std::nan("");
  ExpectError([&] { const StereoRenderer r(env, good, options); }, "finite");
  const StereoRenderer renderer(env, good, RenderOptions());
  ExpectError([&] { renderer.Render(Pose(std::nan(""), 0.0, 0.0), 3); }, "frame 3");
  ExpectError([&] { renderer.Render(Pose(0.0, 0.0, 0.0, INFINITY), 0); }, "must be finite");
  ExpectError([&] { renderer.Render(Pose(2e4, 0.0, 0.0), 0); }, "<= 10000 m");
  std::string error;
  EXPECT_TRUE(RenderOptions().IsValid(&error)) << error;
}

}  // namespace
}  // namespace rovar::sim
