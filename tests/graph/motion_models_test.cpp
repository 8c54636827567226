// The motion models beyond VO: a tag height that is a state (free, or held by a prior)
// and the constant-velocity prior, with its density estimated from the fixes, where
// there is no odometry.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/smoother.hpp"
#include "rovar/rf/multilateration.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::graph {
namespace {

struct Truth {
  int64_t t_ns;
  Eigen::Vector3d p;
};

// The ranges to `p` from five anchors, two of them at 1.86 m and three on the floor
// (ISAS-Walk1's layout), noise 0.05 m.
std::vector<rf::RangeObs> RangesTo(const Eigen::Vector3d& p, std::mt19937* rng) {
  const std::pair<const char*, Eigen::Vector3d> anchors[] = {{"a1", {0.0, 0.0, 0.0}},
                                                             {"a2", {2.6, 2.7, 0.0}},
                                                             {"a3", {5.5, 0.05, 1.86}},
                                                             {"a4", {3.1, -2.6, 1.85}},
                                                             {"a5", {5.5, 0.0, 0.0}}};
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<rf::RangeObs> ranges;
  for (const auto& [id, anchor] : anchors) {
    rf::RangeObs r;
    r.anchor = id;
    r.p_w_anchor = anchor;
    r.range_m = (p - anchor).norm() + noise(*rng);
    ranges.push_back(r);
  }
  return ranges;
}

// The epoch's 2-D multilateration fix at a known tag height (nullopt where it fails).
std::optional<Eigen::Vector2d> PlanarFix(const std::vector<rf::RangeObs>& ranges, double height_m) {
  rf::MultilaterationOptions fixed;
  fixed.tag_height_m = height_m;
  const rf::MultilaterationResult fix = rf::Multilaterate(ranges, fixed);
  if (!fix.ok()) return std::nullopt;
  return fix.p_w_tag.head<2>();
}

// A walker with a handheld tag and no odometry: a circle of radius 2 m about (2.75, 0)
// at 0.6 m/s, the tag at 1.3 + 0.4 sin(0.5 t) m, ranged at 10 Hz (RangesTo). Each
// node carries the epoch's bounded 3-D multilateration fix, as MakeEpochNode gives it.
std::vector<NodeInput> HandheldWalk(std::vector<Truth>* truth) {
  std::mt19937 rng(11);
  std::vector<NodeInput> inputs;
  for (int k = 0; k < 600; ++k) {
    const double t = 0.1 * k, angle = 0.3 * t;
    const Eigen::Vector3d p(2.75 + 2.0 * std::cos(angle), 2.0 * std::sin(angle),
                            1.3 + 0.4 * std::sin(0.5 * t));
    NodeInput input;
    input.agent = "a";
    input.t_ns = static_cast<int64_t>(k) * 100'000'000LL;
    input.ranges = RangesTo(p, &rng);
    const rf::MultilaterationResult fix = rf::Multilaterate(input.ranges, {});
    if (fix.ok()) {
      input.fix_xy = fix.p_w_tag.head<2>();
      input.fix_cov = fix.cov_xy;
      if (fix.z_estimated) input.fix_z = fix.p_w_tag.z();
    }
    inputs.push_back(input);
    truth->push_back({input.t_ns, p});
  }
  return inputs;
}

struct Errors {
  double xy = 0.0, z = 0.0;  // medians, m
};

Errors MedianErrors(const std::vector<NodeEstimate>& estimates, const std::vector<Truth>& truth) {
  std::vector<double> xy, z;
  for (const NodeEstimate& e : estimates) {
    const auto it =
        std::find_if(truth.begin(), truth.end(), [&](const Truth& s) { return s.t_ns == e.t_ns; });
    if (it == truth.end()) continue;
    xy.push_back(std::hypot(e.x - it->p.x(), e.y - it->p.y()));
    z.push_back(std::abs(e.z - it->p.z()));
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  return {median(xy), median(z)};
}

std::map<std::string, factors::TagMount> MountOf(bool height_state, double height_m) {
  factors::TagMount mount;
  mount.tag_height_m = height_m;
  mount.height_state = height_state;
  return {{"a", mount}};
}

TEST(TagHeightState, AFreeHeightFollowsAHandheldTag) {
  std::vector<Truth> truth;
  const std::vector<NodeInput> inputs = HandheldWalk(&truth);
  BatchSmoother batch({}, FactorConfig::Default(), MountOf(true, kUnknownTagHeightGuessM));
  WindowSmoother window({}, FactorConfig::Default(), MountOf(true, kUnknownTagHeightGuessM));
  std::vector<NodeEstimate> newest;
  for (const NodeInput& input : inputs) {
    batch.Update(input);
    if (const auto e = window.Update(input)) newest.push_back(*e);
  }
  const Errors b = MedianErrors(batch.Estimate(), truth);
  const Errors w = MedianErrors(newest, truth);
  // The old planar state at height 0 (a recording without tag_height_m).
  BatchSmoother planar({}, FactorConfig::Default(), MountOf(false, 0.0));
  for (const NodeInput& input : inputs) planar.Update(input);
  const Errors p = MedianErrors(planar.Estimate(), truth);
  std::printf("handheld tag: batch xy %.3f z %.3f, window xy %.3f z %.3f, planar at 0 xy %.3f m\n",
              b.xy, b.z, w.xy, w.z, p.xy);
  EXPECT_LT(b.xy, 0.03);
  EXPECT_LT(b.z, 0.06);
  EXPECT_LT(w.xy, 0.05);
  EXPECT_LT(w.z, 0.08);
  EXPECT_GT(p.xy, 2.0 * b.xy);
  const SmootherStats& stats = batch.stats();
  EXPECT_EQ(stats.factors.at("height_walk"), static_cast<int>(inputs.size()) - 1);
  EXPECT_EQ(stats.factors.at("first_height_prior"), 1);
  EXPECT_EQ(stats.factors.at("constant_velocity"), static_cast<int>(inputs.size()) - 2);
  // The density it estimated: the circle's centripetal turn is smooth (0.18 m/s^2).
  const double q = stats.tuned.at("constant_velocity sigma_acc_mps2 a");
  EXPECT_GT(q, 0.05);
  EXPECT_LT(q, 1.0);
}

TEST(TagHeightState, AHeightWithAPriorStaysNearItAndAFixedOneHasNoState) {
  std::vector<Truth> truth;
  std::vector<NodeInput> inputs = HandheldWalk(&truth);
  inputs.resize(100);
  std::map<std::string, factors::TagMount> prior = MountOf(true, 1.3);
  prior["a"].height_sigma_m = 0.01;
  BatchSmoother held({}, FactorConfig::Default(), prior);
  BatchSmoother fixed({}, FactorConfig::Default(), MountOf(false, 1.3));
  for (const NodeInput& input : inputs) {
    held.Update(input);
    fixed.Update(input);
  }
  for (const NodeEstimate& e : held.Estimate()) EXPECT_NEAR(e.z, 1.3, 0.05);
  for (const NodeEstimate& e : fixed.Estimate()) EXPECT_EQ(e.z, 1.3);
  EXPECT_EQ(held.stats().factors.at("height_prior"), 100);
  EXPECT_EQ(fixed.stats().factors.count("height_walk"), 0u);
}

// The inertial walk's angle round its circle (rad) at t (s), its pace varying; and the
// body's heading, held turned kMountYaw from the way it goes (240 deg at the start).
double WalkAngle(double t) { return 0.3 * t + 0.5 * std::sin(0.4 * t); }
constexpr double kMountYaw = 2.62;
double WalkHeading(double t) { return WalkAngle(t) + M_PI / 2 + kMountYaw; }

// An IMU on a walker going round the circle of HandheldWalk at a fixed tag height (1.3 m)
// for `seconds`, heading WalkHeading, its pace varying (so that the heading is
// observable: at a constant pace the body-frame acceleration is constant and a heading
// offset looks like an accelerometer bias), level, with a consumer-grade turn-on bias
// (gyro 0.6 deg/s, accelerometer 0.1-0.15 m/s^2), 100 Hz: dead-reckoned from a first yaw
// of 0, the position drifts by hundreds of metres in a minute. 10 Hz nodes with five
// ranges (RangesTo) and their fix.
std::vector<NodeInput> InertialWalk(double seconds, std::vector<Truth>* truth) {
  constexpr double kRadius = 2.0, kHeight = 1.3;
  const auto angle = WalkAngle;
  const auto rate = [](double t) { return 0.3 + 0.2 * std::cos(0.4 * t); };
  const auto turn = [](double t) { return -0.08 * std::sin(0.4 * t); };
  const Eigen::Vector3d bias_g(0.002, -0.003, 0.01), bias_a(0.1, -0.15, 0.05);
  std::mt19937 rng(12);
  std::vector<NodeInput> inputs;
  for (int k = 0; k <= static_cast<int>(seconds * 10); ++k) {
    NodeInput input;
    input.agent = "a";
    input.t_ns = static_cast<int64_t>(k) * 100'000'000LL;
    const double a0 = angle(0.1 * k);
    const Eigen::Vector3d p(2.75 + kRadius * std::cos(a0), kRadius * std::sin(a0), kHeight);
    input.ranges = RangesTo(p, &rng);
    input.fix_xy = PlanarFix(input.ranges, kHeight);
    for (int j = k == 0 ? 0 : -9; j <= 0; ++j) {  // (t_k-1, t_k] at 100 Hz
      const double t = 0.1 * k + 0.01 * j, a = angle(t), w = rate(t);
      const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0.0),
          tangent(-std::sin(a), std::cos(a), 0.0);
      const Eigen::Vector3d accel = kRadius * (turn(t) * tangent - w * w * radial);
      ImuSample sample;
      sample.agent = "a";
      sample.t_ns = input.t_ns + static_cast<int64_t>(j) * 10'000'000LL;
      sample.acc = Eigen::AngleAxisd(-WalkHeading(t), Eigen::Vector3d::UnitZ()) *
                       (accel + Eigen::Vector3d(0.0, 0.0, 9.81)) +
                   bias_a;
      sample.gyro = Eigen::Vector3d(0.0, 0.0, w) + bias_g;
      input.imu.push_back(sample);
    }
    inputs.push_back(input);
    truth->push_back({input.t_ns, p});
  }
  return inputs;
}

TEST(InertialBatch, StartsAtTheFixesAndFindsItsHeading) {
  std::vector<Truth> truth;
  const std::vector<NodeInput> inputs = InertialWalk(60.0, &truth);
  BatchSmoother batch({}, FactorConfig::Default(), MountOf(false, 1.3));
  for (const NodeInput& input : inputs) batch.Update(input);
  const std::vector<NodeEstimate> estimates = batch.Estimate();
  std::vector<double> heading_errors;
  for (const NodeEstimate& e : estimates) {
    const double error = std::remainder(e.yaw - WalkHeading(e.t_ns * 1e-9), 2.0 * M_PI);
    heading_errors.push_back(std::abs(error));
  }
  std::sort(heading_errors.begin(), heading_errors.end());
  const Errors errors = MedianErrors(estimates, truth);
  std::printf(
      "inertial batch, 60 s: xy %.3f m, heading %.3f rad median, %d ranges rejected\n", errors.xy,
      heading_errors[heading_errors.size() / 2],
      batch.stats().rejected.count("uwb_range") ? batch.stats().rejected.at("uwb_range") : 0);
  EXPECT_EQ(batch.stats().factors.at("imu"), static_cast<int>(inputs.size()) - 1);
  EXPECT_LT(errors.xy, 0.03);
  EXPECT_LT(heading_errors[heading_errors.size() / 2], 0.05);
  EXPECT_EQ(batch.stats().rejected.count("uwb_range"), 0u);
}

TEST(ConstantVelocity, TheBatchStartsNodesWithoutOdometryAtTheirFix) {
  // A 30 m walk past the anchors at 1 m/s, no odometry. A window predicts each node
  // from the solved one before; a batch's previous node is a guess too, so it starts
  // each node at its fix: one Levenberg-Marquardt iteration then lands near the truth
  // (from chained constant-velocity guesses, all at the first node: 7.5 m median).
  std::mt19937 rng(13);
  std::vector<NodeInput> inputs;
  std::vector<Truth> truth;
  for (int k = 0; k <= 300; ++k) {
    const Eigen::Vector3d p(-12.0 + 0.1 * k, 1.0, 1.3);
    NodeInput input;
    input.agent = "a";
    input.t_ns = static_cast<int64_t>(k) * 100'000'000LL;
    input.ranges = RangesTo(p, &rng);
    input.fix_xy = PlanarFix(input.ranges, 1.3);
    inputs.push_back(input);
    truth.push_back({input.t_ns, p});
  }
  SmootherOptions one_step;
  one_step.batch_max_iterations = 1;
  BatchSmoother batch(one_step, FactorConfig::Default(), MountOf(false, 1.3));
  for (const NodeInput& input : inputs) batch.Update(input);
  const Errors errors = MedianErrors(batch.Estimate(), truth);
  std::printf("batch after one iteration: xy %.3f m median\n", errors.xy);
  EXPECT_LT(errors.xy, 0.1);
}

TEST(ConstantVelocity, OnlyWhereTheOdometryIsMissing) {
  const sim::Environment env =
      sim::LoadEnvironment(testing::SourcePath("config/environments/office-1.yaml"));
  sim::SimOptions options;
  options.seed = 4;
  Recording rec = sim::Simulate(
      env, sim::LoadUwbModelParams(testing::SourcePath("config/sim/uwb_model.yaml")),
      sim::LoadVoModelParams(testing::SourcePath("config/sim/vo_model.yaml")), options);
  const auto count = [&](const Recording& r) {
    std::vector<NodeInput> inputs = BuildNodeInputs(r);
    inputs.resize(200);
    WindowSmoother window({}, FactorConfig::Default(), TagMounts(r.meta, r.Agents()));
    for (const NodeInput& input : inputs) window.Update(input);
    const auto it = window.stats().factors.find("constant_velocity");
    return it == window.stats().factors.end() ? 0 : it->second;
  };
  const int with_vo = count(rec);
  rec.vo.clear();
  const int without = count(rec);
  std::printf("constant_velocity factors over 200 nodes: %d with VO, %d without\n", with_vo,
              without);
  EXPECT_LT(with_vo, 20);  // only across VO resets
  EXPECT_EQ(without, 198);
}

}  // namespace
}  // namespace rovar::graph
