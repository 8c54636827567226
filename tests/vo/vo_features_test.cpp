#include "rovar/vo/vo_features.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "rovar/error.hpp"
#include "rovar/rf/epochs.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/vo/camera.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::vo {
namespace {

// A VO stream at 30 Hz in a VO frame rotated by frame_yaw and offset by (ox, oy): the body
// moves at speed v along its heading, which turns at rate w.
std::vector<VoSample> Stream(
    double seconds, double v, double w, double frame_yaw = 0.7, double ox = 3.0, double oy = -2.0) {
  std::vector<VoSample> out;
  double x = 0.0, y = 0.0, yaw = 0.0;
  const double dt = 1.0 / 30.0;
  for (int i = 0; i * dt <= seconds + 1e-9; ++i) {
    VoSample s;
    s.t_ns = SecondsToNs(10.0 + i * dt);
    s.agent = "a0";
    const double c = std::cos(frame_yaw), sn = std::sin(frame_yaw);
    s.x = ox + c * x - sn * y;
    s.y = oy + sn * x + c * y;
    s.yaw = WrapAngle(frame_yaw + yaw);
    s.keypoints = 500;
    out.push_back(s);
    // Exact constant-twist motion over dt.
    if (std::abs(w) > 1e-12) {
      x += v / w * (std::sin(yaw + w * dt) - std::sin(yaw));
      y += v / w * (std::cos(yaw) - std::cos(yaw + w * dt));
    } else {
      x += v * dt * std::cos(yaw);
      y += v * dt * std::sin(yaw);
    }
    yaw += w * dt;
  }
  return out;
}

std::vector<int64_t> Times(double from_s, double to_s, double rate_hz) {
  std::vector<int64_t> t;
  for (int i = 0; from_s + i / rate_hz <= to_s + 1e-9; ++i)
    t.push_back(SecondsToNs(from_s + i / rate_hz));
  return t;
}

TEST(VoFeatures, StraightMotionAtFusionTimesBetweenCameraFrames) {
  const std::vector<VoSample> stream = Stream(4.0, 1.2, 0.0);
  const std::vector<int64_t> times = Times(10.51, 13.5, 15.0);  // off the camera times
  const std::vector<VoFeatures> f = ComputeVoFeatures(stream, times);
  ASSERT_EQ(f.size(), times.size() - 1);
  for (const VoFeatures& g : f) {
    ASSERT_TRUE(g.valid);
    EXPECT_FALSE(g.reset);
    EXPECT_NEAR(g.dx, 1.2 / 15.0, 1e-9);
    EXPECT_NEAR(g.dy, 0.0, 1e-9);
    EXPECT_NEAR(g.dyaw, 0.0, 1e-12);
    EXPECT_NEAR(g.r_m, 1.2 / 15.0, 1e-9);
    EXPECT_NEAR(g.direction_rad, 0.0, 1e-9);
    EXPECT_NEAR(g.theta_rad, 0.7, 1e-12) << "the heading in the VO frame";
    EXPECT_EQ(g.keypoints_min, 500);
    EXPECT_DOUBLE_EQ(g.keypoints_mean, 500.0);
    EXPECT_GE(g.samples, 2);
  }
}

// Odometry that gives heights (a drone climbing at 0.5 m/s): each interval's height
// change, interpolated at the node times; none where the stream has no heights.
TEST(VoFeatures, TheHeightChangeWhereTheOdometryGivesHeights) {
  std::vector<VoSample> stream = Stream(4.0, 1.2, 0.0);
  const std::vector<int64_t> times = Times(10.51, 13.5, 15.0);
  for (const VoFeatures& g : ComputeVoFeatures(stream, times)) EXPECT_FALSE(g.dz) << g.t0_ns;
  for (VoSample& s : stream) s.z = 2.0 + 0.5 * (NsToSeconds(s.t_ns) - 10.0);
  const std::vector<VoFeatures> f = ComputeVoFeatures(stream, times);
  ASSERT_EQ(f.size(), times.size() - 1);
  for (const VoFeatures& g : f) {
    ASSERT_TRUE(g.dz.has_value());
    EXPECT_NEAR(*g.dz, 0.5 / 15.0, 1e-9);
    EXPECT_NEAR(g.dx, 1.2 / 15.0, 1e-9) << "the planar motion unchanged";
  }
  // A sample without a height leaves the intervals that read it without one.
  stream[45].z.reset();  // t = 11.5 s
  int without = 0;
  for (const VoFeatures& g : ComputeVoFeatures(stream, times)) without += !g.dz.has_value();
  EXPECT_GE(without, 1);
  EXPECT_LE(without, 2);
}

TEST(VoFeatures, TurningMotionIsTheChordInTheBodyFrame) {
  const double v = 1.0, w = 0.8;
  const std::vector<VoSample> stream = Stream(3.0, v, w);
  // Fusion times on camera frames, so the poses are exact.
  const std::vector<int64_t> times = {stream[3].t_ns, stream[18].t_ns, stream[48].t_ns};
  const std::vector<VoFeatures> f = ComputeVoFeatures(stream, times);
  ASSERT_EQ(f.size(), 2u);
  for (const VoFeatures& g : f) {
    const double dt = NsToSeconds(g.t1_ns - g.t0_ns);
    ASSERT_TRUE(g.valid && !g.reset);
    EXPECT_NEAR(g.dyaw, w * dt, 1e-9);
    EXPECT_NEAR(g.dx, v / w * std::sin(w * dt), 1e-9);
    EXPECT_NEAR(g.dy, v / w * (1.0 - std::cos(w * dt)), 1e-9);
    EXPECT_NEAR(g.direction_rad, w * dt / 2.0, 1e-9) << "a chord leaves at half the turn";
  }
}

TEST(VoFeatures, AReinitialisationFlagsOnlyTheIntervalAcrossIt) {
  std::vector<VoSample> stream = Stream(4.0, 1.0, 0.0);
  for (size_t i = 60; i < stream.size(); ++i) {  // a new VO frame from 12 s on
    const double x = stream[i].x, y = stream[i].y;
    stream[i].x = 40.0 + std::cos(2.0) * x - std::sin(2.0) * y;
    stream[i].y = std::sin(2.0) * x + std::cos(2.0) * y;
    stream[i].yaw = WrapAngle(stream[i].yaw + 2.0);
  }
  const std::vector<int64_t> times = Times(10.0, 14.0, 2.0);  // 10, 10.5, ..., 14
  const std::vector<VoFeatures> f = ComputeVoFeatures(stream, times);
  ASSERT_EQ(f.size(), 8u);
  for (size_t k = 0; k < f.size(); ++k) {
    const bool across = f[k].t0_ns < stream[60].t_ns && f[k].t1_ns >= stream[60].t_ns;
    EXPECT_EQ(f[k].reset, across) << k;
    if (across) {
      EXPECT_EQ(f[k].dx, 0.0);
      EXPECT_EQ(f[k].dy, 0.0);
      EXPECT_EQ(f[k].dyaw, 0.0);
      EXPECT_EQ(f[k].r_m, 0.0);
    } else {
      EXPECT_NEAR(f[k].dx, 0.5, 1e-9) << k;
    }
  }
}

// Odometry at 1 Hz (libRSF's style) is integrated as given once its rate is known,
// declared or from the stream; a 30 Hz VO keeps the 0.5 s floor, so a 0.6 s hole in it is
// still a gap.
TEST(VoFeatures, TheGapRuleFollowsTheStreamsRate) {
  const std::vector<VoSample> fast = Stream(20.0, 1.0, 0.1);
  std::vector<VoSample> slow;
  for (size_t i = 0; i < fast.size(); i += 30) slow.push_back(fast[i]);  // 1 Hz
  const std::vector<int64_t> times = Times(10.0, 30.0, 5.0);
  const auto resets = [&](const std::vector<VoSample>& stream, const VoFeatureOptions& options) {
    int n = 0;
    for (const VoFeatures& f : ComputeVoFeatures(stream, times, options)) n += f.reset ? 1 : 0;
    return n;
  };
  EXPECT_EQ(resets(slow, {}), 100) << "rate unknown: every 1 s step is a gap";
  EXPECT_EQ(resets(slow, AtStreamRate({}, 1.0)), 0);
  const VoFeatureOptions measured = AtStreamRate({}, 0.0, slow);
  EXPECT_NEAR(measured.deltas.stream_rate_hz, 1.0, 1e-6);
  EXPECT_NEAR(measured.deltas.MaxGapS(), 5.0, 1e-5);
  EXPECT_EQ(resets(slow, measured), 0);
  // Interpolated 1 Hz odometry gives the same motion as the 30 Hz stream, to the chord.
  const std::vector<VoFeatures> a = ComputeVoFeatures(slow, times, measured);
  const std::vector<VoFeatures> b = ComputeVoFeatures(fast, times);
  double worst = 0.0;
  for (size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k].r_m - b[k].r_m));
  EXPECT_LT(worst, 0.01);

  std::vector<VoSample> holed = fast;
  holed.erase(holed.begin() + 100, holed.begin() + 118);  // 0.6 s without samples
  const VoFeatureOptions at_30 = AtStreamRate({}, 0.0, holed);
  EXPECT_NEAR(at_30.deltas.MaxGapS(), 0.5, 1e-12);
  EXPECT_EQ(resets(holed, at_30), 4) << "the intervals touching the hole";
  // A rate set by hand wins over the declared one and the stream's.
  VoFeatureOptions set;
  set.deltas.stream_rate_hz = 2.0;
  EXPECT_EQ(AtStreamRate(set, 1.0, slow).deltas.stream_rate_hz, 2.0);
  VoFeatureOptions bad;
  bad.deltas.gap_intervals = 0.0;
  EXPECT_THROW(ComputeVoFeatures(slow, times, bad), DataError);
}

// Odometry that is not visual is never "lost" and reads as such in the statistics.
TEST(VoFeatures, OdometryThatIsNotVisualIsNeverLost) {
  std::vector<VoSample> stream = Stream(2.0, 1.0, 0.0);
  for (VoSample& s : stream) s.keypoints = VoSample::kNotVisual;
  const std::vector<VoFeatures> f = ComputeVoFeatures(stream, Times(10.0, 12.0, 2.0));
  ASSERT_EQ(f.size(), 4u);
  for (const VoFeatures& g : f) {
    EXPECT_TRUE(g.valid);
    EXPECT_FALSE(g.reset);
    EXPECT_EQ(g.keypoints_min, VoSample::kNotVisual);
    EXPECT_NEAR(g.dx, 0.5, 1e-9);
  }
  // One visual sample among them: its count is the statistics', and a low one is a loss.
  stream[40].keypoints = 40;  // at 11.33 s, in the third interval (11, 11.5]
  const std::vector<VoFeatures> mixed = ComputeVoFeatures(stream, Times(10.0, 12.0, 2.0));
  EXPECT_EQ(mixed[2].keypoints_min, 40);
  EXPECT_TRUE(mixed[2].reset);
  EXPECT_FALSE(mixed[1].reset);
  EXPECT_EQ(mixed[1].keypoints_min, VoSample::kNotVisual);
}

TEST(VoFeatures, LostTrackingIsAResetAndCountsInTheKeypointStatistics) {
  std::vector<VoSample> stream = Stream(3.0, 1.0, 0.0);
  for (size_t i = 30; i < 45; ++i) stream[i].keypoints = 40;  // 11.0 .. 11.47 s: lost
  stream[20].keypoints = 300;
  const std::vector<int64_t> times = {stream[15].t_ns, stream[25].t_ns, stream[50].t_ns,
                                      stream[80].t_ns};
  const std::vector<VoFeatures> f = ComputeVoFeatures(stream, times);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_FALSE(f[0].reset);
  EXPECT_EQ(f[0].keypoints_min, 300);
  EXPECT_NEAR(f[0].keypoints_mean, (10 * 500.0 + 300.0) / 11.0, 1e-9);
  EXPECT_EQ(f[0].samples, 10);
  EXPECT_TRUE(f[1].reset);
  EXPECT_EQ(f[1].keypoints_min, 40);
  EXPECT_FALSE(f[2].reset);
  EXPECT_NEAR(f[2].dx, 1.0, 1e-9);
}

TEST(VoFeatures, CoverageAndEnds) {
  const std::vector<VoSample> stream = Stream(2.0, 1.0, 0.0);  // 10 .. 12 s
  VoFeatureOptions options;
  options.max_extrapolation_s = 0.05;
  const std::vector<VoFeatures> f =
      ComputeVoFeatures(stream,
                        {SecondsToNs(9.0), SecondsToNs(9.97), SecondsToNs(11.0), SecondsToNs(12.03),
                         SecondsToNs(12.5)},
                        options);
  ASSERT_EQ(f.size(), 4u);
  EXPECT_FALSE(f[0].valid) << "before the stream";
  EXPECT_TRUE(f[1].valid) << "starts 30 ms before the stream: within the slack";
  EXPECT_NEAR(f[1].dx, 1.0, 1e-9) << "the end sample stands in for the pose at 9.97 s";
  EXPECT_TRUE(f[2].valid);
  EXPECT_NEAR(f[2].dx, 1.0, 1e-9);
  EXPECT_FALSE(f[3].valid) << "ends after the stream";
  EXPECT_EQ(f[3].dx, 0.0);
  EXPECT_TRUE(ComputeVoFeatures(stream, {SecondsToNs(11.0)}).empty());
  EXPECT_FALSE(ComputeVoFeatures({}, {SecondsToNs(1.0), SecondsToNs(2.0)})[0].valid);
}

TEST(VoFeatures, BadInputIsAClearError) {
  const std::vector<VoSample> stream = Stream(1.0, 1.0, 0.0);
  EXPECT_THROW(ComputeVoFeatures(stream, {SecondsToNs(10.5), SecondsToNs(10.5)}), DataError);
  std::vector<VoSample> shuffled = stream;
  std::swap(shuffled[3], shuffled[4]);
  try {
    ComputeVoFeatures(shuffled, {SecondsToNs(10.1), SecondsToNs(10.5)});
    ADD_FAILURE() << "no error for a stream out of time order";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("sample 4"), std::string::npos) << e.what();
  }
  VoFeatureOptions bad;
  bad.loss_keypoints = -1;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("loss_keypoints"), std::string::npos);
  EXPECT_THROW(ComputeVoFeatures(stream, {}, bad), DataError);
}

// On a simulated practical recording (dim zone, tracking losses and re-initialisations at
// new VO origins), per UWB epoch: no interval left unflagged carries a VO-frame jump, i.e.
// every kept delta agrees with the GT motion, and the kept deltas add up to the path.
TEST(VoFeatures, SimulatedEpochsNeverSpanAReinitialisation) {
  const sim::Environment env =
      sim::LoadEnvironment(testing::SourcePath("config/environments/office-1.yaml"));
  sim::SimOptions options;
  options.conditions = "practical";
  options.seed = 4;
  options.laps = 2;
  const Recording rec = sim::Simulate(
      env, sim::LoadUwbModelParams(testing::SourcePath("config/sim/uwb_model.yaml")),
      sim::LoadVoModelParams(testing::SourcePath("config/sim/vo_model.yaml")), options);
  const std::string agent = rec.Agents().front();
  std::vector<int64_t> times;
  for (const rf::RangeEpoch& e : rf::GroupEpochs(rec, agent)) times.push_back(e.t_ns);
  const std::vector<VoFeatures> f = ComputeVoFeatures(VoOfAgent(rec.vo, agent), times);
  ASSERT_GT(f.size(), 200u);
  std::vector<GtSample> gt;
  for (const GtSample& g : rec.gt) {
    if (g.agent == agent) gt.push_back(g);
  }
  auto gt_at = [&gt](int64_t t, double* x, double* y) {
    auto it = std::lower_bound(gt.begin(), gt.end(), t,
                               [](const GtSample& g, int64_t v) { return g.t_ns < v; });
    if (it == gt.end() || it == gt.begin()) return false;
    const GtSample& b = *it;
    const GtSample& a = *(it - 1);
    const double w = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    *x = a.x + w * (b.x - a.x);
    *y = a.y + w * (b.y - a.y);
    return true;
  };
  int kept = 0, resets = 0;
  double worst = 0.0, vo_path = 0.0, gt_path = 0.0;
  for (const VoFeatures& g : f) {
    if (!g.valid) continue;
    if (g.reset) {
      ++resets;
      continue;
    }
    double x0, y0, x1, y1;
    if (!gt_at(g.t0_ns, &x0, &y0) || !gt_at(g.t1_ns, &x1, &y1)) continue;
    ++kept;
    const double gt_step = std::hypot(x1 - x0, y1 - y0);
    worst = std::max(worst, std::abs(g.r_m - gt_step));
    vo_path += g.r_m;
    gt_path += gt_step;
  }
  ASSERT_GT(kept, 200);
  EXPECT_LT(worst, 0.3) << "a kept delta that disagrees with GT: a re-initialisation slipped";
  EXPECT_NEAR(vo_path / gt_path, 1.0, 0.05);
  std::printf(
      "[ features ] %zu intervals, %d kept, %d reset, worst |r - r_gt| %.3f m, "
      "path ratio %.3f\n",
      f.size(), kept, resets, worst, vo_path / gt_path);
}

TEST(StereoCamera, DefaultsAreValidAndBadValuesNamed) {
  StereoCamera camera;
  std::string why;
  EXPECT_TRUE(camera.IsValid(&why)) << why;
  camera.baseline_m = 0.0;
  EXPECT_FALSE(camera.IsValid(&why));
  EXPECT_NE(why.find("baseline_m"), std::string::npos) << why;
  camera = StereoCamera{};
  camera.cx = -1.0;
  EXPECT_FALSE(camera.IsValid(&why));
  EXPECT_NE(why.find("principal point"), std::string::npos) << why;
  // The left camera looks along the body's heading, image x to the body's right.
  const Eigen::Isometry3d t = WorldFromLeftCamera(1.0, 2.0, M_PI / 2.0, StereoCamera{});
  EXPECT_TRUE((t.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE((t.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_NEAR(t.translation().z(), 1.6, 1e-12);
}

}  // namespace
}  // namespace rovar::vo
