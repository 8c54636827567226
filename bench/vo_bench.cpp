// VO front-end benchmark (the paper's Fig. 12a): vo::StereoFrontend time per frame at
// 848x800 against the ORB feature budget (500, 900, 1500, 2000), on one OpenCV thread
// (threads:1) and with OpenCV's default threads (threads:0), for both stereo modes
// (stereo:0 block search, the default; stereo:1 ORB descriptors on both images, as
// ORB-SLAM3). The paper reports 43.67 ms per frame for VO on a desktop (75 ms on a TX2)
// at 900 features; the target here is <= 15 ms per frame at 900 features on one core.
// Counters: paper_ratio = mean per-frame wall time (FrontendResult::times.total_ms) over
// 43.67 ms; *_ms the mean stage times; M, features, stereo_pts the mean counts;
// untracked the fraction of frames not tracked; fast_corners the mean FAST(20) corners
// of a full-resolution left image (how much texture the scene has).
//
// Frames: a walk (1.2 m/s, 12 deg/s) through the synthetic textured box room of
// tests/vo/synthetic_stereo.hpp, rendered once before timing and played back and forth
// (so the motion stays continuous and the front end keeps tracking).
// Run: build/bench/bench_vo   (--benchmark_filter=threads:1 for the one-core rows)
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <vector>

#include "rovar/vo/stereo_frontend.hpp"
#include "vo/synthetic_stereo.hpp"

namespace {

constexpr double kPaperDesktopMs = 43.67;
constexpr int kFrames = 24;

struct Frames {
  std::vector<cv::Mat> left, right;
  double fast_corners = 0.0;  // mean FAST(20) corners of a left image at full resolution
};

// The walk rendered in a room whose tiles carry texture with probability poster_density
// (0.5: about half of each surface textured, the rest plain; 0.75: the tests' dense room).
Frames RenderWalk(double poster_density) {
  const rovar::vo::StereoCamera camera;  // 848 x 800, T265-like pinhole after rectification
  rovar::testing::SyntheticRoom room;
  room.poster_density = poster_density;
  const rovar::testing::SyntheticStereo scene(room, camera);
  Frames out;
  for (int i = 0; i < kFrames; ++i) {
    const double t = i / camera.rate_hz, yaw = 12.0 * M_PI / 180.0 * t;
    const double r = 1.2 / (12.0 * M_PI / 180.0);
    cv::Mat left, right;
    scene.Render(-1.5 + r * std::sin(yaw), -0.5 + r * (1.0 - std::cos(yaw)), yaw, i, &left, &right);
    std::vector<cv::KeyPoint> corners;
    cv::FAST(left, corners, 20, true);
    out.fast_corners += static_cast<double>(corners.size()) / kFrames;
    out.left.push_back(left);
    out.right.push_back(right);
  }
  return out;
}

const Frames& TypicalFrames() {
  static const Frames frames = RenderWalk(0.5);
  return frames;
}

const Frames& DenseFrames() {
  static const Frames frames = RenderWalk(0.75);
  return frames;
}

// Frame index k of the back-and-forth playback 0, 1, ..., n-1, n-2, ..., 1, 0, 1, ...
int PingPong(int64_t k, int n) {
  const int64_t period = 2 * (n - 1);
  const int64_t j = k % period;
  return static_cast<int>(j < n ? j : period - j);
}

void SetThreads(int threads) { cv::setNumThreads(threads > 0 ? threads : -1); }

void RunFrontend(benchmark::State& state, const Frames& frames) {
  SetThreads(static_cast<int>(state.range(1)));
  rovar::vo::StereoFrontendOptions options;
  options.num_features = static_cast<int>(state.range(0));
  options.stereo_matching = state.range(2) == 0 ? rovar::vo::StereoMatching::kBlock
                                                : rovar::vo::StereoMatching::kDescriptor;
  rovar::vo::StereoFrontend frontend(rovar::vo::StereoCamera{}, options);
  int64_t k = 0;
  double total_ms = 0, extract_ms = 0, stereo_ms = 0, match_ms = 0, pose_ms = 0;
  double keypoints = 0, features = 0, stereo_points = 0, lost = 0;
  for (auto _ : state) {
    const int i = PingPong(k, kFrames);
    const rovar::vo::FrontendResult r =
        frontend.Track(static_cast<int64_t>(k + 1) * 33'333'333, frames.left[i], frames.right[i]);
    ++k;
    total_ms += r.times.total_ms;
    extract_ms += r.times.extract_ms;
    stereo_ms += r.times.stereo_ms;
    match_ms += r.times.match_ms;
    pose_ms += r.times.pose_ms;
    keypoints += r.keypoints;
    features += r.features;
    stereo_points += r.stereo_points;
    lost += r.state != rovar::vo::TrackingState::kTracking ? 1 : 0;
  }
  const double n = static_cast<double>(k);
  state.counters["M"] = keypoints / n;
  state.counters["features"] = features / n;
  state.counters["stereo_pts"] = stereo_points / n;
  state.counters["untracked"] = lost / n;
  state.counters["extract_ms"] = extract_ms / n;
  state.counters["stereo_ms"] = stereo_ms / n;
  state.counters["match_ms"] = match_ms / n;
  state.counters["pose_ms"] = pose_ms / n;
  state.counters["paper_ratio"] = total_ms / n / kPaperDesktopMs;
  state.counters["fast_corners"] = frames.fast_corners;
  SetThreads(0);
}

// stereo: 0 = block search (the default), 1 = ORB descriptors on both images.
void BM_StereoFrontend(benchmark::State& state) { RunFrontend(state, TypicalFrames()); }
BENCHMARK(BM_StereoFrontend)
    ->ArgNames({"features", "threads", "stereo"})
    ->ArgsProduct({{500, 900, 1500, 2000}, {1, 0}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same at 900 features on one thread in the denser room of the tests.
void BM_StereoFrontendDense(benchmark::State& state) { RunFrontend(state, DenseFrames()); }
BENCHMARK(BM_StereoFrontendDense)
    ->ArgNames({"features", "threads", "stereo"})
    ->ArgsProduct({{900}, {1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// ORB alone on one 848x800 image (the largest stage), for the breakdown.
void BM_OrbOneImage(benchmark::State& state) {
  const Frames& frames = TypicalFrames();
  SetThreads(1);
  cv::Ptr<cv::ORB> orb = cv::ORB::create(static_cast<int>(state.range(0)), 1.2f, 8, 19, 0, 2,
                                         cv::ORB::HARRIS_SCORE, 31, 20);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  int64_t k = 0;
  for (auto _ : state) {
    orb->detectAndCompute(frames.left[k++ % kFrames], cv::noArray(), keypoints, descriptors);
    benchmark::DoNotOptimize(descriptors.data);
  }
  state.counters["keypoints"] = static_cast<double>(keypoints.size());
  state.counters["fast_corners"] = frames.fast_corners;
  SetThreads(0);
}
BENCHMARK(BM_OrbOneImage)
    ->ArgName("features")
    ->Arg(500)
    ->Arg(900)
    ->Arg(1500)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
