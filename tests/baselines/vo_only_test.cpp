#include "rovar/baselines/vo_only.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rovar/error.hpp"
#include "rovar/vo/vo_deltas.hpp"

namespace rovar {
namespace {

// An agent walking a circle of radius 5 m at 1.25 m/s; GT at 50 Hz, VO at 30 Hz in a VO
// frame rotated by 1 rad and shifted by (3, -2) from the world.
Recording CircleRecording(bool with_reset) {
  Recording rec;
  rec.meta.tag_height_m = 1.2;
  const double radius = 5.0, omega = 0.25;  // rad/s
  for (int i = 0; i <= 50 * 20; ++i) {
    const double t = i / 50.0;
    rec.gt.push_back({SecondsToNs(t), "a0", radius * std::cos(omega * t),
                      radius * std::sin(omega * t), std::nullopt});
  }
  const double off_yaw = 1.0, off_x = 3.0, off_y = -2.0;
  for (int i = 0; i <= 30 * 20; ++i) {
    const double t = i / 30.0;
    const double wx = radius * std::cos(omega * t), wy = radius * std::sin(omega * t);
    const double wyaw = omega * t + M_PI / 2;
    double x = std::cos(off_yaw) * wx - std::sin(off_yaw) * wy + off_x;
    double y = std::sin(off_yaw) * wx + std::cos(off_yaw) * wy + off_y;
    double yaw = wyaw + off_yaw;
    if (with_reset && t >= 10.0) {  // re-initialised in a new frame: rotated 2 rad, 47 m away
      const double rx = std::cos(2.0) * x - std::sin(2.0) * y + 40.0;
      const double ry = std::sin(2.0) * x + std::cos(2.0) * y - 25.0;
      x = rx;
      y = ry;
      yaw += 2.0;
    }
    rec.vo.push_back({SecondsToNs(t), "a0", x, y, vo::WrapAngle(yaw), 500, std::nullopt});
  }
  return rec;
}

double MaxError(const Trajectory& est, const Recording& rec) {
  double worst = 0.0;
  for (const TrajectoryPoint& p : est.points) {
    const double t = NsToSeconds(p.t_ns);
    const double gx = 5.0 * std::cos(0.25 * t), gy = 5.0 * std::sin(0.25 * t);
    worst = std::max(worst, std::hypot(p.p_w_b.x() - gx, p.p_w_b.y() - gy));
  }
  (void)rec;
  return worst;
}

TEST(VoOnly, RecoversTheWorldFrameFromTheStart) {
  const Recording rec = CircleRecording(false);

  const Trajectories est = baselines::VoOnly(rec);
  ASSERT_EQ(est.count("a0"), 1u);
  EXPECT_EQ(est.at("a0").points.size(), rec.vo.size());
  // Exact but for the chord of linear GT interpolation in the start fit (~1e-5 m).
  EXPECT_LT(MaxError(est.at("a0"), rec), 1e-4);
  EXPECT_NEAR(est.at("a0").points.front().p_w_b.z(), 1.2, 1e-12);
  // Heading: tangent of the circle at t = 0 is +y.
  EXPECT_NEAR(est.at("a0").points.front().Yaw(), M_PI / 2, 1e-6);
}

TEST(VoOnly, NeverChainsAcrossAReset) {
  const Recording rec = CircleRecording(true);

  const Trajectories est = baselines::VoOnly(rec);
  // The jump of 47 m is not motion; only the one frame of motion at the reset is lost
  // (1.25 m/s / 30 Hz = 4 cm), and its heading error swings the rest by a little.
  EXPECT_LT(MaxError(est.at("a0"), rec), 0.2);
}

TEST(VoOnly, MissingStreamsAreClearErrors) {
  Recording rec = CircleRecording(false);
  rec.gt.clear();

  try {
    baselines::VoOnly(rec);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("gt.csv"), std::string::npos) << e.what();
  }
  rec = CircleRecording(false);
  rec.vo.clear();
  EXPECT_THROW(baselines::VoOnly(rec), DataError);
}

TEST(VoDeltas, DetectsJumpsAndGaps) {
  std::vector<VoSample> s = {
      {0, "a", 0, 0, 0, 300, std::nullopt},
      {SecondsToNs(0.1), "a", 0.1, 0, 0, 300, std::nullopt},
      {SecondsToNs(0.2), "a", 5.0, 0, 0, 300, std::nullopt},  // 49 m/s: a jump
      {SecondsToNs(0.3), "a", 5.1, 0, 0, 300, std::nullopt},
      {SecondsToNs(2.0), "a", 5.2, 0, 0, 300, std::nullopt}};  // a 1.7 s gap
  const auto d = vo::BodyDeltas(s);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_FALSE(d[0].reset);
  EXPECT_NEAR(d[0].dx, 0.1, 1e-12);
  EXPECT_TRUE(d[1].reset);
  EXPECT_EQ(d[1].dx, 0.0);
  EXPECT_FALSE(d[2].reset);
  EXPECT_TRUE(d[3].reset);
}

TEST(VoDeltas, BodyFrameDeltaOfARotatedPose) {
  // Facing +y (yaw pi/2), moving +y by 1 m is 1 m forward in the body frame.
  std::vector<VoSample> s = {{0, "a", 1, 1, M_PI / 2, 300, std::nullopt},
                             {SecondsToNs(0.5), "a", 1, 2, M_PI / 2 + 0.1, 300, std::nullopt}};
  const auto d = vo::BodyDeltas(s);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].dx, 1.0, 1e-12);
  EXPECT_NEAR(d[0].dy, 0.0, 1e-12);
  EXPECT_NEAR(d[0].dyaw, 0.1, 1e-12);
  EXPECT_NEAR(vo::WrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(vo::WrapAngle(-M_PI), M_PI, 1e-12);
}

}  // namespace
}  // namespace rovar
