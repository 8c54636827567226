#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <set>
#include <string>
#include <tuple>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/io/importers.hpp"
#include "rovar/recording.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/trackers/tracker.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

TEST(TrackerRegistry, BuiltinsAreRegisteredOnce) {
  RegisterBuiltinTrackers();
  RegisterBuiltinTrackers();  // idempotent
  const auto names = TrackerRegistry::Instance().Names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "rf");
  EXPECT_EQ(std::count(names.begin(), names.end(), "vo"), 1);
  EXPECT_EQ(TrackerRegistry::Instance().Create("vo")->Name(), "vo");
  EXPECT_FALSE(TrackerRegistry::Instance().Description("vo").empty());
}

TEST(TrackerRegistry, UnknownNameListsTheKnownOnes) {
  RegisterBuiltinTrackers();
  try {
    TrackerRegistry::Instance().Create("nope");
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("vo"), std::string::npos);
  }
}

TEST(TrackerRegistry, UnknownSettingsAreRejected) {
  RegisterBuiltinTrackers();
  EXPECT_THROW(TrackerRegistry::Instance().Create("vo", {{"selector", "x"}}), DataError);
  EXPECT_THROW(TrackerRegistry::Instance().Create("rf", {{"bogus", "1"}}), DataError);
  EXPECT_THROW(TrackerRegistry::Instance().Create("rf", {{"selector", "/nonexistent.yml"}}),
               DataError);
  EXPECT_THROW(TrackerRegistry::Instance().Create("rf", {{"map", "config/environments/home.yaml"}}),
               DataError)
      << "the map serves the anchor selector";
  EXPECT_EQ(TrackerRegistry::Instance().Create("rf")->Name(), "rf");
  for (const char* bad : {"0", "-1", "nan", "11", "0.5s", ""}) {
    for (const char* tracker : {"rf", "ekf", "rovar-graph"}) {
      EXPECT_THROW(TrackerRegistry::Instance().Create(tracker, {{"epoch_span_s", bad}}), DataError)
          << tracker << " " << bad;
    }
  }
  EXPECT_THROW(TrackerRegistry::Instance().Create("vo", {{"epoch_span_s", "0.5"}}), DataError);
}

TEST(TrackerRegistry, TheEpochRateLetsRfAndEkfFixTheLibrsfRobot) {
  // libRSF ranges its 4 anchors one at a time, 7.8 ranges a second: an epoch of 0.1 s
  // (given explicitly) holds one range (no fix); the default, one round of the anchors at
  // the recording's epoch rate (0.51 s), and an explicit 0.6 s hold about four.
  const std::string relative = "TUC-ProAut+libRSF/datasets/Indoor_UWB";
  if (!testing::SharedDataAvailable(relative)) GTEST_SKIP() << relative << " absent";
  const Recording rec = io::ImportLibrsf(testing::SharedDataPath(relative), io::ImportOptions{});
  RegisterBuiltinTrackers();
  for (const char* tracker : {"rf", "ekf"}) {
    const Trajectories none =
        TrackerRegistry::Instance().Create(tracker, {{"epoch_span_s", "0.1"}})->Track(rec);
    EXPECT_EQ(eval::ComputeStats(eval::PooledAteErrors(none, rec)).count, 0) << tracker;
    for (const TrackerConfig& config : {TrackerConfig{}, TrackerConfig{{"epoch_span_s", "0.6"}}}) {
      const Trajectories fixed = TrackerRegistry::Instance().Create(tracker, config)->Track(rec);
      ASSERT_FALSE(fixed.empty()) << tracker;
      const eval::ErrorStats ate = eval::ComputeStats(eval::PooledAteErrors(fixed, rec));
      std::printf("%s on libRSF, %s epochs: %d points, median %.3f m, p90 %.3f m\n", tracker,
                  config.empty() ? "default" : "0.6 s", ate.count, ate.median, ate.p90);
      EXPECT_GT(ate.count, 30) << tracker;
      EXPECT_LT(ate.median, 0.3) << tracker;
    }
  }
}

// office-1's corridor walk (favorable) with its anchors replaced: 3 around the corridor,
// or 64 on an 8 x 8 grid over the whole floor (most behind walls) at heights from 0.3 m
// to the ceiling.
Recording OfficeWithAnchors(int n) {
  sim::Environment env =
      sim::LoadEnvironment(testing::SourcePath("config/environments/office-1.yaml"));
  env.nlos_moves.clear();
  env.anchors.clear();
  if (n == 3) {
    env.anchors = {
        {"T0", {8.0, 12.85, 2.5}}, {"T1", {22.0, 12.85, 2.4}}, {"T2", {15.0, 4.08, 2.3}}};
  } else {
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d p(0.5 + 29.0 * (k % 8) / 7.0, 0.5 + 12.0 * (k / 8 % 8) / 7.0,
                              0.3 + 2.45 * (k % 5) / 4.0);
      env.anchors.push_back({"G" + std::to_string(k), p});
    }
  }
  sim::SimOptions options;
  options.seed = 7;
  return sim::Simulate(
      env, sim::LoadUwbModelParams(testing::SourcePath("config/sim/uwb_model.yaml")),
      sim::LoadVoModelParams(testing::SourcePath("config/sim/vo_model.yaml")), options);
}

// Any anchor count from 3 to 64 through the simulator and every tracker that is not
// learned (the networks' fixed anchor slots are issue 16's).
TEST(TrackerRegistry, ThreeToSixtyFourAnchorsAreTracked) {
  RegisterBuiltinTrackers();
  for (int n : {3, 64}) {
    const Recording rec = OfficeWithAnchors(n);
    ASSERT_EQ(rec.anchors.size(), static_cast<size_t>(n));
    std::set<std::string> heard;
    for (const UwbRange& r : rec.uwb) heard.insert(r.anchor);
    for (const auto& [tracker, config] : {std::pair<std::string, TrackerConfig>{"rf", {}},
                                          {"ekf", {}},
                                          {"rovar-graph", {}},
                                          {"rovar-graph", {{"mode", "online"}}}}) {
      const Trajectories est = TrackerRegistry::Instance().Create(tracker, config)->Track(rec);
      const eval::ErrorStats ate = eval::ComputeStats(eval::PooledAteErrors(est, rec));
      std::printf("%d anchors (%zu heard), %s%s: %d points, median %.3f m, p90 %.3f m\n", n,
                  heard.size(), tracker.c_str(), config.empty() ? "" : " online", ate.count,
                  ate.median, ate.p90);
      EXPECT_GT(ate.count, 200) << n << " " << tracker;
      EXPECT_LT(ate.median, 0.25) << n << " " << tracker;
    }
  }
}

// Agent "a" walking (2 + 0.5 t, 3, 1): its GT and exact ranges to rec's anchors in turn
// (10 ms apart), `epochs` epochs at 10 Hz.
void AddStraightWalk(int epochs, Recording* rec) {
  for (int k = 0; k < epochs; ++k) {
    rec->gt.push_back({SecondsToNs(0.1 * k), "a", 2.0 + 0.05 * k, 3.0, 1.0});
    for (size_t j = 0; j < rec->anchors.size(); ++j) {
      const double t = 0.1 * k + 0.01 * static_cast<double>(j);
      UwbRange r;
      r.t_ns = SecondsToNs(t);
      r.agent = "a";
      r.anchor = rec->anchors[j].id;
      r.range_m = (Eigen::Vector3d(2.0 + 0.5 * t, 3.0, 1.0) - rec->anchors[j].p_w_anchor).norm();
      rec->uwb.push_back(r);
    }
  }
}

// nodes.vo_gap_s / vo_gap_intervals of config/tracker.yaml decide which odometry steps
// are resets: 1 Hz odometry is integrated under the defaults (5 intervals), every step
// is a reset with vo_gap_intervals 0.5 (a 0.5 s gap).
TEST(TrackerRegistry, TheVoGapSettingsReachTheGraphsInputs) {
  Recording rec;
  rec.meta.agents = {"a"};
  rec.meta.tag_height_m = 1.0;
  rec.meta.uwb_rate_hz = 10.0;
  rec.meta.vo_rate_hz = 1.0;
  for (const auto& [id, x, y] : {std::tuple{"A0", 0.0, 0.0}, std::tuple{"A1", 10.0, 0.0},
                                 std::tuple{"A2", 10.0, 10.0}, std::tuple{"A3", 0.0, 10.0}}) {
    rec.anchors.push_back({id, Eigen::Vector3d(x, y, 2.5)});
  }
  AddStraightWalk(200, &rec);
  for (int k = 0; k <= 20; ++k) {
    VoSample v;
    v.t_ns = SecondsToNs(static_cast<double>(k));
    v.agent = "a";
    v.x = 0.5 * k;
    v.keypoints = VoSample::kNotVisual;
    rec.vo.push_back(v);
  }
  const std::string shipped = testing::ReadFile(testing::SourcePath("config/tracker.yaml"));
  testing::TempDir dir;
  std::string gaps = shipped;
  gaps.replace(gaps.find("vo_gap_intervals: 5"), 19, "vo_gap_intervals: 0.5");
  testing::WriteFile(dir.File("gaps.yaml"), gaps);
  RegisterBuiltinTrackers();
  const auto vo_factors = [&](const TrackerConfig& config) {
    std::unique_ptr<Tracker> tracker = TrackerRegistry::Instance().Create("rovar-graph", config);
    tracker->Track(rec);
    const std::string line = tracker->ReportLines().at(0);
    const size_t at = line.find("vo_motion ");
    return at == std::string::npos ? 0 : std::stoi(line.substr(at + 10));
  };
  EXPECT_GT(vo_factors({}), 100);
  EXPECT_EQ(vo_factors({{"config", dir.File("gaps.yaml")}}), 0);
}

// The default config fuses the IMU in the batch (imu before constant_velocity): on the
// real ISAS walk (UWB + IMU, no camera) the batch with it beats the same config without.
TEST(TrackerRegistry, TheImuFactorImprovesTheIsasWalkBatch) {
  const std::string relative = "KIT-ISAS+SFUISE/dataset/csv";
  if (!testing::SharedDataAvailable(relative)) GTEST_SKIP() << relative << " absent";
  const Recording rec = io::ImportIsas(testing::SharedDataPath(relative), io::ImportOptions{});
  const std::string shipped = testing::ReadFile(testing::SourcePath("config/tracker.yaml"));
  const size_t imu = shipped.find("  imu: {");
  ASSERT_NE(imu, std::string::npos);
  std::string without = shipped;
  without.erase(imu, shipped.find('}', imu) + 2 - imu);
  testing::TempDir dir;
  testing::WriteFile(dir.File("no_imu.yaml"), without);
  RegisterBuiltinTrackers();
  const auto ate = [&](const TrackerConfig& config) {
    std::unique_ptr<Tracker> tracker = TrackerRegistry::Instance().Create("rovar-graph", config);
    const eval::ErrorStats stats =
        eval::ComputeStats(eval::PooledAteErrors(tracker->Track(rec), rec));
    const std::string line = tracker->ReportLines().at(0);
    std::printf("ISAS batch %s: median %.3f m, p90 %.3f m (%s)\n",
                config.empty() ? "default" : "without imu", stats.median, stats.p90, line.c_str());
    return std::pair(stats, line);
  };
  const auto [with, with_line] = ate({});
  const auto [plain, plain_line] = ate({{"config", dir.File("no_imu.yaml")}});
  EXPECT_NE(with_line.find(" imu "), std::string::npos) << with_line;
  EXPECT_EQ(plain_line.find(" imu "), std::string::npos) << plain_line;
  EXPECT_LT(with.median, 0.85 * plain.median);
  EXPECT_LT(with.p90, 0.85 * plain.p90);
}

// The batch fuses the IMU always; the window only where the tag height is known.
TEST(TrackerRegistry, TheWindowFusesTheImuWhereTheHeightIsKnown) {
  Recording rec;
  rec.meta.agents = {"a"};
  rec.meta.tag_height_m = 1.0;
  rec.meta.uwb_rate_hz = 10.0;
  for (const auto& [id, x, y, z] :
       {std::tuple{"A0", 0.0, 0.0, 2.5}, std::tuple{"A1", 10.0, 0.0, 0.3},
        std::tuple{"A2", 10.0, 10.0, 2.5}, std::tuple{"A3", 0.0, 10.0, 0.3}}) {
    rec.anchors.push_back({id, Eigen::Vector3d(x, y, z)});
  }
  AddStraightWalk(60, &rec);
  for (int k = 0; k <= 600; ++k) {  // 100 Hz, moving at a constant velocity
    ImuSample s;
    s.t_ns = SecondsToNs(0.01 * k);
    s.agent = "a";
    s.acc = Eigen::Vector3d(0.0, 0.0, 9.81);
    rec.imu.push_back(s);
  }
  RegisterBuiltinTrackers();
  const auto imu_factors = [&](const Recording& r, const char* mode) {
    std::unique_ptr<Tracker> tracker =
        TrackerRegistry::Instance().Create("rovar-graph", {{"mode", mode}});
    tracker->Track(r);
    const std::string line = tracker->ReportLines().at(0);
    const size_t at = line.find(" imu ");
    return at == std::string::npos ? 0 : std::stoi(line.substr(at + 5));
  };
  EXPECT_GT(imu_factors(rec, "batch"), 50);
  EXPECT_GT(imu_factors(rec, "online"), 50);
  Recording free_height = rec;
  free_height.meta.tag_height_m.reset();
  EXPECT_GT(imu_factors(free_height, "batch"), 50);
  EXPECT_EQ(imu_factors(free_height, "online"), 0);
  free_height.meta.tag_height_m = 1.0;
  free_height.meta.tag_height_sigma_m = 0.1;  // held by a prior: known
  EXPECT_GT(imu_factors(free_height, "online"), 50);

  // An IMU that disagrees with the ranges (+-5 m/s^2 swings, no bias can absorb them):
  // the batch drops it for the solution without it, and says so.
  Recording wrong = rec;
  for (ImuSample& s : wrong.imu) s.acc.x() = (s.t_ns / 1'000'000'000) % 2 == 0 ? 5.0 : -5.0;
  std::unique_ptr<Tracker> tracker = TrackerRegistry::Instance().Create("rovar-graph", {});
  const eval::ErrorStats ate =
      eval::ComputeStats(eval::PooledAteErrors(tracker->Track(wrong), rec));
  ASSERT_GT(ate.count, 50);
  const std::vector<std::string> lines = tracker->ReportLines();
  EXPECT_TRUE(std::any_of(lines.begin(), lines.end(), [](const std::string& line) {
    return line.find("batch: the IMU left out") != std::string::npos;
  })) << lines.at(0);
  EXPECT_LT(ate.median, 0.05);
}

TEST(TrackerRegistry, TrackAndReleaseGivesWhatTrackGives) {
  // The graph's own (it frees the recording before the batch problem) and the default
  // (a plain Track).
  RegisterBuiltinTrackers();
  const Recording sample = ReadRecording(testing::SourcePath("data/sample/home-practical-walk"));
  for (const char* tracker : {"rovar-graph", "rf"}) {
    const TrackerConfig config =
        std::string(tracker) == "rovar-graph" ? TrackerConfig{{"mode", "batch"}} : TrackerConfig{};
    const Trajectories kept = TrackerRegistry::Instance().Create(tracker, config)->Track(sample);
    Recording copy = sample;
    const Trajectories released =
        TrackerRegistry::Instance().Create(tracker, config)->TrackAndRelease(std::move(copy));
    ASSERT_EQ(released.size(), kept.size()) << tracker;
    for (const auto& [agent, trajectory] : kept) {
      const std::vector<TrajectoryPoint>& points = released.at(agent).points;
      ASSERT_EQ(points.size(), trajectory.points.size()) << tracker;
      ASSERT_FALSE(points.empty()) << tracker;
      for (size_t i = 0; i < points.size(); ++i) {
        EXPECT_EQ(points[i].p_w_b, trajectory.points[i].p_w_b) << tracker << " " << i;
      }
    }
  }
}

}  // namespace
}  // namespace rovar
