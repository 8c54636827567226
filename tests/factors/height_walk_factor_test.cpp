#include "factors/height_walk_factor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "testing/jacobian_check.hpp"

namespace rovar::factors {
namespace {

using rovar::testing::CheckJacobians;
using rovar::testing::CheckPartialEvaluation;

TEST(HeightWalkFactorTest, HandComputedValueAndJacobians) {
  // dz = 0.3 m over 0.25 s at 0.5 m / sqrt(s): r = 0.3 / (0.5 * 0.5) = 1.2.
  std::unique_ptr<ceres::CostFunction> cost(HeightWalkFactor::Create(0.25, 0.5));
  const double z0 = 1.1, z1 = 1.4;
  const double* params[] = {&z0, &z1};
  double r = 0.0, j0 = 0.0, j1 = 0.0;
  double* jacs[] = {&j0, &j1};
  ASSERT_TRUE(cost->Evaluate(params, &r, jacs));
  EXPECT_NEAR(r, 1.2, 1e-12);
  EXPECT_NEAR(j0, -4.0, 1e-12);
  EXPECT_NEAR(j1, 4.0, 1e-12);
  EXPECT_TRUE(CheckJacobians(*cost, {&z0, &z1}));
  EXPECT_TRUE(CheckPartialEvaluation(*cost, {&z0, &z1}));
  // The same height at both nodes costs nothing, whatever the interval.
  std::unique_ptr<ceres::CostFunction> long_gap(HeightWalkFactor::Create(30.0, 0.1));
  const double* same[] = {&z0, &z0};
  ASSERT_TRUE(long_gap->Evaluate(same, &r, nullptr));
  EXPECT_EQ(r, 0.0);
}

TEST(HeightWalkFactorDeathTest, RejectsANonPositiveIntervalOrSigma) {
  EXPECT_DEATH(HeightWalkFactor::Create(0.0, 0.5), "dt_s");
  EXPECT_DEATH(HeightWalkFactor::Create(0.1, -1.0), "sigma_m");
  EXPECT_DEATH(HeightWalkFactor::Create(std::nan(""), 0.5), "dt_s");
}

TEST(HeightChangeFactorTest, HandComputedValueAndJacobians) {
  // A climb of 0.25 m measured, 0.3 m estimated, std 0.02, weight 0.5:
  // r = 0.5 (1.4 - 1.1 - 0.25) / 0.02 = 1.25.
  std::unique_ptr<ceres::CostFunction> cost(HeightChangeFactor::Create(0.25, 0.02, 0.5));
  const double z0 = 1.1, z1 = 1.4;
  const double* params[] = {&z0, &z1};
  double r = 0.0, j0 = 0.0, j1 = 0.0;
  double* jacs[] = {&j0, &j1};
  ASSERT_TRUE(cost->Evaluate(params, &r, jacs));
  EXPECT_NEAR(r, 1.25, 1e-12);
  EXPECT_NEAR(j0, -25.0, 1e-12);
  EXPECT_NEAR(j1, 25.0, 1e-12);
  EXPECT_TRUE(CheckJacobians(*cost, {&z0, &z1}));
  EXPECT_TRUE(CheckPartialEvaluation(*cost, {&z0, &z1}));
  // The measured change costs nothing.
  const double climbed = z0 + 0.25;
  const double* exact[] = {&z0, &climbed};
  ASSERT_TRUE(cost->Evaluate(exact, &r, nullptr));
  EXPECT_NEAR(r, 0.0, 1e-12);
}

TEST(HeightChangeFactorDeathTest, RejectsANonFiniteChangeOrABadSigma) {
  EXPECT_DEATH(HeightChangeFactor::Create(std::nan(""), 0.1), "dz_m");
  EXPECT_DEATH(HeightChangeFactor::Create(0.1, 0.0), "sigma_m");
  EXPECT_DEATH(HeightChangeFactor::Create(0.1, 0.1, -1.0), "weight");
}

TEST(HeightFloorFactorTest, HoldsOnlyBelowTheFloor) {
  // Floor at 0.2 m, sigma 0.05: 0.1 m under it r = 2, dr/dz = -20; above it 0 and flat.
  std::unique_ptr<ceres::CostFunction> cost(HeightFloorFactor::Create(0.2, 0.05));
  for (const double z : {0.1, -3.0, 0.25, 1.8}) {
    const double* params[] = {&z};
    double r = 0.0, j = 1.0;
    double* jacs[] = {&j};
    ASSERT_TRUE(cost->Evaluate(params, &r, jacs)) << z;
    EXPECT_NEAR(r, z < 0.2 ? (0.2 - z) / 0.05 : 0.0, 1e-12) << z;
    EXPECT_NEAR(j, z < 0.2 ? -20.0 : 0.0, 1e-12) << z;
    EXPECT_TRUE(CheckJacobians(*cost, {&z})) << z;
    EXPECT_TRUE(CheckPartialEvaluation(*cost, {&z})) << z;
  }
}

TEST(HeightFloorFactorDeathTest, RejectsANonFiniteFloorOrABadSigma) {
  EXPECT_DEATH(HeightFloorFactor::Create(std::nan(""), 0.05), "z_floor_m");
  EXPECT_DEATH(HeightFloorFactor::Create(0.0, 0.0), "sigma_m");
}

}  // namespace
}  // namespace rovar::factors
