#include "factors/pose2.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rovar::factors {
namespace {

TEST(NormalizeAngleTest, WrapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(NormalizeAngle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(NormalizeAngle(kPi), kPi);   // pi stays
  EXPECT_DOUBLE_EQ(NormalizeAngle(-kPi), kPi);  // -pi maps to pi
  EXPECT_NEAR(NormalizeAngle(1.5 * kPi), -0.5 * kPi, 1e-15);
  EXPECT_NEAR(NormalizeAngle(-1.5 * kPi), 0.5 * kPi, 1e-15);
  EXPECT_NEAR(NormalizeAngle(3.0 * kPi), kPi, 1e-14);
  EXPECT_NEAR(NormalizeAngle(0.3 + 20.0 * kPi), 0.3, 1e-13);
  EXPECT_NEAR(NormalizeAngle(0.3 - 20.0 * kPi), 0.3, 1e-13);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-50.0, 50.0);
  for (int i = 0; i < 1000; ++i) {
    const double a = angle(rng);
    const double w = NormalizeAngle(a);
    ASSERT_GT(w, -kPi) << a;
    ASSERT_LE(w, kPi) << a;
    const double turns = (a - w) / (2.0 * kPi);
    ASSERT_NEAR(turns, std::round(turns), 1e-12) << a;
  }
}

TEST(NormalizeAngleTest, JetKeepsDerivativeOne) {
  using Jet = ceres::Jet<double, 1>;
  for (double a : {0.2, kPi - 1e-9, -kPi + 1e-9, 4.0, -7.5, 31.0}) {
    const Jet w = NormalizeAngle(Jet(a, 0));
    EXPECT_DOUBLE_EQ(w.a, NormalizeAngle(a)) << a;
    EXPECT_DOUBLE_EQ(w.v[0], 1.0) << a;
  }
}

TEST(RotateYawTest, QuarterTurn) {
  const double in[2] = {1.0, 2.0};
  double out[2];
  RotateYaw(0.5 * kPi, in, out);
  EXPECT_NEAR(out[0], -2.0, 1e-15);
  EXPECT_NEAR(out[1], 1.0, 1e-15);
  RotateYaw(-0.5 * kPi, in, out);
  EXPECT_NEAR(out[0], 2.0, 1e-15);
  EXPECT_NEAR(out[1], -1.0, 1e-15);
}

TEST(TagPositionTest, LeverArmRotatesAndHeightIsTheMount) {
  TagMount mount;
  mount.tag_height_m = 1.25;
  mount.p_b_tag = Eigen::Vector3d(0.5, 0.1, 7.0);  // z is ignored
  const double pose[3] = {1.0, 2.0, 0.5 * kPi};
  double p[3];
  TagPosition(pose, mount, p);
  EXPECT_NEAR(p[0], 1.0 - 0.1, 1e-15);
  EXPECT_NEAR(p[1], 2.0 + 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(p[2], 1.25);
  std::string error;
  EXPECT_TRUE(mount.IsValid(&error));
  mount.tag_height_m = std::nan("");
  EXPECT_FALSE(mount.IsValid(&error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace rovar::factors
