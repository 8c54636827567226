#include "rovar/sim/vo_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rovar/error.hpp"

namespace rovar::sim {
namespace {

// Frames drawn from a known curve with per-frame and slow (AR(1)) log-normal noise, over
// bright / dim rooms, rich / poor texture, walking turns and speeds.
std::vector<KeypointObservation> Drawn(const VoModelParams& truth, int sequences, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<KeypointObservation> out;
  for (int s = 0; s < sequences; ++s) {
    const double lighting = 0.15 + 0.85 * u01(rng);
    const double texture = u01(rng);
    double z = truth.keypoint_scene_frac * normal(rng);
    for (int f = 0; f < 60; ++f) {
      KeypointObservation o;
      o.sequence = s;
      o.lighting = lighting;
      o.texture = texture;
      o.yaw_rate_rps = 2.0 * std::sin(0.1 * f + s);
      o.speed_mps = 1.5 + 1.5 * u01(rng);
      const double a = 0.98;
      z = a * z + std::sqrt(1.0 - a * a) * truth.keypoint_scene_frac * normal(rng);
      o.keypoints = static_cast<int>(std::lround(
          CurveKeypoints(truth, o) * std::exp(z + truth.keypoint_noise_frac * normal(rng))));
      out.push_back(o);
    }
  }
  return out;
}

TEST(FitKeypointModel, RecoversAKnownCurve) {
  VoModelParams truth;
  truth.max_keypoints = 900.0;
  truth.lighting_gamma = 0.8;
  truth.texture_floor = 0.25;
  truth.turn_rate_scale = 3.0;
  truth.blur_speed_scale = 5.0;
  truth.keypoint_noise_frac = 0.1;
  truth.keypoint_scene_frac = 0.05;
  const VoModelParams base;  // the shipped defaults as the start
  KeypointFitReport report;
  const VoModelParams fit = FitKeypointModel(Drawn(truth, 80, 3), base, {}, &report);
  EXPECT_GT(report.observations, 4000);
  EXPECT_NEAR(fit.max_keypoints / truth.max_keypoints, 1.0, 0.1);
  EXPECT_NEAR(fit.lighting_gamma, truth.lighting_gamma, 0.05);
  EXPECT_NEAR(fit.texture_floor, truth.texture_floor, 0.05);
  EXPECT_NEAR(fit.turn_rate_scale, truth.turn_rate_scale, 0.5);
  EXPECT_NEAR(fit.blur_speed_scale, truth.blur_speed_scale, 1.5);
  EXPECT_NEAR(report.frame_noise_log, 0.1, 0.02);
  EXPECT_NEAR(fit.keypoint_noise_frac, report.frame_noise_log, 1e-12);
  EXPECT_FALSE(report.summary.empty());
  // Other parameters are the base model's.
  EXPECT_EQ(fit.sigma_per_m, base.sigma_per_m);
  EXPECT_EQ(fit.loss_keypoints, base.loss_keypoints);
}

TEST(FitKeypointModel, FixedTermsStayAndBadInputIsRefused) {
  VoModelParams truth;
  truth.turn_rate_scale = 3.0;
  KeypointFitOptions options;
  options.fit_turn_rate = false;
  options.fit_speed = false;
  const VoModelParams base;
  const VoModelParams fit = FitKeypointModel(Drawn(truth, 20, 4), base, options);
  EXPECT_EQ(fit.turn_rate_scale, base.turn_rate_scale);
  EXPECT_EQ(fit.blur_speed_scale, base.blur_speed_scale);

  EXPECT_THROW(FitKeypointModel({}, base), DataError);
  std::vector<KeypointObservation> flat = Drawn(truth, 20, 5);
  for (KeypointObservation& o : flat) o.lighting = 0.8;
  try {
    FitKeypointModel(flat, base);
    ADD_FAILURE() << "no error for constant lighting";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("lighting"), std::string::npos) << e.what();
  }
  KeypointFitOptions bad;
  bad.min_keypoints = 0;
  EXPECT_THROW(FitKeypointModel(Drawn(truth, 20, 6), base, bad), DataError);
}

}  // namespace
}  // namespace rovar::sim
