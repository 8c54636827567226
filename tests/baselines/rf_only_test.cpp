#include "rovar/baselines/rf_only.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/sim/simulator.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

// The tag walks at (1.2, 0.5) m/s from (2, 2) at height 1.2 m for 4 s; five anchors are
// ranged in turn, one every 1 / 75 s (epochs at 15 Hz), with exact ranges plus `bias_m`.
// Epoch `lossy` (20; -1: none) loses all but two anchors. With `repeats` > 1 each anchor
// is ranged that many times in a row (the ranges still 1 / 75 s apart, the rounds fewer).
const Eigen::Vector3d kV(1.2, 0.5, 0.0);
Eigen::Vector3d TruePosition(double t_s) { return Eigen::Vector3d(2, 2, 1.2) + kV * t_s; }

Recording WalkingRecording(double bias_m = 0.0, int repeats = 1, int lossy = 20) {
  Recording rec;
  rec.anchors = {{"A0", {0, 0, 2.5}},
                 {"A1", {10, 0, 2.5}},
                 {"A2", {10, 8, 2.5}},
                 {"A3", {0, 8, 2.5}},
                 {"A4", {5, -0.5, 2.4}}};
  rec.meta.tag_height_m = 1.2;
  rec.meta.agents = {"a0"};
  const int n = static_cast<int>(rec.anchors.size());
  for (int e = 0; e < 60 / repeats; ++e) {
    for (int j = 0; j < n * repeats; ++j) {
      if (e == lossy && j >= 2 * repeats) continue;
      const int64_t t_ns = SecondsToNs((e * n * repeats + j) / 75.0);
      UwbRange r;
      r.t_ns = t_ns;
      r.agent = "a0";
      r.anchor = rec.anchors[j / repeats].id;
      r.range_m =
          (TruePosition(NsToSeconds(t_ns)) - rec.anchors[j / repeats].p_w_anchor).norm() + bias_m;
      rec.uwb.push_back(r);
    }
  }
  for (int i = 0; i <= 200; ++i) {
    const double t = i / 50.0;
    const Eigen::Vector3d p = TruePosition(t);
    rec.gt.push_back({SecondsToNs(t), "a0", p.x(), p.y(), std::nullopt});
  }
  return rec;
}

double WorstErrorAfter(const Trajectory& trajectory, double t0_s) {
  double worst = 0.0;
  for (const TrajectoryPoint& p : trajectory.points) {
    if (NsToSeconds(p.t_ns) < t0_s) continue;
    worst = std::max(worst, (p.p_w_b - TruePosition(NsToSeconds(p.t_ns))).head<2>().norm());
  }
  return worst;
}

TEST(RfOnly, HandMadeWalkWithAKnownAnswer) {
  const Recording rec = WalkingRecording();
  baselines::RfOnlyReport report;
  const Trajectories est = baselines::RfOnly(rec, {}, &report);
  ASSERT_EQ(est.count("a0"), 1u);
  const Trajectory& t = est.at("a0");
  EXPECT_EQ(report.epochs, 60);
  EXPECT_EQ(report.fixes, 59);
  EXPECT_EQ(report.failed["too_few_ranges"], 1);
  ASSERT_EQ(t.points.size(), 59u);
  // One point per epoch at the last range's time, z at the tag height, yaw 0.
  EXPECT_EQ(t.points[0].t_ns, SecondsToNs(4.0 / 75.0));
  for (const TrajectoryPoint& p : t.points) {
    EXPECT_NEAR(p.p_w_b.z(), 1.2, 1e-12);
    EXPECT_TRUE(p.q_w_b.isApprox(Eigen::Quaterniond::Identity()));
    ASSERT_TRUE(p.cov_xy);
    EXPECT_GT(p.cov_xy->determinant(), 0.0);
  }
  // The first fixes lag (no velocity yet: the first range is 4 / 75 s = 7 cm behind);
  // with the velocity fed back from the fixes (over 0.5 s) the error dies out, about
  // tenfold every 0.5 s, also across the failed epoch.
  EXPECT_GT(WorstErrorAfter(t, 0.0), 0.01);
  EXPECT_LT(WorstErrorAfter(t, 1.5), 1e-4);
  EXPECT_LT(WorstErrorAfter(t, 3.0), 1e-6);

  // Without propagation every fix lags.
  baselines::RfOnlyOptions none;
  none.epochs.propagation = rf::MotionPropagation::kNone;
  EXPECT_GT(WorstErrorAfter(baselines::RfOnly(rec, none).at("a0"), 2.5), 0.01);
}

// Each anchor ranged three times in a row (a tag passing beacons, no rate declared):
// closing an epoch on every repeat made epochs of one or two anchors and no fix; an epoch
// now holds a fix's anchors, their latest ranges, and the fixes are as exact.
TEST(RfOnly, AnchorsRangedInTurnStillGiveFixes) {
  const Recording rec = WalkingRecording(0.0, 3);
  baselines::RfOnlyReport report;
  const Trajectories est = baselines::RfOnly(rec, {}, &report);
  std::printf("anchors ranged 3 times in turn: %d fixes from %d epochs, %d ranges superseded\n",
              report.fixes, report.epochs, report.ranges_superseded);
  EXPECT_GE(report.fixes, 20);
  EXPECT_GE(report.fixes, report.epochs - 1);
  EXPECT_GT(report.ranges_superseded, 150);
  EXPECT_LT(WorstErrorAfter(est.at("a0"), 1.0), 0.05);
}

TEST(RfOnly, HeadingFromMotion) {
  baselines::RfOnlyOptions options;
  options.yaw_from_motion = true;
  const Trajectory t = baselines::RfOnly(WalkingRecording(), options).at("a0");
  EXPECT_NEAR(t.points.back().Yaw(), std::atan2(0.5, 1.2), 1e-6);
  EXPECT_EQ(t.points.front().Yaw(), 0.0);  // no velocity yet
}

TEST(RfOnly, ConstantBiasesAreSubtracted) {
  const Recording rec = WalkingRecording(0.3);
  EXPECT_GT(WorstErrorAfter(baselines::RfOnly(rec).at("a0"), 2.5), 0.05);
  baselines::RfOnlyOptions global;
  global.range_bias_m = 0.3;
  EXPECT_LT(WorstErrorAfter(baselines::RfOnly(rec, global).at("a0"), 3.0), 1e-6);
  baselines::RfOnlyOptions per_anchor;
  per_anchor.range_bias_m = 0.1;
  for (const Anchor& a : rec.anchors) per_anchor.anchor_range_bias_m[a.id] = 0.2;
  EXPECT_LT(WorstErrorAfter(baselines::RfOnly(rec, per_anchor).at("a0"), 3.0), 1e-6);
}

// No lost epoch here: its two ranges would join the next round's first range into an
// epoch of 3 anchors with the NLoS one, a fix the oracle cannot mend (it picks only
// among more than k).
TEST(RfOnly, SelectionAndOracle) {
  Recording rec = WalkingRecording(0.0, 1, -1);
  for (UwbRange& r : rec.uwb) {
    if (r.anchor == "A2") r.range_m += 2.0;  // an NLoS anchor
  }
  const double all_error = WorstErrorAfter(baselines::RfOnly(rec).at("a0"), 2.5);
  EXPECT_GT(all_error, 0.2);
  // Leave A2 out by hand.
  baselines::RfOnlyOptions options;
  options.select = [](const std::vector<rf::AnchorReading>& readings) {
    std::vector<int> keep;
    for (size_t i = 0; i < readings.size(); ++i) {
      if (readings[i].range.anchor != "A2") keep.push_back(static_cast<int>(i));
    }
    return keep;
  };
  EXPECT_LT(WorstErrorAfter(baselines::RfOnly(rec, options).at("a0"), 3.0), 1e-6);
  // The oracle finds it (the best 4 of 5 by GT).
  baselines::RfOnlyOptions oracle;
  oracle.oracle_k = 4;
  EXPECT_LT(WorstErrorAfter(baselines::RfOnly(rec, oracle).at("a0"), 3.0), 1e-6);
}

TEST(RfOnly, ClearErrors) {
  Recording rec = WalkingRecording();
  baselines::RfOnlyOptions bad;
  bad.multilateration.range_sigma_m = -1.0;
  EXPECT_THROW(baselines::RfOnly(rec, bad), DataError);
  baselines::RfOnlyOptions oracle;
  oracle.oracle_k = 3;
  rec.gt.clear();
  EXPECT_THROW(baselines::RfOnly(rec, oracle), DataError);
  rec.uwb.clear();
  try {
    baselines::RfOnly(rec);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("uwb.csv"), std::string::npos) << e.what();
  }
  std::string error;
  EXPECT_TRUE(baselines::RfOnlyOptions{}.IsValid(&error)) << error;
  baselines::RfOnlyOptions nan_bias;
  nan_bias.anchor_range_bias_m["A0"] = std::nan("");
  EXPECT_FALSE(nan_bias.IsValid(&error));
  EXPECT_NE(error.find("A0"), std::string::npos);
}

double MedianAte(const Trajectories& est, const Recording& rec, const std::string& agent) {
  return eval::ComputeAte(est.at(agent), eval::GtOfAgent(rec, agent)).stats.median;
}

TEST(RfOnly, SimulatedOfficeFavorable) {
  using testing::SourcePath;
  const sim::Environment env =
      sim::LoadEnvironment(SourcePath("config/environments/office-1.yaml"));
  const sim::UwbModelParams uwb = sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  const sim::VoModelParams vo = sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml"));
  sim::SimOptions options;  // favorable, walk, seed 1, the corridor
  options.agents = 2;
  const Recording rec = sim::Simulate(env, uwb, vo, options);

  baselines::RfOnlyReport report;
  const Trajectories est = baselines::RfOnly(rec, {}, &report);
  ASSERT_EQ(est.size(), 2u);
  for (const auto& [agent, trajectory] : est) {
    const eval::AteResult ate = eval::ComputeAte(trajectory, eval::GtOfAgent(rec, agent));
    std::cout << "[ ate      ] rf, office-1 favorable, all anchors, agent " << agent << ": median "
              << ate.stats.median << " m, p90 " << ate.stats.p90 << " m over " << ate.n_associated
              << " fixes\n";
    EXPECT_LT(ate.stats.median, 0.3) << agent;
    EXPECT_GT(ate.n_associated, 200);
  }
  EXPECT_GT(report.fixes, 0.95 * report.epochs);

  // Figures for the note (not asserted beyond sanity): other propagations, the oracle's 3.
  baselines::RfOnlyOptions none;
  none.epochs.propagation = rf::MotionPropagation::kNone;
  baselines::RfOnlyOptions two_fixes;
  two_fixes.epochs.velocity_window_s = 0.0;
  baselines::RfOnlyOptions oracle;
  oracle.oracle_k = 3;
  const Trajectories est_none = baselines::RfOnly(rec, none);
  const Trajectories est_two_fixes = baselines::RfOnly(rec, two_fixes);
  const Trajectories est_oracle = baselines::RfOnly(rec, oracle);
  std::cout << "[ ate      ] rf a0 median: constant_velocity over 0.5 s "
            << MedianAte(est, rec, "a0") << " m, over the two last fixes "
            << MedianAte(est_two_fixes, rec, "a0") << " m, none " << MedianAte(est_none, rec, "a0")
            << " m, oracle best 3 " << MedianAte(est_oracle, rec, "a0") << " m\n";
  EXPECT_LT(MedianAte(est_oracle, rec, "a0"), MedianAte(est, rec, "a0"));
}

}  // namespace
}  // namespace rovar
