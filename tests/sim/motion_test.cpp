#include "rovar/sim/motion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace rovar::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int64_t kDtNs = 10'000'000;  // 100 Hz checks

double Wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

Path MakePath(std::vector<Eigen::Vector2d> waypoints, bool closed) {
  Path p;
  p.name = "test";
  p.waypoints = std::move(waypoints);
  p.closed = closed;
  return p;
}

std::vector<MotionState> Sample(const AgentMotion& m, int64_t dt_ns = kDtNs) {
  std::vector<MotionState> out;
  for (int64_t t = m.start_ns(); t <= m.end_ns(); t += dt_ns) out.push_back(m.At(t));
  return out;
}

double DistanceToPolyline(const Path& path, const Eigen::Vector2d& p) {
  double best = 1e18;
  const size_t n = path.waypoints.size();
  const size_t segments = path.closed ? n : n - 1;
  for (size_t i = 0; i < segments; ++i) {
    const Eigen::Vector2d a = path.waypoints[i], b = path.waypoints[(i + 1) % n];
    const double f = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + f * (b - a) - p).norm());
  }
  return best;
}

// A curvy route: right angles, a sharp turn, a gentle one and short segments.
Path CurvyPath() {
  return MakePath({{0, 0}, {8, 0}, {8, 6}, {3, 4}, {6, 9}, {6.5, 9.6}, {12, 9}}, false);
}

TEST(MotionTest, StraightWalkSpeeds) {
  const Path path = MakePath({{0, 0}, {30, 0}}, false);
  std::mt19937_64 rng(1);
  const AgentMotion m(path, MotionOptions{}, rng);
  EXPECT_NEAR(m.LengthM(), 30.0, 1e-9);
  const std::vector<MotionState> s = Sample(m);
  EXPECT_NEAR(s.front().x, 0.0, 1e-9);
  EXPECT_NEAR(s.back().x, 30.0, 0.01);
  EXPECT_LT(s.front().speed_mps, 0.1);  // starts and stops at rest
  EXPECT_LT(s.back().speed_mps, 0.1);
  double max_speed = 0.0;
  for (const MotionState& st : s) {
    EXPECT_NEAR(st.y, 0.0, 1e-9);
    EXPECT_NEAR(st.yaw, 0.0, 1e-9);
    max_speed = std::max(max_speed, st.speed_mps);
  }
  EXPECT_LE(max_speed, 1.4 * 1.1 + 1e-6);
  // Mean speed over the whole walk: 1.4 m/s +-10 %, a little less for the start and stop.
  const double mean = m.LengthM() / NsToSeconds(m.end_ns() - m.start_ns());
  EXPECT_GT(mean, 1.2);
  EXPECT_LT(mean, 1.5);
}

TEST(MotionTest, RunIsAboutThreeMetresPerSecond) {
  const Path path = MakePath({{0, 0}, {60, 0}}, false);
  std::mt19937_64 rng(2);
  MotionOptions options;
  options.gait = "run";
  const AgentMotion m(path, options, rng);
  const double mean = m.LengthM() / NsToSeconds(m.end_ns() - m.start_ns());
  EXPECT_GT(mean, 2.6);
  EXPECT_LT(mean, 3.3);
  double max_speed = 0.0;
  for (const MotionState& st : Sample(m)) max_speed = std::max(max_speed, st.speed_mps);
  EXPECT_LE(max_speed, 3.0 * 1.1 + 1e-6);
  EXPECT_GT(max_speed, 2.8);
}

TEST(MotionTest, SpeedVariesSlowlyWithTheSeed) {
  const Path path = MakePath({{0, 0}, {80, 0}}, false);
  std::mt19937_64 rng_a(10), rng_b(11), rng_a2(10);
  const AgentMotion a(path, MotionOptions{}, rng_a), b(path, MotionOptions{}, rng_b),
      a2(path, MotionOptions{}, rng_a2);
  EXPECT_NE(a.end_ns(), b.end_ns());
  ASSERT_EQ(a.end_ns(), a2.end_ns());
  const std::vector<MotionState> sa = Sample(a), sa2 = Sample(a2);
  for (size_t i = 0; i < sa.size(); ++i) {
    ASSERT_EQ(sa[i].x, sa2[i].x);
    ASSERT_EQ(sa[i].speed_mps, sa2[i].speed_mps);
  }
  // Cruise speed varies within +-10 % and changes slowly (no jumps between samples).
  double lo = 1e9, hi = 0.0;
  for (size_t i = 1; i < sa.size(); ++i) {
    if (sa[i].x > 5.0 && sa[i].x < 75.0) {
      lo = std::min(lo, sa[i].speed_mps);
      hi = std::max(hi, sa[i].speed_mps);
    }
    EXPECT_LT(std::abs(sa[i].speed_mps - sa[i - 1].speed_mps), 0.8 * 0.01 + 1e-6);
  }
  EXPECT_GE(lo, 1.4 * 0.9 - 1e-6);
  EXPECT_LE(hi, 1.4 * 1.1 + 1e-6);
  EXPECT_GT(hi - lo, 0.05);  // it does vary
}

class CurvyMotionTest : public ::testing::TestWithParam<const char*> {};

TEST_P(CurvyMotionTest, StaysOnThePathContinuousAndBounded) {
  const std::string gait = GetParam();
  const Path path = CurvyPath();
  std::mt19937_64 rng(4);
  MotionOptions options;
  options.gait = gait;
  const AgentMotion m(path, options, rng);
  const double w_max = gait == "walk" ? 2.5 : 3.5;
  const double a_lat = gait == "walk" ? 1.5 : 3.0;
  const double v_max = (gait == "walk" ? 1.4 : 3.0) * 1.1;
  const std::vector<MotionState> s = Sample(m);
  ASSERT_GT(s.size(), 100u);
  double max_rate = 0.0;
  for (size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector2d p(s[i].x, s[i].y);
    EXPECT_LT(DistanceToPolyline(path, p), options.corner_radius_m) << "t " << s[i].t_ns;
    EXPECT_LE(std::abs(s[i].yaw_rate_rps), w_max + 1e-6);
    EXPECT_LE(s[i].speed_mps * std::abs(s[i].yaw_rate_rps), a_lat + 1e-6);
    max_rate = std::max(max_rate, std::abs(s[i].yaw_rate_rps));
    if (i == 0) continue;
    const Eigen::Vector2d prev(s[i - 1].x, s[i - 1].y);
    const double step = (p - prev).norm();
    EXPECT_LE(step, v_max * 0.01 + 1e-6);  // continuity: no jumps
    EXPECT_LE(std::abs(Wrap(s[i].yaw - s[i - 1].yaw)), w_max * 0.01 + 1e-6);
    if (step > 0.005) {
      // yaw is the direction of travel.
      const double heading = std::atan2(p.y() - prev.y(), p.x() - prev.x());
      const double mid_yaw = s[i - 1].yaw + 0.5 * Wrap(s[i].yaw - s[i - 1].yaw);
      EXPECT_LT(std::abs(Wrap(heading - mid_yaw)), 0.02);
    }
  }
  // yaw_rate agrees with the change of yaw (integrated over 0.5 s windows: the rate steps
  // where a line meets an arc, so pointwise differences would smear the step).
  for (size_t i = 0; i + 50 < s.size(); i += 25) {
    double integral = 0.0, turned = 0.0;
    for (size_t k = i + 1; k <= i + 50; ++k) {
      integral += 0.5 * (s[k].yaw_rate_rps + s[k - 1].yaw_rate_rps) * 0.01;
      turned += Wrap(s[k].yaw - s[k - 1].yaw);
    }
    EXPECT_NEAR(integral, turned, 0.03) << "window at t " << s[i].t_ns;
  }
  EXPECT_GT(max_rate, 0.8);  // it does turn
  // Ends at the last waypoint, at rest.
  EXPECT_LT((Eigen::Vector2d(s.back().x, s.back().y) - path.waypoints.back()).norm(), 0.02);
  EXPECT_LT(s.back().speed_mps, 0.1);
}

INSTANTIATE_TEST_SUITE_P(Gaits, CurvyMotionTest, ::testing::Values("walk", "run"));

TEST(MotionTest, ReverseAndStartOffset) {
  const Path path = CurvyPath();
  std::mt19937_64 rng(5);
  MotionOptions options;
  options.reverse = true;
  options.start_offset_s = 4.5;
  const AgentMotion m(path, options, rng);
  EXPECT_EQ(m.start_ns(), SecondsToNs(4.5));
  const MotionState first = m.At(0);  // clamped to the start
  EXPECT_EQ(first.t_ns, m.start_ns());
  EXPECT_LT((Eigen::Vector2d(first.x, first.y) - path.waypoints.back()).norm(), 1e-6);
  const MotionState last = m.At(m.end_ns() + kNsPerSecond);
  EXPECT_LT((Eigen::Vector2d(last.x, last.y) - path.waypoints.front()).norm(), 0.02);
  // The reversed walk heads from (12, 9) towards (6.5, 9.6): west.
  const MotionState early = m.At(m.start_ns() + 2 * kNsPerSecond);
  EXPECT_LT(std::abs(Wrap(early.yaw - std::atan2(0.6, -5.5))), 0.05);
}

TEST(MotionTest, OpenPathBackAndForth) {
  const Path path = MakePath({{0, 0}, {10, 0}, {10, 5}}, false);
  std::mt19937_64 rng(6);
  MotionOptions one;
  std::mt19937_64 rng1(6);
  const AgentMotion single(path, one, rng1);
  MotionOptions options;
  options.laps = 3;  // out, back, out
  const AgentMotion m(path, options, rng);
  EXPECT_NEAR(m.LengthM(), 3.0 * single.LengthM(), 1e-9);
  const std::vector<MotionState> s = Sample(m);
  // Two turnarounds on the spot: the agent stands while the yaw turns by pi.
  int stops = 0;
  bool standing = false;
  double yaw_at_stop = 0.0;
  for (const MotionState& st : s) {
    const bool still = st.speed_mps < 1e-9 && std::abs(st.yaw_rate_rps) > 0.5;
    if (still && !standing) {
      ++stops;
      yaw_at_stop = st.yaw;
    }
    if (!still && standing && st.speed_mps > 0.0) {
      EXPECT_NEAR(std::abs(Wrap(st.yaw - yaw_at_stop)), kPi, 0.1);
    }
    standing = still;
  }
  EXPECT_EQ(stops, 2);
  // After two traversals it is back at the start, after three at the far end.
  EXPECT_LT((Eigen::Vector2d(s.back().x, s.back().y) - path.waypoints.back()).norm(), 0.02);
  bool visited_start_again = false;
  for (size_t i = s.size() / 3; i < s.size(); ++i) {
    visited_start_again = visited_start_again || std::hypot(s[i].x, s[i].y) < 0.02;
  }
  EXPECT_TRUE(visited_start_again);
}

TEST(MotionTest, ClosedLoopLaps) {
  const Path path = MakePath({{0, 0}, {6, 0}, {6, 4}, {0, 4}}, true);
  std::mt19937_64 rng(7);
  MotionOptions options;
  options.laps = 3;
  const AgentMotion m(path, options, rng);
  // Perimeter 20 m minus the corner cut: 4 corners of radius 0.6, each saving 2r - r pi/2.
  const double loop = 20.0 - 4.0 * (2.0 * 0.6 - 0.6 * kPi / 2.0);
  EXPECT_NEAR(m.LengthM(), 3.0 * loop, 1e-3);
  const std::vector<MotionState> s = Sample(m);
  // Never stops between laps; ends where it started.
  for (const MotionState& st : s) {
    if (st.t_ns > m.start_ns() + 3 * kNsPerSecond && st.t_ns < m.end_ns() - 3 * kNsPerSecond) {
      EXPECT_GT(st.speed_mps, 0.5);
    }
    EXPECT_LT(DistanceToPolyline(path, {st.x, st.y}), options.corner_radius_m);
  }
  EXPECT_LT(std::hypot(s.back().x - s.front().x, s.back().y - s.front().y), 0.02);
  // Counter-clockwise loop: the yaw turns by +2 pi per lap.
  double turned = 0.0;
  for (size_t i = 1; i < s.size(); ++i) turned += Wrap(s[i].yaw - s[i - 1].yaw);
  EXPECT_NEAR(turned, 3.0 * 2.0 * kPi, 0.05);

  // Reversed: clockwise, from the same first waypoint's corner.
  MotionOptions reversed = options;
  reversed.reverse = true;
  std::mt19937_64 rng2(7);
  const AgentMotion r(path, reversed, rng2);
  const std::vector<MotionState> sr = Sample(r);
  double turned_r = 0.0;
  for (size_t i = 1; i < sr.size(); ++i) turned_r += Wrap(sr[i].yaw - sr[i - 1].yaw);
  EXPECT_NEAR(turned_r, -3.0 * 2.0 * kPi, 0.05);
  EXPECT_LT(std::hypot(sr.front().x, sr.front().y), 1.0);
}

TEST(MotionTest, CornerRadiusClampedOnShortSegments) {
  // Segments of 0.5 m with a 2 m corner radius: the tangent length is clamped to 0.25 m.
  const Path path = MakePath({{0, 0}, {0.5, 0}, {0.5, 0.5}, {1.0, 0.5}, {1.0, 1.0}}, false);
  std::mt19937_64 rng(8);
  MotionOptions options;
  options.corner_radius_m = 2.0;
  const AgentMotion m(path, options, rng);
  for (const MotionState& st : Sample(m)) {
    EXPECT_LT(DistanceToPolyline(path, {st.x, st.y}), 0.25 * std::sqrt(2.0) + 1e-6);
    EXPECT_LE(std::abs(st.yaw_rate_rps), 2.5 + 1e-6);
  }
  EXPECT_LT(m.LengthM(), 2.0);
  EXPECT_GT(m.LengthM(), 1.5);
}

}  // namespace
}  // namespace rovar::sim
