// VO drift (rovar/vo/drift.hpp): evo's RPE pairs and errors on trajectories with known
// errors (scale, yaw rate, drift about a horizontal axis), association, Sim(3), the
// planar recording version with resets, the real estimators of evo's test data, and
// the simulator's VO model against the real indoor range.

#include "rovar/vo/drift.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "rovar/error.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/sim_report.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/vo/camera.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::vo {
namespace {

using testing::SharedDataAvailable;
using testing::SharedDataPath;
using testing::SourcePath;

const std::string kEvo = "MichaelGrupp+evo/test/data";
constexpr double kDt = 1.0 / 30.0;

Eigen::Isometry3d Planar(double x, double y, double yaw, double z = 0.0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

// A body walking at 1.35 m/s (0.045 m per 30 Hz frame), turning with `turn` rad/frame.
Trajectory3d Walk(int n, double turn, double step = 0.045) {
  Trajectory3d t;
  t.source = "walk";
  double x = 1.0, y = 2.0, yaw = 0.3;
  for (int k = 0; k < n; ++k) {
    t.poses.push_back({SecondsToNs(1000.0 + k * kDt), Planar(x, y, yaw, 1.5)});
    x += step * std::cos(yaw);
    y += step * std::sin(yaw);
    yaw += turn * (1.0 + 0.5 * std::sin(0.01 * k));
  }
  return t;
}

// The estimate that integrates the GT's body motion, with an extra rotation about body
// z of `yaw_rate` rad/s per frame.
Trajectory3d WithYawDrift(const Trajectory3d& gt, double yaw_rate) {
  Trajectory3d est = gt;
  est.source = "drifting";
  for (size_t k = 1; k < gt.size(); ++k) {
    const Eigen::Isometry3d step = gt.poses[k - 1].T_w_b.inverse() * gt.poses[k].T_w_b;
    est.poses[k].T_w_b = est.poses[k - 1].T_w_b * step * Planar(0, 0, yaw_rate * kDt);
  }
  return est;
}

TEST(Drift, IdenticalMotionHasZeroErrorAndEvoPairs) {
  const Trajectory3d gt = Walk(2000, 0.01);
  // The estimate in another world frame (RPE is invariant to it).
  Trajectory3d est = gt;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.2, -0.5, 1).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-4, 9, 2);
  for (TimedPose& p : est.poses) p.T_w_b = T * p.T_w_b;
  const DriftResult r = ComputeDrift(est, gt);
  EXPECT_EQ(r.n_estimate, 2000);
  EXPECT_EQ(r.n_associated, 2000);
  // evo's consecutive pairs: a pose is kept every 23 steps (22 x 0.045 m < 1 m <= 23 x
  // 0.045 m), from index 23 on: 86 kept indices, 85 pairs.
  ASSERT_EQ(r.rpe_m.size(), 85u);
  for (size_t k = 0; k < r.rpe_m.size(); ++k) {
    EXPECT_NEAR(r.rpe_m[k], 0.0, 1e-9);
    EXPECT_NEAR(r.rpe_rot_deg[k], 0.0, 1e-6);
  }
  EXPECT_NEAR(r.path_length_m, 1999 * 0.045, 1e-6);
  // 66.6 s: windows start every second while 60 s remain: 0..6 s, 7 windows.
  EXPECT_EQ(r.heading_deg_per_min.size(), 7u);
  EXPECT_NEAR(r.heading_stats.max, 0.0, 1e-6);
  EXPECT_EQ(r.scale, 1.0);
  // All pairs: every start index with a pose 1..1.1 m of path further on.
  DriftOptions all;
  all.all_pairs = true;
  const DriftResult ra = ComputeDrift(est, gt, all);
  EXPECT_EQ(ra.rpe_m.size(), 2000u - 23u);
}

TEST(Drift, ScaleErrorAndSim3Alignment) {
  const Trajectory3d gt = Walk(1000, 0.0);  // a straight line
  Trajectory3d est = gt;
  for (TimedPose& p : est.poses) p.T_w_b.translation() *= 1.05;
  const DriftResult r = ComputeDrift(est, gt);
  ASSERT_GT(r.rpe_ratio.size(), 10u);
  // |t_P - t_Q| = 0.05 |t_Q| over an estimate path of 1.05 |t_Q|.
  for (double v : r.rpe_ratio) EXPECT_NEAR(v, 0.05 / 1.05, 1e-9);
  EXPECT_NEAR(r.rpe_ratio_stats.median, 0.05 / 1.05, 1e-9);
  DriftOptions sim3;
  sim3.alignment = DriftAlignment::kSim3;
  const DriftResult aligned = ComputeDrift(est, gt, sim3);
  EXPECT_NEAR(aligned.scale, 1.0 / 1.05, 1e-9);
  EXPECT_EQ(aligned.alignment, DriftAlignment::kSim3);
  EXPECT_NEAR(aligned.rpe_ratio_stats.max, 0.0, 1e-9);
  // A scale-free (monocular-like) estimate at 0.3 of the size in another frame.
  Trajectory3d mono = Walk(1000, 0.01);
  for (TimedPose& p : mono.poses) {
    p.T_w_b.translation() *= 0.3;
    p.T_w_b = Planar(3, -1, 2.0) * p.T_w_b;
  }
  const DriftResult m = ComputeDrift(mono, Walk(1000, 0.01), sim3);
  EXPECT_NEAR(m.scale, 1.0 / 0.3, 1e-6);
  EXPECT_NEAR(m.rpe_m_stats.max, 0.0, 1e-6);
  EXPECT_EQ(ParseDriftAlignment("sim3"), DriftAlignment::kSim3);
  EXPECT_EQ(DriftAlignmentName(DriftAlignment::kNone), "none");
  EXPECT_THROW(ParseDriftAlignment("se3"), DataError);
}

TEST(Drift, KnownYawRateGivesItsHeadingDriftPerMinute) {
  const Trajectory3d gt = Walk(3601, 0.01);  // 120 s
  const double deg_per_min = 2.0;
  const Trajectory3d est = WithYawDrift(gt, deg_per_min * M_PI / 180.0 / 60.0);
  const DriftResult r = ComputeDrift(est, gt);
  EXPECT_EQ(r.heading_deg_per_min.size(), 61u);  // starts at 0, 1, ..., 60 s
  for (double v : r.heading_deg_per_min) EXPECT_NEAR(v, deg_per_min, 1e-6);
  // The rotation part of evo's RPE sees it too: 2 deg/min over 0.74 s per pair.
  EXPECT_NEAR(r.rpe_rot_deg_stats.median, deg_per_min / 60.0 * 23 * kDt, 1e-6);
}

TEST(Drift, UpAxisSelectsTheYawPartOfTheRotationError) {
  // Camera (optical frame) poses of a walking body in a z-up world, as TUM's GT.
  const StereoCamera camera;
  Trajectory3d gt, est_up, est_tilt;
  const double rate = 3.0 * M_PI / 180.0 / 60.0;  // 3 deg/min
  for (int k = 0; k < 2000; ++k) {
    const double t = k * kDt, yaw = 0.3 + 0.01 * k;
    const TimedPose q{SecondsToNs(t),
                      WorldFromLeftCamera(0.04 * k, std::sin(0.02 * k), yaw, camera)};
    gt.poses.push_back(q);
    // The estimate rotates away about world z (heading drift) or world x (tilt drift).
    est_up.poses.push_back(
        {q.t_ns,
         Eigen::Isometry3d(Eigen::AngleAxisd(rate * t, Eigen::Vector3d::UnitZ())) * q.T_w_b});
    est_tilt.poses.push_back(
        {q.t_ns,
         Eigen::Isometry3d(Eigen::AngleAxisd(rate * t, Eigen::Vector3d::UnitX())) * q.T_w_b});
  }
  const DriftResult up = ComputeDrift(est_up, gt);
  const DriftResult tilt = ComputeDrift(est_tilt, gt);
  ASSERT_GT(up.heading_stats.count, 0);
  EXPECT_NEAR(up.heading_stats.median, 3.0, 1e-6);
  EXPECT_NEAR(tilt.heading_stats.max, 0.0, 1e-6);
  EXPECT_GT(tilt.rpe_rot_deg_stats.median, 0.01);  // the total rotation error sees it
  // Told that x is up, the tilt is heading drift.
  DriftOptions x_up;
  x_up.up_w = Eigen::Vector3d::UnitX();
  EXPECT_NEAR(ComputeDrift(est_tilt, gt, x_up).heading_stats.median, 3.0, 1e-6);
}

TEST(Drift, AssociationByNearestTimeWithinTheTolerance) {
  const Trajectory3d gt = Walk(600, 0.01);
  Trajectory3d late = gt;
  for (TimedPose& p : late.poses) p.t_ns += 20'000'000;  // 20 ms later
  try {
    ComputeDrift(late, gt);
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("0 of 600 estimate poses"), std::string::npos) << what;
    EXPECT_NE(what.find("within 0.010 s"), std::string::npos) << what;
  }
  DriftOptions loose;
  loose.max_time_diff_s = 0.03;
  EXPECT_EQ(ComputeDrift(late, gt, loose).n_associated, 600);
  // A 100 Hz GT and a 30 Hz estimate 3 ms off: every estimate pose finds its GT pose.
  Trajectory3d gt100;
  for (int k = 0; k < 2000; ++k) {
    gt100.poses.push_back({SecondsToNs(1000.0 + k * 0.01), Planar(0.0135 * k, 0, 0)});
  }
  Trajectory3d est30;
  for (int k = 0; k < 600; ++k) {
    const double t = k * kDt + 0.003;
    est30.poses.push_back({SecondsToNs(1000.0 + t), Planar(1.35 * t, 0, 0)});
  }
  const DriftResult r = ComputeDrift(est30, gt100);
  EXPECT_EQ(r.n_associated, 600);
  // The nearest GT pose is at most 5 ms off: 6.75 mm of motion at 1.35 m/s per pair end.
  EXPECT_LT(r.rpe_m_stats.max, 0.0136);
  DriftOptions bad;
  bad.delta_m = 0.0;
  EXPECT_THROW(ComputeDrift(est30, gt100, bad), DataError);
}

// ---- planar (recording) version -------------------------------------------------------

TEST(PlanarDrift, ResetsAndLostStretchesSplitSegments) {
  // GT at 50 Hz along a curved walk; the VO at 30 Hz in its own frame, noise-free apart
  // from a heading drift of 2 deg/min, with a lost stretch (keypoints 50) and a
  // re-initialisation at a new origin in the middle.
  Recording rec;
  // Positions integrated at 3 kHz (a whole number of steps per GT and VO frame).
  const double duration = 150.0;
  auto heading = [](double t) { return 0.4 + 0.08 * t + 0.3 * std::sin(0.05 * t); };
  std::vector<Eigen::Vector2d> table(static_cast<size_t>(duration * 3000) + 2);
  table[0] = Eigen::Vector2d::Zero();
  for (size_t i = 1; i < table.size(); ++i) {
    const double h = heading((i - 0.5) / 3000.0);
    table[i] = table[i - 1] + 1.3 / 3000.0 * Eigen::Vector2d(std::cos(h), std::sin(h));
  }
  auto pose_at = [&](double t, double* x, double* y, double* yaw) {
    const Eigen::Vector2d& p = table[static_cast<size_t>(std::lround(t * 3000.0))];
    *x = p.x();
    *y = p.y();
    *yaw = heading(t);
  };
  for (int k = 0; k <= static_cast<int>(duration * 50); ++k) {
    double x, y, yaw;
    pose_at(k * 0.02, &x, &y, &yaw);
    rec.gt.push_back({SecondsToNs(k * 0.02), "a", x, y, std::nullopt});
  }
  const double drift = 2.0 * M_PI / 180.0 / 60.0;
  double vx = 0, vy = 0, vyaw = 0, prev_x = 0, prev_y = 0, prev_yaw = 0;
  for (int k = 0; k <= static_cast<int>(duration * 30); ++k) {
    const double t = k * kDt;
    double x, y, yaw;
    pose_at(t, &x, &y, &yaw);
    if (k == 0 || k == 2250) {  // start, and a re-initialisation at 75 s
      vx = k == 0 ? 0.0 : 40.0;
      vy = k == 0 ? 0.0 : -25.0;
      vyaw = k == 0 ? 0.0 : 2.0;
    } else {
      const double c = std::cos(prev_yaw), s = std::sin(prev_yaw);
      const double dx = c * (x - prev_x) + s * (y - prev_y),
                   dy = -s * (x - prev_x) + c * (y - prev_y);
      const double cv = std::cos(vyaw), sv = std::sin(vyaw);
      vx += cv * dx - sv * dy;
      vy += sv * dx + cv * dy;
      vyaw += std::remainder(yaw - prev_yaw, 2 * M_PI) + drift * kDt;
    }
    prev_x = x, prev_y = y, prev_yaw = yaw;
    const int keypoints = t > 70.0 && t < 75.0 ? 50 : 500;  // lost before the re-init
    rec.vo.push_back(
        {SecondsToNs(t), "a", vx, vy, std::remainder(vyaw, 2 * M_PI), keypoints, std::nullopt});
  }
  const DriftResult r = ComputeRecordingDrift(rec);
  EXPECT_EQ(r.n_estimate, static_cast<int>(rec.vo.size()));
  EXPECT_LT(r.n_associated, r.n_estimate);  // the lost stretch (and the ends) left out
  ASSERT_GT(r.rpe_ratio.size(), 150u);
  // No pair spans the reset (it would be off by tens of metres).
  EXPECT_LT(r.rpe_ratio_stats.max, 0.01);
  // The heading drift: 2 deg/min in both segments (the GT heading is the path tangent).
  ASSERT_GT(r.heading_stats.count, 10);
  EXPECT_NEAR(r.heading_stats.median, 2.0, 0.1);
  // Two segments of ~70 s: windows only inside each.
  EXPECT_LT(r.duration_s, 146.0);
  PlanarDriftOptions bad;
  bad.drift.alignment = DriftAlignment::kSim3;
  EXPECT_THROW(ComputeRecordingDrift(rec, bad), DataError);
}

// ---- real estimators ---------------------------------------------------------------

TEST(RealDrift, EvoTrajectoriesAgainstTheirGroundTruth) {
  if (!SharedDataAvailable(kEvo)) GTEST_SKIP() << "no shared data at " << SharedDataPath(kEvo);
  const std::vector<RealDriftRow> rows = MeasureEvoDrift(SharedDataPath(kEvo));
  std::cout << FormatDriftTable(rows);
  ASSERT_EQ(rows.size(), EvoDriftCases().size());
  auto row = [&](const std::string& prefix) -> const RealDriftRow& {
    for (const RealDriftRow& r : rows) {
      if (r.drift_case.name.rfind(prefix, 0) == 0) return r;
    }
    ADD_FAILURE() << "no row " << prefix;
    return rows.front();
  };
  // Measured values (see the VO model's yaml): pinned loosely, as regression checks.
  const DriftResult& fr2 = row("fr2_desk ORB-SLAM2").result;
  EXPECT_NEAR(100.0 * fr2.rpe_ratio_stats.median, 0.94, 0.1);
  EXPECT_NEAR(fr2.heading_stats.median, 0.30, 0.05);
  EXPECT_EQ(row("fr2_desk ORB-SLAM2").rows_dropped, 1);
  const DriftResult& v102 = row("V1_02").result;
  EXPECT_NEAR(100.0 * v102.rpe_ratio_stats.median, 3.44, 0.2);
  EXPECT_NEAR(v102.heading_stats.median, 3.80, 0.3);
  EXPECT_EQ(row("V1_02").rows_dropped, 4);
  const RealDriftRow& mono = row("fr2_desk ORB-SLAM mono");
  EXPECT_EQ(mono.result.alignment, DriftAlignment::kSim3);
  EXPECT_GT(mono.result.scale, 1.5);
  EXPECT_LT(mono.result.scale, 3.0);
  const DriftResult& kitti = row("KITTI 00 ORB").result;
  EXPECT_NEAR(100.0 * kitti.rpe_ratio_stats.median, 1.52, 0.15);
  EXPECT_GT(kitti.rpe_ratio_stats.count, 2500);
  EXPECT_EQ(row("fr1_xyz").result.heading_stats.count, 0);  // 30 s: no 60 s window
  EXPECT_NE(FormatDriftTable(rows).find("sim3 s=2.2"), std::string::npos);
}

// The simulator's VO model (config/sim/vo_model.yaml) puts the planar drift of bright
// walking recordings inside the range of the real indoor estimators above: RPE per
// metre 0.94-3.44 %, heading drift 0.30-3.80 deg/min (medians of fr2_desk ORB-SLAM2 and
// V1_02).
TEST(RealDrift, SimulatedVoDriftIsInTheRealIndoorRange) {
  const sim::UwbModelParams uwb = sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  const sim::VoModelParams vo = sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml"));
  std::vector<DriftResult> results;
  for (const std::string env : {"office-1", "home"}) {
    const sim::Environment environment =
        sim::LoadEnvironment(SourcePath("config/environments/" + env + ".yaml"));
    for (uint64_t seed : {1, 2}) {
      sim::SimOptions options;
      options.seed = seed;
      options.laps = 3;
      results.push_back(ComputeRecordingDrift(sim::Simulate(environment, uwb, vo, options)));
    }
  }
  const DriftResult pooled = PoolDrift(results);
  std::cout << "simulated (favorable, walking): RPE per metre median "
            << 100.0 * pooled.rpe_ratio_stats.median << " % (" << pooled.rpe_ratio_stats.count
            << " pairs), heading drift median " << pooled.heading_stats.median << " deg/min ("
            << pooled.heading_stats.count << " windows)\n";
  ASSERT_GT(pooled.rpe_ratio_stats.count, 100);
  ASSERT_GT(pooled.heading_stats.count, 20);
  EXPECT_GE(100.0 * pooled.rpe_ratio_stats.median, 0.94);
  EXPECT_LE(100.0 * pooled.rpe_ratio_stats.median, 3.44);
  EXPECT_GE(pooled.heading_stats.median, 0.30);
  EXPECT_LE(pooled.heading_stats.median, 3.80);
}

// `rovar simulate --report` carries the VO drift rows, with real targets when the data
// is there.
TEST(RealDrift, SimReportHasVoDriftRows) {
  sim::SimReportOptions options;
  options.data_dir = SharedDataPath("");
  options.environments_dir = SourcePath("config/environments");
  options.seeds_per_case = 1;  // 4 environments x 2 conditions, ~67 m each
  const sim::SimReport report =
      sim::BuildSimReport(sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml")),
                          sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml")), options);
  int drift_rows = 0;
  for (const sim::SimReportRow& row : report.rows) {
    if (row.quantity.find("VO RPE per metre") == std::string::npos &&
        row.quantity.find("VO heading drift") == std::string::npos) {
      continue;
    }
    ++drift_rows;
    EXPECT_TRUE(std::isfinite(row.simulated)) << row.quantity;
    if (SharedDataAvailable(kEvo)) {
      EXPECT_TRUE(row.target.has_value()) << row.quantity;
    }
  }
  EXPECT_GE(drift_rows, 4);
  const std::string text = sim::FormatSimReport(report);
  EXPECT_NE(text.find("VO RPE per metre"), std::string::npos) << text;
}

}  // namespace
}  // namespace rovar::vo
