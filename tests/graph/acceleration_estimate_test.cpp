#include "rovar/graph/acceleration_estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include "rovar/error.hpp"

namespace rovar::graph {
namespace {

// A white-acceleration track (density q, m/s^2 / sqrt(Hz)) sampled at rate_hz with fix
// noise sigma per axis and, with outliers, every 20th fix 3 m off (NLoS).
AccelerationEstimator Track(double q, double sigma, double rate_hz, bool outliers, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  AccelerationEstimator estimator;
  const double dt = 1.0 / rate_hz;
  const int substeps = 20;
  Eigen::Vector2d p(0.0, 0.0), v(0.5, 0.0);
  for (int k = 0; k < 600; ++k) {
    for (int s = 0; s < substeps; ++s) {
      const double h = dt / substeps;
      p += v * h;
      v += q * std::sqrt(h) * Eigen::Vector2d(unit(rng), unit(rng));
    }
    Eigen::Vector2d fix = p + sigma * Eigen::Vector2d(unit(rng), unit(rng));
    if (outliers && k % 20 == 7) fix.x() += 3.0;
    estimator.Add(static_cast<int64_t>(std::llround(k * dt * 1e9)), fix);
  }
  return estimator;
}

TEST(AccelerationEstimator, RecoversTheDensityOfAWalkerARobotAndADrone) {
  struct Case {
    double q, sigma, rate_hz;
  };
  for (const Case c :
       {Case{0.3, 0.05, 10.0}, Case{1.0, 0.1, 15.0}, Case{3.0, 0.1, 7.7}, Case{0.1, 0.02, 5.0}}) {
    for (const bool outliers : {false, true}) {
      const AccelerationEstimator estimator = Track(c.q, c.sigma, c.rate_hz, outliers, 3);
      ASSERT_TRUE(estimator.q().has_value());
      std::printf("q %.2f outliers %d: %.3f\n", c.q, outliers, *estimator.q());
      EXPECT_GT(*estimator.q(), 0.7 * c.q) << c.q << " outliers " << outliers;
      EXPECT_LT(*estimator.q(), 1.3 * c.q) << c.q << " outliers " << outliers;
    }
  }
}

TEST(AccelerationEstimator, NothingUntilEnoughFixesAndLateOrNonFiniteFixesIgnored) {
  AccelerationEstimator estimator;
  for (int k = 0; k < 40; ++k) estimator.Add(k * 100'000'000LL, Eigen::Vector2d(0.1 * k, 0.0));
  EXPECT_FALSE(estimator.q().has_value());      // 40 fixes: too few triplets at spacing 8
  estimator.Add(1, Eigen::Vector2d(5.0, 5.0));  // late
  estimator.Add(50'000'000'000LL, Eigen::Vector2d(std::nan(""), 0.0));
  // A still agent whose fixes only jitter: q at its lower bound, never a fit to noise.
  AccelerationEstimator still;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int k = 0; k < 400; ++k) {
    still.Add(k * 100'000'000LL, Eigen::Vector2d(noise(rng), noise(rng)));
  }
  ASSERT_TRUE(still.q().has_value());
  EXPECT_LT(*still.q(), 0.2);
}

TEST(AccelerationEstimator, InvalidOptionsThrow) {
  AccelerationEstimateOptions options;
  options.spacings = {1};
  EXPECT_THROW(AccelerationEstimator{options}, DataError);
  options = {};
  options.min_q = 0.0;
  EXPECT_THROW(AccelerationEstimator{options}, DataError);
}

}  // namespace
}  // namespace rovar::graph
