#include "rovar/sim/vo_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <vector>

#include "rovar/error.hpp"
#include "testing/expect_yaml_error.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRateHz = 30.0;

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

using LightingAt = std::function<double(double t_s)>;

// Frames of a walk along a rounded rectangle (width x height, corner radius r) starting
// at its lower-left straight, counter-clockwise, at constant speed.
std::vector<VoTruth> RoundedRectangleWalk(double duration_s,
                                          double speed_mps,
                                          const LightingAt& lighting,
                                          double texture,
                                          double width_m = 20.0,
                                          double height_m = 10.0,
                                          double radius_m = 1.5) {
  const double a = width_m - 2.0 * radius_m, b = height_m - 2.0 * radius_m;
  const double arc = 0.5 * kPi * radius_m;
  const double perimeter = 2.0 * (a + b) + 4.0 * arc;
  // Segments: straight a, arc, straight b, arc, straight a, arc, straight b, arc.
  const double lengths[8] = {a, arc, b, arc, a, arc, b, arc};
  std::vector<VoTruth> frames;
  const int n = static_cast<int>(duration_s * kRateHz) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = k / kRateHz;
    double s = std::fmod(speed_mps * t, perimeter);
    // Walk the segments; x, y, yaw at the segment start.
    double x = radius_m, y = 0.0, yaw = 0.0, yaw_rate = 0.0;
    for (int i = 0; i < 8; ++i) {
      const double len = std::min(s, lengths[i]);
      if (i % 2 == 0) {
        x += len * std::cos(yaw);
        y += len * std::sin(yaw);
      } else {
        const double dphi = len / radius_m;
        x += radius_m * (std::sin(yaw + dphi) - std::sin(yaw));
        y += radius_m * (-std::cos(yaw + dphi) + std::cos(yaw));
        yaw += dphi;
      }
      if (s <= lengths[i]) {
        yaw_rate = (i % 2 == 1) ? speed_mps / radius_m : 0.0;
        break;
      }
      s -= lengths[i];
    }
    VoTruth truth;
    truth.t_ns = SecondsToNs(t);
    truth.x = x;
    truth.y = y;
    truth.yaw = Wrap(yaw);
    truth.speed_mps = speed_mps;
    truth.yaw_rate_rps = yaw_rate;
    truth.lighting = lighting(t);
    truth.texture = texture;
    frames.push_back(truth);
  }
  return frames;
}

// A straight walk along +x, or, with yaw_rate != 0, a circle of radius speed / yaw_rate
// (turning in place when speed is 0).
std::vector<VoTruth> ArcWalk(double duration_s,
                             double speed_mps,
                             double yaw_rate_rps,
                             const LightingAt& lighting,
                             double texture) {
  std::vector<VoTruth> frames;
  double x = 0.0, y = 0.0, yaw = 0.0;
  const int n = static_cast<int>(duration_s * kRateHz) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = k / kRateHz;
    VoTruth truth;
    truth.t_ns = SecondsToNs(t);
    truth.x = x;
    truth.y = y;
    truth.yaw = Wrap(yaw);
    truth.speed_mps = speed_mps;
    truth.yaw_rate_rps = yaw_rate_rps;
    truth.lighting = lighting(t);
    truth.texture = texture;
    frames.push_back(truth);
    x += speed_mps / kRateHz * std::cos(yaw);
    y += speed_mps / kRateHz * std::sin(yaw);
    yaw += yaw_rate_rps / kRateHz;
  }
  return frames;
}

LightingAt Constant(double lighting) {
  return [lighting](double) { return lighting; };
}

std::vector<VoSample> Simulate(const VoModelParams& params,
                               uint64_t seed,
                               const std::vector<VoTruth>& frames) {
  VoSimulator sim(params, "a", seed);
  std::vector<VoSample> samples;
  for (const VoTruth& truth : frames) samples.push_back(sim.Step(truth));
  return samples;
}

std::vector<double> Keypoints(const std::vector<VoSample>& samples) {
  std::vector<double> kp;
  for (const VoSample& s : samples) kp.push_back(s.keypoints);
  return kp;
}

// Position errors after aligning the VO trajectory to GT with the SE(2) pose of frame
// `first` (the VO baseline); frames [first, last) must share one VO frame.
std::vector<double> StartAlignedErrors(const std::vector<VoTruth>& gt,
                                       const std::vector<VoSample>& vo,
                                       size_t first = 0,
                                       size_t last = 0) {
  if (last == 0) last = gt.size();
  // T_w_vo = T_w_b * inv(T_vo_b) at frame `first`.
  const double dyaw = gt[first].yaw - vo[first].yaw;
  const double c = std::cos(dyaw), s = std::sin(dyaw);
  const double tx = gt[first].x - (c * vo[first].x - s * vo[first].y);
  const double ty = gt[first].y - (s * vo[first].x + c * vo[first].y);
  std::vector<double> errors;
  for (size_t k = first; k < last; ++k) {
    const double x = c * vo[k].x - s * vo[k].y + tx;
    const double y = s * vo[k].x + c * vo[k].y + ty;
    errors.push_back(std::hypot(x - gt[k].x, y - gt[k].y));
  }
  return errors;
}

VoModelParams CommittedParams() {
  return LoadVoModelParams(testing::SourcePath("config/sim/vo_model.yaml"));
}

TEST(VoModelTest, CommittedYamlLoadsAndIsValid) {
  const VoModelParams params = CommittedParams();
  std::string error;
  EXPECT_TRUE(params.IsValid(&error)) << error;
}

TEST(VoModelTest, HeaderDefaultsMatchCommittedYaml) {
  EXPECT_TRUE(CommittedParams() == VoModelParams());
}

TEST(VoModelTest, YamlRoundTrip) {
  testing::TempDir dir;
  VoModelParams params = CommittedParams();
  params.heading_drift_rad_per_sqrt_s = 0.1 + 1.0 / 3.0;  // needs all 17 digits
  params.max_keypoints = 812.5;
  SaveVoModelParams(params, dir.File("vo.yaml"));
  const VoModelParams loaded = LoadVoModelParams(dir.File("vo.yaml"));
  EXPECT_TRUE(loaded == params);
  SaveVoModelParams(loaded, dir.File("vo2.yaml"));
  EXPECT_TRUE(LoadVoModelParams(dir.File("vo2.yaml")) == loaded);
  EXPECT_EQ(testing::ReadFile(dir.File("vo.yaml")), testing::ReadFile(dir.File("vo2.yaml")));
  VoModelParams other = params;
  other.reinit_after_s += 0.1;
  EXPECT_FALSE(other == params);
}

// Expects LoadVoModelParams to throw a DataError naming the file and `field`.
void ExpectLoadError(const std::string& yaml, const std::string& field) {
  testing::ExpectYamlError(
      yaml, [](const std::string& path) { LoadVoModelParams(path); }, field);
}

TEST(VoModelTest, StrictYamlErrors) {
  testing::TempDir dir;
  SaveVoModelParams(VoModelParams(), dir.File("good.yaml"));
  const std::string good = testing::ReadFile(dir.File("good.yaml"));
  ExpectLoadError(good + "bogus_key: 1\n", "bogus_key");
  ExpectLoadError(good + "sigma_per_m: 0.1\n", "sigma_per_m");  // duplicate
  std::string missing = good;
  const size_t at = missing.find("loss_after_s:");
  missing.erase(at, missing.find('\n', at) - at + 1);
  ExpectLoadError(missing, "loss_after_s");
  std::string ill_typed = good;
  const size_t at2 = ill_typed.find("texture_floor:");
  ill_typed.replace(at2, ill_typed.find('\n', at2) - at2, "texture_floor: bright");
  ExpectLoadError(ill_typed, "texture_floor");
  ExpectLoadError("- 1\n- 2\n", "");
  std::string invalid = good;
  const size_t at3 = invalid.find("max_keypoints:");
  invalid.replace(at3, invalid.find('\n', at3) - at3, "max_keypoints: -5");
  ExpectLoadError(invalid, "");
  EXPECT_THROW(LoadVoModelParams(dir.File("absent.yaml")), DataError);
}

TEST(VoModelTest, IsValidRejectsBadValues) {
  std::string error;
  EXPECT_TRUE(VoModelParams().IsValid(&error)) << error;
  VoModelParams p;
  p.reinit_keypoints = p.loss_keypoints - 1.0;
  EXPECT_FALSE(p.IsValid(&error));
  p = VoModelParams();
  p.texture_floor = 1.5;
  EXPECT_FALSE(p.IsValid(&error));
  p = VoModelParams();
  p.sigma_per_m = std::nan("");
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("sigma_per_m"), std::string::npos);
}

TEST(VoModelTest, SameSeedGivesIdenticalSamples) {
  const auto frames = RoundedRectangleWalk(20.0, 1.4, Constant(1.0), 0.7);
  const VoModelParams params = CommittedParams();
  const auto a = Simulate(params, 7, frames);
  const auto b = Simulate(params, 7, frames);
  const auto c = Simulate(params, 8, frames);
  ASSERT_EQ(a.size(), b.size());
  bool differs = false;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].t_ns, b[k].t_ns);
    EXPECT_EQ(a[k].agent, "a");
    EXPECT_EQ(a[k].x, b[k].x);
    EXPECT_EQ(a[k].y, b[k].y);
    EXPECT_EQ(a[k].yaw, b[k].yaw);
    EXPECT_EQ(a[k].keypoints, b[k].keypoints);
    differs = differs || a[k].x != c[k].x || a[k].keypoints != c[k].keypoints;
  }
  EXPECT_TRUE(differs);
}

TEST(VoModelTest, NoiseFreeModelIsARigidTransformOfTruth) {
  VoModelParams params = CommittedParams();
  params.keypoint_noise_frac = params.keypoint_scene_frac = 0.0;
  params.sigma_per_m = params.yaw_sigma_per_rad = 0.0;
  params.heading_drift_rad_per_sqrt_s = params.scale_drift_per_sqrt_s = 0.0;
  const auto frames = RoundedRectangleWalk(60.0, 1.4, Constant(1.0), 0.7);
  const auto vo = Simulate(params, 3, frames);
  for (double e : StartAlignedErrors(frames, vo)) ASSERT_LT(e, 1e-9);
  // The VO frame is not the world frame: origin within +-5 m, some yaw offset.
  EXPECT_LE(std::abs(vo[0].x), params.origin_range_m);
  EXPECT_LE(std::abs(vo[0].y), params.origin_range_m);
  EXPECT_GT(std::hypot(vo[0].x - frames[0].x, vo[0].y - frames[0].y) +
                std::abs(Wrap(vo[0].yaw - frames[0].yaw)),
            1e-3);
}

TEST(VoModelTest, KeypointMediansBrightVsDim) {
  const VoModelParams params = CommittedParams();
  const auto bright = Simulate(params, 11, ArcWalk(20.0, 1.4, 0.0, Constant(0.95), 0.7));
  const auto dim = Simulate(params, 11, ArcWalk(20.0, 1.4, 0.0, Constant(0.2), 0.7));
  const double m_bright = Median(Keypoints(bright)), m_dim = Median(Keypoints(dim));
  std::cout << "median keypoints: bright " << m_bright << ", dim " << m_dim << "\n";
  EXPECT_GT(m_bright, 570.0 * 0.75);
  EXPECT_LT(m_bright, 570.0 * 1.25);
  EXPECT_GT(m_dim, 250.0 * 0.75);
  EXPECT_LT(m_dim, 250.0 * 1.25);
  // The whole bright-room range (lighting 0.9-1, texture 0.6-0.8) stays in the band.
  for (double l : {0.9, 1.0}) {
    for (double t : {0.6, 0.8}) {
      const double m =
          Median(Keypoints(Simulate(params, 12, ArcWalk(10.0, 1.4, 0.0, Constant(l), t))));
      EXPECT_GT(m, 570.0 * 0.75) << l << " " << t;
      EXPECT_LT(m, 570.0 * 1.25) << l << " " << t;
    }
  }
}

TEST(VoModelTest, RunningAndFastTurnsLowerKeypoints) {
  const VoModelParams params = CommittedParams();
  const double walk =
      Median(Keypoints(Simulate(params, 5, ArcWalk(10.0, 1.4, 0.0, Constant(1.0), 0.7))));
  const double run =
      Median(Keypoints(Simulate(params, 5, ArcWalk(10.0, 3.0, 0.0, Constant(1.0), 0.7))));
  const double turn =
      Median(Keypoints(Simulate(params, 5, ArcWalk(10.0, 1.4, 3.0, Constant(1.0), 0.7))));
  std::cout << "median keypoints: walk " << walk << ", run " << run << ", fast turn " << turn
            << "\n";
  EXPECT_LT(run, 0.85 * walk);
  EXPECT_LT(turn, 0.6 * walk);
}

TEST(VoModelTest, DarkStretchLosesTrackingAndReinitialisesAtANewOrigin) {
  const VoModelParams params = CommittedParams();
  // Bright 10 s, dark (lighting 0.01) 10-13 s, bright again.
  const auto frames = RoundedRectangleWalk(
      25.0, 1.4, [](double t) { return t >= 10.0 && t < 13.0 ? 0.01 : 1.0; }, 0.7);
  VoSimulator sim(params, "a", 21);
  std::vector<VoSample> vo;
  std::vector<bool> tracking;
  for (const VoTruth& truth : frames) {
    vo.push_back(sim.Step(truth));
    tracking.push_back(sim.tracking());
  }
  EXPECT_EQ(sim.resets(), 1);
  EXPECT_TRUE(sim.tracking());
  size_t lost_at = 0, back_at = 0;
  for (size_t k = 1; k < frames.size(); ++k) {
    if (tracking[k - 1] && !tracking[k] && lost_at == 0) lost_at = k;
    if (!tracking[k - 1] && tracking[k] && back_at == 0) back_at = k;
  }
  ASSERT_GT(lost_at, 0u);
  ASSERT_GT(back_at, lost_at);
  const double t_lost = NsToSeconds(frames[lost_at].t_ns);
  const double t_back = NsToSeconds(frames[back_at].t_ns);
  EXPECT_GE(t_lost, 10.0 + params.loss_after_s - 0.05);
  EXPECT_LT(t_lost, 10.0 + params.loss_after_s + 0.5);
  EXPECT_GE(t_back, 13.0 + params.reinit_after_s - 0.05);
  EXPECT_LT(t_back, 13.0 + params.reinit_after_s + 0.5);
  // While lost: the pose holds and keypoints stay under the loss threshold.
  for (size_t k = lost_at; k < back_at; ++k) {
    EXPECT_LT(vo[k].keypoints, params.loss_keypoints);
    EXPECT_EQ(vo[k].x, vo[lost_at].x);
    EXPECT_EQ(vo[k].yaw, vo[lost_at].yaw);
  }
  // Before the loss and after the re-init each stretch is consistent with GT in its own
  // frame, but the frames differ: aligning the second stretch with the first frame's
  // transform is far off.
  EXPECT_LT(Median(StartAlignedErrors(frames, vo, 0, lost_at)), 0.3);
  EXPECT_LT(Median(StartAlignedErrors(frames, vo, back_at)), 0.3);
  std::vector<VoSample> mixed(vo.begin(), vo.begin() + 1);
  mixed.insert(mixed.end(), vo.begin() + back_at, vo.end());
  std::vector<VoTruth> mixed_gt(frames.begin(), frames.begin() + 1);
  mixed_gt.insert(mixed_gt.end(), frames.begin() + back_at, frames.end());
  EXPECT_GT(Median(StartAlignedErrors(mixed_gt, mixed)), 1.0);
}

// The calibration target of config/sim/vo_model.yaml: the paper's VO baseline (median
// ATE ~0.3 m favorable, ~0.4 m practical) on a bright 100 s walking loop.
TEST(VoModelTest, StartAlignedErrorOfBrightWalkingLoopIsCalibrated) {
  const VoModelParams params = CommittedParams();
  const auto frames = RoundedRectangleWalk(100.0, 1.4, Constant(1.0), 0.7);
  std::vector<double> medians, all;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    VoSimulator sim(params, "a", seed);
    std::vector<VoSample> vo;
    for (const VoTruth& truth : frames) vo.push_back(sim.Step(truth));
    ASSERT_EQ(sim.resets(), 0);
    const auto errors = StartAlignedErrors(frames, vo);
    medians.push_back(Median(errors));
    all.insert(all.end(), errors.begin(), errors.end());
  }
  const double median = Median(medians);
  std::cout << "bright loop start-aligned error: median of per-seed medians " << median
            << " m, pooled median " << Median(all) << " m, per-seed min "
            << *std::min_element(medians.begin(), medians.end()) << " max "
            << *std::max_element(medians.begin(), medians.end()) << "\n";
  ::testing::Test::RecordProperty("median_error_m", std::to_string(median));
  EXPECT_GE(median, 0.2);
  EXPECT_LE(median, 0.6);
}

TEST(VoModelTest, DimZoneMakesErrorsWorseAndRarelyLosesTracking) {
  const VoModelParams params = CommittedParams();
  // 20 s dim walk (lighting 0.15) through the loop's corners.
  const auto dim = RoundedRectangleWalk(20.0, 1.4, Constant(0.15), 0.7);
  const auto bright = RoundedRectangleWalk(20.0, 1.4, Constant(1.0), 0.7);
  int lost = 0, frames = 0;
  std::vector<double> dim_medians, bright_medians;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    VoSimulator sim(params, "a", seed);
    std::vector<VoSample> vo;
    for (const VoTruth& truth : dim) {
      vo.push_back(sim.Step(truth));
      lost += sim.tracking() ? 0 : 1;
      ++frames;
    }
    if (sim.resets() == 0 && sim.tracking())
      dim_medians.push_back(Median(StartAlignedErrors(dim, vo)));
    bright_medians.push_back(Median(StartAlignedErrors(bright, Simulate(params, seed, bright))));
  }
  const double lost_share = static_cast<double>(lost) / frames;
  std::cout << "dim (lighting 0.15) 20 s walk: lost share " << lost_share << ", median error dim "
            << Median(dim_medians) << " m vs bright " << Median(bright_medians) << " m\n";
  EXPECT_LT(lost_share, 0.2);  // dim-lit (~250 keypoints) still tracks (paper Fig. 5)
  ASSERT_FALSE(dim_medians.empty());
  EXPECT_GT(Median(dim_medians), 1.5 * Median(bright_medians));
}

}  // namespace
}  // namespace rovar::sim
