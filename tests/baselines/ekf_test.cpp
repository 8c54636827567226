#include "rovar/baselines/ekf.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>

#include "rovar/baselines/ekf_tuning.hpp"
#include "rovar/baselines/rf_only.hpp"
#include "rovar/baselines/vo_only.hpp"
#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/vo/vo_deltas.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

using baselines::Ekf;
using baselines::EkfOptions;
using baselines::EkfReport;
using baselines::EkfUpdate;

// A straight walk at (1.2, 0.5) m/s from (2, 2), heading along the motion, tag at 1.2 m,
// for 8 s. Five anchors ranged in turn (one every 1 / 75 s: epochs at 15 Hz) with exact
// ranges; VO at 30 Hz, exact, in a VO frame rotated by 0.7 rad and shifted by (-3, 1);
// GT at 50 Hz.
const Eigen::Vector2d kV(1.2, 0.5);
const double kHeading = std::atan2(0.5, 1.2);
Eigen::Vector2d Truth(double t_s) { return Eigen::Vector2d(2, 2) + kV * t_s; }

struct WalkSpec {
  bool vo = true;
  // The VO is lost (M = 50) over [lost_from, lost_to) and re-initialises in a new frame
  // (rotated 2 rad, 40 m away) from reset_at on; lost_from < 0: never.
  double lost_from = -1.0, lost_to = -1.0, reset_at = -1.0;
  // Ranges to A2 with this extra (NLoS) bias over [nlos_from, nlos_to).
  double nlos_bias_m = 0.0, nlos_from = 0.0, nlos_to = 0.0;
};

Recording Walk(const WalkSpec& spec = {}) {
  Recording rec;
  rec.anchors = {{"A0", {0, 0, 2.5}},
                 {"A1", {14, 0, 2.5}},
                 {"A2", {14, 8, 2.5}},
                 {"A3", {0, 8, 2.5}},
                 {"A4", {7, -0.5, 2.4}}};
  rec.meta.tag_height_m = 1.2;
  rec.meta.agents = {"a0"};
  const double duration_s = 8.0;
  for (int e = 0; e < 15 * duration_s; ++e) {
    for (size_t j = 0; j < rec.anchors.size(); ++j) {
      const int64_t t_ns = SecondsToNs(e / 15.0 + j / 75.0);
      const double t = NsToSeconds(t_ns);
      const Eigen::Vector3d p(Truth(t).x(), Truth(t).y(), 1.2);
      UwbRange r;
      r.t_ns = t_ns;
      r.agent = "a0";
      r.anchor = rec.anchors[j].id;
      r.range_m = (p - rec.anchors[j].p_w_anchor).norm();
      if (r.anchor == "A2" && t >= spec.nlos_from && t < spec.nlos_to)
        r.range_m += spec.nlos_bias_m;
      rec.uwb.push_back(r);
    }
  }
  for (int i = 0; spec.vo && i <= 30 * duration_s; ++i) {
    const double t = i / 30.0;
    const bool reset = spec.reset_at >= 0.0 && t >= spec.reset_at;
    const double phi = reset ? 2.7 : 0.7;
    const Eigen::Vector2d origin = reset ? Eigen::Vector2d(40, -25) : Eigen::Vector2d(-3, 1);
    const Eigen::Vector2d p = Eigen::Rotation2Dd(phi) * Truth(t) + origin;
    const bool lost = t >= spec.lost_from && t < spec.lost_to;
    rec.vo.push_back({SecondsToNs(t), "a0", p.x(), p.y(), vo::WrapAngle(kHeading + phi),
                      lost ? 50 : 500, std::nullopt});
  }
  for (int i = 0; i <= 50 * duration_s; ++i) {
    const double t = i / 50.0;
    rec.gt.push_back({SecondsToNs(t), "a0", Truth(t).x(), Truth(t).y(), std::nullopt});
  }
  return rec;
}

double WorstErrorAfter(const Trajectory& trajectory, double t0_s) {
  double worst = 0.0;
  for (const TrajectoryPoint& p : trajectory.points) {
    const double t = NsToSeconds(p.t_ns);
    if (t >= t0_s) worst = std::max(worst, (p.p_w_b.head<2>() - Truth(t)).norm());
  }
  return worst;
}

TEST(Ekf, StraightWalkConvergesToTheTruth) {
  const Recording rec = Walk();
  EkfReport report;
  const Trajectories est = Ekf(rec, {}, &report);
  ASSERT_EQ(est.count("a0"), 1u);
  const Trajectory& t = est.at("a0");
  // A point per epoch from the first fix on, with a covariance, at the tag height.
  EXPECT_EQ(report.epochs, 120);
  EXPECT_EQ(static_cast<int>(t.points.size()), 120);
  for (const TrajectoryPoint& p : t.points) {
    EXPECT_NEAR(p.p_w_b.z(), 1.2, 1e-12);
    ASSERT_TRUE(p.cov_xy);
    EXPECT_GT(p.cov_xy->determinant(), 0.0);
  }
  EXPECT_EQ(report.yaw_initialised, 1);
  EXPECT_EQ(report.restarts, 0);
  EXPECT_GT(report.vo_predictions, 100);
  EXPECT_EQ(report.ranges_gated, 0);
  // The first fixes lag (no motion propagation yet); the filter converges.
  EXPECT_LT(WorstErrorAfter(t, 3.0), 0.02);
  EXPECT_LT(WorstErrorAfter(t, 6.0), 0.01);
  EXPECT_NEAR(vo::WrapAngle(t.points.back().Yaw() - kHeading), 0.0, 0.01);
  // The covariance shrinks as it converges.
  EXPECT_LT(t.points.back().cov_xy->trace(), t.points.front().cov_xy->trace());
}

TEST(Ekf, FixModeConvergesToo) {
  const Recording rec = Walk();
  EkfOptions options;
  options.update = EkfUpdate::kFix;
  EkfReport report;
  const Trajectory t = Ekf(rec, options, &report).at("a0");
  EXPECT_EQ(static_cast<int>(t.points.size()), 120);
  EXPECT_GT(report.fixes_used, 100);
  EXPECT_EQ(report.ranges_used, 0);
  EXPECT_LT(WorstErrorAfter(t, 3.0), 0.02);
  EXPECT_NEAR(vo::WrapAngle(t.points.back().Yaw() - kHeading), 0.0, 0.01);
}

TEST(Ekf, VoResetIsBridgedWithoutAJump) {
  WalkSpec spec;
  spec.lost_from = 4.0;
  spec.lost_to = 4.6;
  spec.reset_at = 4.3;  // a new VO origin 47 m away, rotated by 2 rad
  const Recording rec = Walk(spec);
  EkfReport report;
  const Trajectory t = Ekf(rec, {}, &report).at("a0");
  EXPECT_GT(report.cv_predictions, 5);
  EXPECT_GT(report.vo_predictions, 80);
  EXPECT_EQ(report.restarts, 0);
  // No jump: every step follows the true motion, and the error stays small throughout.
  for (size_t i = 1; i < t.points.size(); ++i) {
    const double t0 = NsToSeconds(t.points[i - 1].t_ns), t1 = NsToSeconds(t.points[i].t_ns);
    if (t0 < 3.0) continue;
    const Eigen::Vector2d step = t.points[i].p_w_b.head<2>() - t.points[i - 1].p_w_b.head<2>();
    EXPECT_LT((step - (Truth(t1) - Truth(t0))).norm(), 0.01) << "at t = " << t1;
  }
  EXPECT_LT(WorstErrorAfter(t, 3.0), 0.02);
  EXPECT_NEAR(vo::WrapAngle(t.points.back().Yaw() - kHeading), 0.0, 0.01);
}

// Without vo.csv the filter predicts with the constant-speed model on its speed state
// (the walk is at constant velocity, so the model is exact) and initialises the yaw from
// the fixes' direction of motion.
TEST(Ekf, WithoutVoTheConstantSpeedModelPredicts) {
  WalkSpec spec;
  spec.vo = false;
  const Recording rec = Walk(spec);
  EkfReport report;
  const Trajectory t = Ekf(rec, {}, &report).at("a0");
  EXPECT_EQ(report.agents_without_vo, 1);
  EXPECT_EQ(report.vo_predictions, 0);
  EXPECT_GT(report.cv_predictions, 100);
  EXPECT_EQ(report.yaw_initialised, 1);
  EXPECT_EQ(static_cast<int>(t.points.size()), 120);
  EXPECT_LT(WorstErrorAfter(t, 4.0), 0.03);
  EXPECT_NEAR(vo::WrapAngle(t.points.back().Yaw() - kHeading), 0.0, 0.02);
}

// A walker without VO going round a 3 m circle at 1 m/s for 30 s, ranges with 5 cm of
// noise, the shipped (simulator-tuned, with VO) settings: the constant-speed model's
// heading noise is the agent's own acceleration, estimated from its fixes, and the filter
// follows the turn: median 0.029 m, 1 range gated (with the settings' noise it held its
// heading and fell behind: 2.25 m, 1,176 of 2,245 gated).
TEST(Ekf, WithoutVoTheNoiseFollowsTheAgentsOwnAcceleration) {
  Recording rec = Walk();
  rec.uwb.clear();
  rec.vo.clear();
  rec.gt.clear();
  const auto circle = [](double t) {
    return Eigen::Vector2d(7.0 + 3.0 * std::cos(t / 3.0), 4.0 + 3.0 * std::sin(t / 3.0));
  };
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int e = 0; e < 15 * 30; ++e) {
    for (size_t j = 0; j < rec.anchors.size(); ++j) {
      const int64_t t_ns = SecondsToNs(e / 15.0 + j / 75.0);
      const Eigen::Vector2d p = circle(NsToSeconds(t_ns));
      UwbRange r;
      r.t_ns = t_ns;
      r.agent = "a0";
      r.anchor = rec.anchors[j].id;
      r.range_m =
          (Eigen::Vector3d(p.x(), p.y(), 1.2) - rec.anchors[j].p_w_anchor).norm() + noise(rng);
      rec.uwb.push_back(r);
    }
  }
  for (int i = 0; i <= 50 * 30; ++i) {
    const Eigen::Vector2d p = circle(i / 50.0);
    rec.gt.push_back({SecondsToNs(i / 50.0), "a0", p.x(), p.y(), std::nullopt});
  }
  EkfReport report;
  const Trajectories est =
      Ekf(rec, baselines::LoadEkfOptions(testing::SourcePath("config/trackers/ekf.yaml")), &report);
  const eval::ErrorStats ate = eval::ComputeStats(eval::PooledAteErrors(est, rec));
  ASSERT_EQ(report.acceleration_mps2.count("a0"), 1u);
  std::printf(
      "circle without VO: acceleration %.2f m/s^2 per sqrt(Hz), median %.3f m, p90 %.3f m, "
      "%d of %d ranges gated\n",
      report.acceleration_mps2.at("a0"), ate.median, ate.p90, report.ranges_gated,
      report.ranges_gated + report.ranges_used);
  EXPECT_LT(ate.median, 0.1);
  EXPECT_LT(ate.p90, 0.2);
}

TEST(Ekf, MissingUwbIsAClearError) {
  Recording rec = Walk();
  rec.uwb.clear();
  try {
    Ekf(rec);
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("uwb.csv"), std::string::npos) << e.what();
  }
  EkfOptions bad;
  bad.range_sigma_m = -1.0;
  EXPECT_THROW(Ekf(Walk(), bad), DataError);
}

TEST(Ekf, NlosOutlierRangesAreGated) {
  WalkSpec spec;
  spec.nlos_bias_m = 2.0;
  spec.nlos_from = 3.5;
  spec.nlos_to = 5.5;  // 30 epochs
  const Recording rec = Walk(spec);
  EkfReport report;
  const Trajectory gated = Ekf(rec, {}, &report).at("a0");
  EXPECT_GE(report.ranges_gated, 28);
  EXPECT_LE(report.ranges_gated, 32);
  EXPECT_LT(WorstErrorAfter(gated, 3.0), 0.02);
  // Without the gate the outliers pull the estimate off.
  EkfOptions open;
  open.range_gate_chi2 = 1e12;
  const Trajectory ungated = Ekf(rec, open).at("a0");
  EXPECT_GT(WorstErrorAfter(ungated, 3.0), 0.1);
  // The fix mode gates the biased fixes as a whole (2 s of them: fewer epochs than
  // max_rejected_epochs, so the filter bridges them on the VO).
  EkfOptions fix;
  fix.update = EkfUpdate::kFix;
  EkfReport fix_report;
  const Trajectory fixed = Ekf(rec, fix, &fix_report).at("a0");
  EXPECT_GE(fix_report.fixes_gated, 25);
  EXPECT_LT(WorstErrorAfter(fixed, 3.0), 0.03);
}

// Every range reads 0.3 m long (a device's delay) with noise of 0.2 m: with
// range_noise_window the filter's innovations give the bias and the sigma back, and it
// tracks closer than with the configured noise (0.15 m, no bias) kept fixed.
TEST(Ekf, TheRangeNoiseIsEstimatedFromTheInnovations) {
  Recording rec = Walk();
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.2);
  for (UwbRange& r : rec.uwb) r.range_m += 0.3 + noise(rng);
  const auto mean_error_after = [](const Trajectory& trajectory, double t0_s) {
    double sum = 0.0;
    int n = 0;
    for (const TrajectoryPoint& p : trajectory.points) {
      const double t = NsToSeconds(p.t_ns);
      if (t < t0_s) continue;
      sum += (p.p_w_b.head<2>() - Truth(t)).norm();
      ++n;
    }
    return sum / std::max(n, 1);
  };
  EkfReport fixed_report, adaptive_report;
  const double fixed = mean_error_after(Ekf(rec, {}, &fixed_report).at("a0"), 4.0);
  EkfOptions adaptive;
  adaptive.range_noise_window = 200;
  const double estimated = mean_error_after(Ekf(rec, adaptive, &adaptive_report).at("a0"), 4.0);
  ASSERT_EQ(adaptive_report.range_noise.count("a0"), 1u);
  const auto [bias, sigma] = adaptive_report.range_noise.at("a0");
  std::printf(
      "ranges 0.3 m long, noise 0.2: mean error after 4 s fixed %.3f m (%d gated), "
      "estimated %.3f (bias %.3f, sigma %.3f, %d gated)\n",
      fixed, fixed_report.ranges_gated, estimated, bias, sigma, adaptive_report.ranges_gated);
  EXPECT_TRUE(fixed_report.range_noise.empty());
  EXPECT_NEAR(bias, 0.3, 0.06);
  EXPECT_NEAR(sigma, 0.2, 0.06);
  EXPECT_LT(estimated, 0.7 * fixed);
  EkfOptions negative;
  negative.range_noise_window = -1;
  EXPECT_THROW(Ekf(rec, negative), DataError);
}

TEST(EkfOptions, YamlRoundTrip) {
  testing::TempDir tmp;
  EkfOptions options;
  options.update = EkfUpdate::kFix;
  options.position_sigma = 0.123456789;
  options.yaw_sigma = 1e-3;
  options.range_sigma_m = 0.3;
  options.max_rejected_epochs = 7;
  baselines::SaveEkfOptions(options, tmp.File("a.yaml"), "a comment\nover two lines");
  const EkfOptions loaded = baselines::LoadEkfOptions(tmp.File("a.yaml"));
  EXPECT_TRUE(loaded.SameSettings(options));
  EXPECT_FALSE(loaded.SameSettings(EkfOptions{}));
  baselines::SaveEkfOptions(loaded, tmp.File("b.yaml"), "a comment\nover two lines");
  EXPECT_EQ(testing::ReadFile(tmp.File("a.yaml")), testing::ReadFile(tmp.File("b.yaml")));
  EXPECT_TRUE(baselines::LoadEkfOptions(tmp.File("b.yaml")).SameSettings(options));
}

TEST(EkfOptions, ShippedConfigLoads) {
  const EkfOptions shipped =
      baselines::LoadEkfOptions(testing::SourcePath("config/trackers/ekf.yaml"));
  std::string error;
  EXPECT_TRUE(shipped.IsValid(&error)) << error;
}

// The error of loading `text`, which must fail.
DataError LoadError(const std::string& text) {
  testing::TempDir tmp;
  testing::WriteFile(tmp.File("e.yaml"), text);
  try {
    baselines::LoadEkfOptions(tmp.File("e.yaml"));
  } catch (const DataError& e) {
    EXPECT_NE(e.file().find("e.yaml"), std::string::npos) << e.what();
    return e;
  }
  ADD_FAILURE() << "loaded:\n" << text;
  return DataError("none");
}

TEST(EkfOptions, StrictErrors) {
  testing::TempDir tmp;
  baselines::SaveEkfOptions(EkfOptions{}, tmp.File("good.yaml"));
  const std::string good = testing::ReadFile(tmp.File("good.yaml"));
  // Unknown key, with its line.
  DataError e = LoadError(good + "bogus: 1\n");
  EXPECT_EQ(e.field(), "bogus");
  EXPECT_GT(e.line(), 3);
  EXPECT_NE(e.message().find("unknown key"), std::string::npos);
  // Missing keys.
  auto without = [&good](const std::string& key) {
    const size_t at = good.find("\n" + key + ":");
    EXPECT_NE(at, std::string::npos) << key;
    const size_t end = good.find('\n', at + 1);
    return good.substr(0, at) + good.substr(end);
  };
  e = LoadError(without("yaw_sigma"));
  EXPECT_EQ(e.field(), "yaw_sigma");
  EXPECT_NE(e.message().find("missing"), std::string::npos);
  e = LoadError(without("update"));
  EXPECT_EQ(e.field(), "update");
  // Ill-typed values, with their lines.
  std::string text = good;
  text.replace(text.find("yaw_sigma: "), 11, "yaw_sigma: [1, 2]  # ");
  e = LoadError(text);
  EXPECT_EQ(e.field(), "yaw_sigma");
  EXPECT_GT(e.line(), 0);
  text = good;
  text.replace(text.find("max_rejected_epochs: "), 21, "max_rejected_epochs: 1.5  # ");
  EXPECT_EQ(LoadError(text).field(), "max_rejected_epochs");
  text = good;
  text.replace(text.find("update: ranges"), 14, "update: both");
  e = LoadError(text);
  EXPECT_EQ(e.field(), "update");
  EXPECT_NE(e.message().find("ranges, fix"), std::string::npos) << e.what();
  // Duplicate key, invalid value, not a map.
  EXPECT_NE(LoadError(good + "yaw_sigma: 1\n").message().find("duplicate"), std::string::npos);
  text = good;
  text.replace(text.find("range_sigma_m: "), 15, "range_sigma_m: -2  # ");
  EXPECT_NE(LoadError(text).message().find("range_sigma_m"), std::string::npos);
  LoadError("- a\n- b\n");
}

struct SimulatedCase {
  Recording recording;
  EkfOptions tuned;
};

const SimulatedCase& Office1() {
  static const SimulatedCase office = [] {
    const sim::Environment environment =
        sim::LoadEnvironment(testing::SourcePath("config/environments/office-1.yaml"));
    sim::SimOptions options;
    options.conditions = "practical";
    options.seed = 7;
    options.laps = 1;
    SimulatedCase c;
    c.recording = sim::Simulate(
        environment, sim::LoadUwbModelParams(testing::SourcePath("config/sim/uwb_model.yaml")),
        sim::LoadVoModelParams(testing::SourcePath("config/sim/vo_model.yaml")), options);
    c.tuned = baselines::LoadEkfOptions(testing::SourcePath("config/trackers/ekf.yaml"));
    return c;
  }();
  return office;
}

double MedianAte(const Trajectories& est, const Recording& rec) {
  return eval::ComputeStats(eval::PooledAteErrors(est, rec)).median;
}

TEST(Ekf, BeatsRfAndVoOnASimulatedOffice) {
  const SimulatedCase& office = Office1();
  const double ekf = MedianAte(Ekf(office.recording, office.tuned), office.recording);
  EkfOptions fix = office.tuned;
  fix.update = EkfUpdate::kFix;
  const double ekf_fix = MedianAte(Ekf(office.recording, fix), office.recording);
  const double rf = MedianAte(baselines::RfOnly(office.recording), office.recording);
  const double vo = MedianAte(baselines::VoOnly(office.recording), office.recording);
  std::cout << "office-1 practical, seed 7, 1 lap: median ATE ekf " << ekf << " m (fix mode "
            << ekf_fix << " m), rf " << rf << " m, vo " << vo << " m\n";
  EXPECT_LT(ekf, rf);
  EXPECT_LT(ekf, vo);
  EXPECT_LT(ekf_fix, rf);
}

TEST(EkfTuning, QuickSearchLowersOrKeepsTheObjective) {
  const SimulatedCase& office = Office1();
  baselines::EkfTuningOptions options;
  options.rounds = 1;
  options.steps = 1;
  // Start from deliberately poor noise so that the search has something to find.
  options.base.position_sigma = 1.0;
  options.base.range_sigma_m = 1.0;
  std::vector<std::string> lines;
  const baselines::EkfTuningResult result = baselines::TuneEkf(
      {office.recording}, options, [&lines](const std::string& line) { lines.push_back(line); });
  EXPECT_LE(result.objective_after, result.objective_before);
  EXPECT_LT(result.objective_after, result.objective_before) << "poor start not improved";
  ASSERT_EQ(result.rows.size(), 4u);
  EXPECT_EQ(result.rows[3].parameter, "range_sigma_m");
  EXPECT_EQ(result.evaluations, 2 + 4 * 2);
  EXPECT_EQ(lines.size(), 5u);
  EXPECT_NEAR(baselines::EkfObjective({office.recording}, result.best), result.objective_after,
              1e-12);
  const std::string table = baselines::FormatEkfTuning(result, {"office-1"});
  EXPECT_NE(table.find("position_sigma"), std::string::npos) << table;
  EXPECT_NE(table.find("office-1"), std::string::npos) << table;
  EXPECT_THROW(baselines::TuneEkf({}, options), DataError);
}

}  // namespace
}  // namespace rovar
