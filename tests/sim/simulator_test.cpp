#include "rovar/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/recording.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/uwb_model.hpp"
#include "rovar/sim/vo_model.hpp"
#include "rovar/sim/wall_map.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::sim {
namespace {

using rovar::testing::ReadFile;
using rovar::testing::SourcePath;
using rovar::testing::TempDir;

Environment Load(const std::string& name) {
  return LoadEnvironment(SourcePath("config/environments/" + name + ".yaml"));
}

// Channel parameters for these tests, independent of the calibrated config: a few cm of
// LoS noise, clearly positive NLoS bias, power that reaches across every environment.
UwbModelParams TestUwbParams() {
  UwbModelParams p;
  p.los_bias_m = 0.02;
  p.los_sigma_m = 0.05;
  p.nlos_bias_per_wall_m = 0.3;
  p.nlos_bias_log_sigma = 0.5;
  p.nlos_sigma_per_wall_m = 0.15;
  p.p0_dbm = -60.0;
  p.path_loss_exponent = 2.0;
  p.sensitivity_dbm = -103.0;
  for (const char* m : {"drywall", "glass", "wood", "brick", "concrete", "metal"}) {
    p.materials[m] = MaterialParams{};
  }
  p.materials["concrete"].attenuation_db = 10.0;
  p.materials["metal"].attenuation_db = 20.0;
  return p;
}

template <typename T>
std::map<std::string, std::vector<T>> ByAgent(const std::vector<T>& rows) {
  std::map<std::string, std::vector<T>> out;
  for (const T& r : rows) out[r.agent].push_back(r);
  return out;
}

void ExpectSameRecording(const Recording& a, const Recording& b) {
  ASSERT_EQ(a.anchors.size(), b.anchors.size());
  for (size_t i = 0; i < a.anchors.size(); ++i) {
    EXPECT_EQ(a.anchors[i].id, b.anchors[i].id);
    EXPECT_EQ(a.anchors[i].p_w_anchor, b.anchors[i].p_w_anchor);
  }
  ASSERT_EQ(a.uwb.size(), b.uwb.size());
  for (size_t i = 0; i < a.uwb.size(); ++i) {
    const UwbRange &x = a.uwb[i], &y = b.uwb[i];
    ASSERT_EQ(x.t_ns, y.t_ns);
    ASSERT_EQ(x.agent, y.agent);
    ASSERT_EQ(x.anchor, y.anchor);
    ASSERT_EQ(x.range_m, y.range_m);
    ASSERT_EQ(x.cir_power, y.cir_power);
    ASSERT_EQ(x.preamble_count, y.preamble_count);
    ASSERT_EQ(x.rx_power_dbm, y.rx_power_dbm);
    ASSERT_EQ(x.fp_power_dbm, y.fp_power_dbm);
    ASSERT_EQ(x.rx_power_derived, y.rx_power_derived);
  }
  ASSERT_EQ(a.uwb_truth.size(), b.uwb_truth.size());
  for (size_t i = 0; i < a.uwb_truth.size(); ++i) {
    ASSERT_EQ(a.uwb_truth[i].t_ns, b.uwb_truth[i].t_ns);
    ASSERT_EQ(a.uwb_truth[i].nlos, b.uwb_truth[i].nlos);
    ASSERT_EQ(a.uwb_truth[i].walls_crossed, b.uwb_truth[i].walls_crossed);
    ASSERT_EQ(a.uwb_truth[i].true_range_m, b.uwb_truth[i].true_range_m);
  }
  ASSERT_EQ(a.vo.size(), b.vo.size());
  for (size_t i = 0; i < a.vo.size(); ++i) {
    ASSERT_EQ(a.vo[i].t_ns, b.vo[i].t_ns);
    ASSERT_EQ(a.vo[i].agent, b.vo[i].agent);
    ASSERT_EQ(a.vo[i].x, b.vo[i].x);
    ASSERT_EQ(a.vo[i].y, b.vo[i].y);
    ASSERT_EQ(a.vo[i].yaw, b.vo[i].yaw);
    ASSERT_EQ(a.vo[i].keypoints, b.vo[i].keypoints);
  }
  ASSERT_EQ(a.gt.size(), b.gt.size());
  for (size_t i = 0; i < a.gt.size(); ++i) {
    ASSERT_EQ(a.gt[i].t_ns, b.gt[i].t_ns);
    ASSERT_EQ(a.gt[i].agent, b.gt[i].agent);
    ASSERT_EQ(a.gt[i].x, b.gt[i].x);
    ASSERT_EQ(a.gt[i].y, b.gt[i].y);
    ASSERT_EQ(a.gt[i].z, b.gt[i].z);
  }
  ASSERT_EQ(a.imu.size(), b.imu.size());
  for (size_t i = 0; i < a.imu.size(); ++i) {
    ASSERT_EQ(a.imu[i].t_ns, b.imu[i].t_ns);
    ASSERT_EQ(a.imu[i].agent, b.imu[i].agent);
    ASSERT_EQ(a.imu[i].acc, b.imu[i].acc);
    ASSERT_EQ(a.imu[i].gyro, b.imu[i].gyro);
  }
  ASSERT_EQ(a.inter_agent.size(), b.inter_agent.size());
  for (size_t i = 0; i < a.inter_agent.size(); ++i) {
    ASSERT_EQ(a.inter_agent[i].t_ns, b.inter_agent[i].t_ns);
    ASSERT_EQ(a.inter_agent[i].peer, b.inter_agent[i].peer);
    ASSERT_EQ(a.inter_agent[i].range_m, b.inter_agent[i].range_m);
  }
  EXPECT_TRUE(a.meta == b.meta);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double NlosShare(const Recording& rec) {
  int nlos = 0;
  for (const UwbRangeTruth& t : rec.uwb_truth) nlos += t.nlos ? 1 : 0;
  return rec.uwb_truth.empty() ? 0.0 : static_cast<double>(nlos) / rec.uwb_truth.size();
}

// GT position of `agent` at t (linear interpolation).
Eigen::Vector2d GtAt(const std::vector<GtSample>& gt, int64_t t) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t,
                             [](const GtSample& g, int64_t v) { return g.t_ns < v; });
  if (it == gt.begin()) return {it->x, it->y};
  if (it == gt.end()) return {gt.back().x, gt.back().y};
  const GtSample& b = *it;
  const GtSample& a = *(it - 1);
  const double f = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)};
}

TEST(SimOptionsTest, IsValid) {
  std::string error;
  EXPECT_TRUE(SimOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(error.empty());
  auto invalid = [](void (*mutate)(SimOptions&), const std::string& key) {
    SimOptions o;
    mutate(o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << key;
    EXPECT_NE(why.find(key), std::string::npos) << why;
  };
  invalid([](SimOptions& o) { o.conditions = "sunny"; }, "conditions");
  invalid([](SimOptions& o) { o.motion = "crawl"; }, "motion");
  invalid([](SimOptions& o) { o.agents = 0; }, "agents");
  invalid([](SimOptions& o) { o.agents = 4; }, "agents");
  invalid([](SimOptions& o) { o.laps = 0; }, "laps");
  invalid([](SimOptions& o) { o.uwb_rate_hz = 0.0; }, "uwb_rate_hz");
  invalid([](SimOptions& o) { o.vo_rate_hz = -30.0; }, "vo_rate_hz");
  invalid([](SimOptions& o) { o.gt_rate_hz = std::nan(""); }, "gt_rate_hz");
  invalid([](SimOptions& o) { o.agent_start_spacing_s = -1.0; }, "agent_start_spacing_s");
  invalid([](SimOptions& o) { o.range_error_time_constant_s = -1.0; },
          "range_error_time_constant_s");
}

TEST(SimulatorTest, RejectsBadInput) {
  const Environment env = Load("home");
  SimOptions options;
  options.agents = 5;
  EXPECT_THROW(Simulate(env, TestUwbParams(), VoModelParams{}, options), DataError);
  options = SimOptions{};
  options.path = "garden";
  try {
    Simulate(env, TestUwbParams(), VoModelParams{}, options);
    ADD_FAILURE() << "no error for an unknown path";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("garden"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hallway"), std::string::npos) << e.what();
  }
  UwbModelParams no_brick = TestUwbParams();
  no_brick.materials.erase("brick");
  try {
    Simulate(env, no_brick, VoModelParams{}, SimOptions{});
    ADD_FAILURE() << "no error for a material the channel model lacks";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("brick"), std::string::npos) << e.what();
  }
}

// One practical 3-agent recording in the home, checked stream by stream.
class HomePracticalTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    env_ = new Environment(Load("home"));
    options_ = new SimOptions();
    options_->conditions = "practical";
    options_->agents = 3;
    options_->seed = 42;
    options_->inter_agent_ranges = true;
    rec_ = new Recording(Simulate(*env_, TestUwbParams(), VoModelParams{}, *options_));
  }
  static void TearDownTestSuite() {
    delete rec_;
    delete options_;
    delete env_;
  }
  static Environment* env_;
  static SimOptions* options_;
  static Recording* rec_;
};
Environment* HomePracticalTest::env_ = nullptr;
SimOptions* HomePracticalTest::options_ = nullptr;
Recording* HomePracticalTest::rec_ = nullptr;

TEST_F(HomePracticalTest, MetaAndAnchors) {
  const RecordingMeta& m = rec_->meta;
  EXPECT_EQ(m.source, "simulator");
  EXPECT_EQ(m.environment, "home");
  EXPECT_EQ(m.environment_set, "unseen");
  EXPECT_EQ(m.conditions, "practical");
  EXPECT_EQ(m.motion, "walk");
  ASSERT_TRUE(m.seed.has_value());
  EXPECT_EQ(*m.seed, 42u);
  EXPECT_DOUBLE_EQ(m.uwb_rate_hz, 15.0);
  EXPECT_DOUBLE_EQ(m.vo_rate_hz, 30.0);
  EXPECT_DOUBLE_EQ(m.gt_rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(m.prf_mhz, 64.0);
  ASSERT_TRUE(m.tag_height_m.has_value());
  EXPECT_DOUBLE_EQ(*m.tag_height_m, 1.2);
  EXPECT_EQ(m.agents, (std::vector<std::string>{"a0", "a1", "a2"}));
  EXPECT_EQ(m.nlos_anchors, (std::vector<std::string>{"H3", "H4"}));
  ASSERT_EQ(m.lighting_zones.size(), 1u);
  EXPECT_EQ(m.lighting_zones[0].name, "living_curtains");
  EXPECT_DOUBLE_EQ(m.lighting_zones[0].lighting, 0.12);

  const std::vector<Anchor> expected = env_->AnchorsFor("practical");
  ASSERT_EQ(rec_->anchors.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(rec_->anchors[i].id, expected[i].id);
    EXPECT_EQ(rec_->anchors[i].p_w_anchor, expected[i].p_w_anchor);
  }
  EXPECT_EQ(rec_->Agents(), m.agents);
}

TEST_F(HomePracticalTest, GroundTruthAgentsAndTiming) {
  const auto gt = ByAgent(rec_->gt);
  ASSERT_EQ(gt.size(), 3u);
  int64_t last_end = 0;
  for (int k = 0; k < 3; ++k) {
    const std::vector<GtSample>& g = gt.at("a" + std::to_string(k));
    ASSERT_GT(g.size(), 100u);
    EXPECT_EQ(g.front().t_ns, SecondsToNs(2.0 * k));  // starts spaced by 2 s
    for (size_t i = 1; i < g.size(); ++i) {
      ASSERT_EQ(g[i].t_ns - g[i - 1].t_ns, 20'000'000);  // 50 Hz
      ASSERT_TRUE(g[i].z.has_value());
      EXPECT_DOUBLE_EQ(*g[i].z, 1.2);
      ASSERT_NE(env_->RoomAt({g[i].x, g[i].y}), nullptr);
    }
    last_end = std::max(last_end, g.back().t_ns);
  }
  // Agents 0 and 2 walk the loop one way, agent 1 the other: 4 s after their starts,
  // agents 0 and 2 are near each other, agent 1 on the other side of the start.
  const Eigen::Vector2d start = env_->paths.front().waypoints.front();
  const Eigen::Vector2d p0 = GtAt(gt.at("a0"), SecondsToNs(4.0));
  const Eigen::Vector2d p1 = GtAt(gt.at("a1"), SecondsToNs(6.0));
  const Eigen::Vector2d p2 = GtAt(gt.at("a2"), SecondsToNs(8.0));
  EXPECT_GT((p0 - start).norm(), 1.5);
  EXPECT_GT((p1 - p0).norm(), 2.5);
  EXPECT_LT((p2 - p0).norm(), 1.0);
  // The recording ends with the last agent; no stream goes past it.
  for (const UwbRange& r : rec_->uwb) EXPECT_LE(r.t_ns, last_end);
  for (const VoSample& v : rec_->vo) EXPECT_LE(v.t_ns, last_end);
}

TEST_F(HomePracticalTest, UwbRangesInTurnWithTruth) {
  ASSERT_EQ(rec_->uwb.size(), rec_->uwb_truth.size());
  ASSERT_GT(rec_->uwb.size(), 1000u);
  const std::set<std::string> anchors = {"H0", "H1", "H2", "H3", "H4", "H5"};
  std::map<std::string, std::set<int64_t>> times;
  for (size_t i = 0; i < rec_->uwb.size(); ++i) {
    const UwbRange& r = rec_->uwb[i];
    const UwbRangeTruth& t = rec_->uwb_truth[i];
    ASSERT_EQ(r.t_ns, t.t_ns);
    ASSERT_EQ(r.agent, t.agent);
    ASSERT_EQ(r.anchor, t.anchor);
    EXPECT_EQ(anchors.count(r.anchor), 1u);
    EXPECT_TRUE(times[r.agent].insert(r.t_ns).second) << "two ranges at one instant";
    ASSERT_TRUE(r.cir_power && r.preamble_count && r.rx_power_dbm && r.fp_power_dbm);
    EXPECT_TRUE(r.rx_power_derived);
    EXPECT_NEAR(RxPowerDbm(*r.cir_power, *r.preamble_count, 64.0), *r.rx_power_dbm, 0.01);
    EXPECT_LE(*r.fp_power_dbm, *r.rx_power_dbm + 1e-9);
    EXPECT_EQ(t.nlos, t.walls_crossed > 0);
    if (i > 0) {
      const UwbRange& p = rec_->uwb[i - 1];
      EXPECT_LE(p.t_ns, r.t_ns);  // sorted by time
    }
  }
  // Within an epoch the six anchors are ranged 1 / 90 s apart, in file order.
  const UwbRange& first = rec_->uwb.front();
  EXPECT_EQ(first.t_ns, 0);
  EXPECT_EQ(first.anchor, "H0");
  int64_t slot = 0;
  for (const UwbRange& r : rec_->uwb) {
    if (r.agent != "a0" || r.t_ns >= SecondsToNs(1.0 / 15.0)) continue;
    EXPECT_EQ(r.t_ns, std::llround(slot * 1e9 / 90.0)) << r.anchor;
    ++slot;
  }
  EXPECT_GE(slot, 5);
  // About 15 epochs per second per agent, nearly all exchanges succeed here.
  const auto uwb = ByAgent(rec_->uwb);
  const auto gt = ByAgent(rec_->gt);
  for (const auto& [agent, ranges] : uwb) {
    const double duration = NsToSeconds(gt.at(agent).back().t_ns - gt.at(agent).front().t_ns);
    EXPECT_NEAR(ranges.size() / duration, 15.0 * 6.0, 10.0) << agent;
  }
  // Practical: the moved anchors are NLoS most of the time, the others LoS.
  std::map<std::string, std::pair<int, int>> nlos;  // anchor -> (nlos, all)
  for (const UwbRangeTruth& t : rec_->uwb_truth) {
    nlos[t.anchor].first += t.nlos ? 1 : 0;
    nlos[t.anchor].second += 1;
  }
  for (const auto& [anchor, count] : nlos) {
    const double share = static_cast<double>(count.first) / count.second;
    if (anchor == "H3" || anchor == "H4") {
      EXPECT_GT(share, 0.8) << anchor;
    } else {
      EXPECT_LT(share, 0.05) << anchor;
    }
  }
}

TEST_F(HomePracticalTest, RangesCloseToTruthInLos) {
  std::vector<double> los_err, nlos_err;
  for (size_t i = 0; i < rec_->uwb.size(); ++i) {
    const double err = rec_->uwb[i].range_m - rec_->uwb_truth[i].true_range_m;
    (rec_->uwb_truth[i].nlos ? nlos_err : los_err).push_back(err);
  }
  ASSERT_GT(los_err.size(), 100u);
  ASSERT_GT(nlos_err.size(), 100u);
  std::vector<double> abs_los;
  for (double e : los_err) abs_los.push_back(std::abs(e));
  EXPECT_LT(Median(abs_los), 0.08);
  EXPECT_GT(Median(nlos_err), Median(los_err) + 0.2);  // positive NLoS bias
  // True range = distance from the GT tag position to the anchor.
  const auto gt = ByAgent(rec_->gt);
  for (size_t i = 0; i < rec_->uwb.size(); i += 97) {
    const UwbRange& r = rec_->uwb[i];
    const Eigen::Vector2d p = GtAt(gt.at(r.agent), r.t_ns);
    const Anchor* a = rec_->FindAnchor(r.anchor);
    ASSERT_NE(a, nullptr);
    const double d = (Eigen::Vector3d(p.x(), p.y(), 1.2) - a->p_w_anchor).norm();
    EXPECT_NEAR(rec_->uwb_truth[i].true_range_m, d, 0.01);
  }
}

TEST_F(HomePracticalTest, VoAndInterAgentStreams) {
  const auto vo = ByAgent(rec_->vo);
  ASSERT_EQ(vo.size(), 3u);
  for (const auto& [agent, frames] : vo) {
    for (size_t i = 1; i < frames.size(); ++i) {
      ASSERT_NEAR(static_cast<double>(frames[i].t_ns - frames[i - 1].t_ns), 1e9 / 30.0, 1.0);
    }
    int with_keypoints = 0;
    for (const VoSample& f : frames) with_keypoints += f.keypoints > 0 ? 1 : 0;
    EXPECT_GT(with_keypoints, static_cast<int>(frames.size() / 2)) << agent;
  }
  // Inter-agent: every pair, both agents moving, ranges close to the true distance.
  const auto gt = ByAgent(rec_->gt);
  std::set<std::pair<std::string, std::string>> pairs;
  std::vector<double> abs_err;
  for (const InterAgentRange& r : rec_->inter_agent) {
    pairs.insert({r.agent, r.peer});
    const std::vector<GtSample>& ga = gt.at(r.agent);
    const std::vector<GtSample>& gp = gt.at(r.peer);
    ASSERT_GE(r.t_ns, std::max(ga.front().t_ns, gp.front().t_ns));
    abs_err.push_back(std::abs(r.range_m - (GtAt(ga, r.t_ns) - GtAt(gp, r.t_ns)).norm()));
  }
  EXPECT_EQ(pairs.size(), 3u);
  EXPECT_LT(Median(abs_err), 0.1);
}

TEST_F(HomePracticalTest, WritesAReadableRecording) {
  TempDir dir;
  WriteRecording(*rec_, dir.path());
  ReadReport report;
  const Recording back = ReadRecording(dir.path(), ReadOptions{}, &report);
  EXPECT_EQ(report.TotalSkipped(), 0);
  EXPECT_EQ(back.uwb.size(), rec_->uwb.size());
  EXPECT_EQ(back.uwb_truth.size(), rec_->uwb_truth.size());
  EXPECT_EQ(back.vo.size(), rec_->vo.size());
  EXPECT_EQ(back.gt.size(), rec_->gt.size());
  EXPECT_EQ(back.inter_agent.size(), rec_->inter_agent.size());
  EXPECT_EQ(back.meta.agents, rec_->meta.agents);
  EXPECT_EQ(back.meta.nlos_anchors, rec_->meta.nlos_anchors);
}

TEST(SimulatorTest, DeterministicAndSeedDependent) {
  const Environment env = Load("office-2");
  SimOptions options;
  options.agents = 2;
  options.seed = 7;
  options.conditions = "practical";
  const Recording a = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  const Recording b = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  ExpectSameRecording(a, b);

  TempDir dir_a, dir_b;
  WriteRecording(a, dir_a.path());
  WriteRecording(b, dir_b.path());
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir_a.path())) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(ReadFile(dir_a.File(name)), ReadFile(dir_b.File(name))) << name;
    ++files;
  }
  EXPECT_GE(files, 5);

  options.seed = 8;
  const Recording c = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  ASSERT_FALSE(c.uwb.empty());
  size_t same = 0;
  for (size_t i = 0; i < std::min(a.uwb.size(), c.uwb.size()); ++i) {
    same += a.uwb[i].range_m == c.uwb[i].range_m ? 1 : 0;
  }
  EXPECT_LT(same, a.uwb.size() / 100);
  EXPECT_NE(a.gt.back().t_ns, c.gt.back().t_ns);  // the walking speed differs too
}

// imu_rate_hz writes every agent's IMU (its own random stream: the other streams do not
// change), and camera "none" leaves VO out.
TEST(SimulatorTest, ImuStreamAndNoCamera) {
  const Environment env = Load("home");
  SimOptions options;
  options.agents = 2;
  options.seed = 7;
  const Recording plain = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  EXPECT_TRUE(plain.imu.empty());
  options.imu_rate_hz = 100.0;
  const Recording with_imu = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  options.camera = "none";
  const Recording no_camera = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  EXPECT_TRUE(no_camera.vo.empty());
  // meta.yaml says how it was made: no VO rate without a camera, the options in source.
  EXPECT_EQ(plain.meta.source, "simulator");
  EXPECT_EQ(plain.meta.vo_rate_hz, 30.0);
  EXPECT_EQ(no_camera.meta.vo_rate_hz, 0.0);
  EXPECT_EQ(no_camera.meta.source, "simulator (camera none, IMU 100 Hz)");
  ASSERT_EQ(with_imu.uwb.size(), plain.uwb.size());
  for (size_t i = 0; i < plain.uwb.size(); ++i) {
    ASSERT_EQ(with_imu.uwb[i].range_m, plain.uwb[i].range_m) << i;
  }
  EXPECT_EQ(with_imu.vo.size(), plain.vo.size());
  const auto by_agent = ByAgent(with_imu.imu);
  ASSERT_EQ(by_agent.size(), 2u);
  for (const auto& [agent, samples] : by_agent) {
    const auto gt = ByAgent(with_imu.gt).at(agent);
    // 100 Hz over the agent's GT span, gravity on z (level), stamps increasing.
    const double span_s = 1e-9 * static_cast<double>(gt.back().t_ns - gt.front().t_ns);
    EXPECT_NEAR(static_cast<double>(samples.size()), 100.0 * span_s, 2.0) << agent;
    EXPECT_NEAR(samples.front().acc.z(), 9.81, 0.1) << agent;
    for (size_t k = 1; k < samples.size(); ++k) ASSERT_GT(samples[k].t_ns, samples[k - 1].t_ns);
  }
  ASSERT_EQ(no_camera.imu.size(), with_imu.imu.size());
  EXPECT_EQ(no_camera.imu.back().acc, with_imu.imu.back().acc);
  options.imu_rate_hz = -1.0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("imu_rate_hz"), std::string::npos);
  options.imu_rate_hz = 100.0;
  options.camera = "stereo";
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("model, render or none"), std::string::npos);
}

// range_error_time_constant_s gives each tag-anchor link's range error a memory: the
// errors of consecutive epochs correlate (white: not), their spread stays the channel's,
// and 0 is the channel without memory, range for range.
TEST(SimulatorTest, RangeErrorMemoryCorrelatesALinksErrors) {
  const Environment env = Load("office-1");
  SimOptions options;
  options.seed = 3;
  const Recording white = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  options.range_error_time_constant_s = 2.0;
  const Recording memory = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  ASSERT_EQ(white.uwb.size(), white.uwb_truth.size());
  ASSERT_EQ(memory.uwb.size(), memory.uwb_truth.size());
  // Per anchor, the errors in time order: their spread and lag-one correlation.
  const auto stats = [](const Recording& r) {
    std::map<std::string, std::vector<double>> errors;
    for (size_t i = 0; i < r.uwb.size(); ++i) {
      errors[r.uwb[i].anchor].push_back(r.uwb[i].range_m - r.uwb_truth[i].true_range_m);
    }
    double spread = 0.0, correlation = 0.0;
    for (const auto& [anchor, e] : errors) {
      double mean = 0.0, var = 0.0, cov = 0.0;
      for (double x : e) mean += x / static_cast<double>(e.size());
      for (size_t k = 0; k < e.size(); ++k) {
        var += (e[k] - mean) * (e[k] - mean);
        if (k > 0) cov += (e[k] - mean) * (e[k - 1] - mean);
      }
      spread += std::sqrt(var / static_cast<double>(e.size())) / static_cast<double>(errors.size());
      correlation += cov / var / static_cast<double>(errors.size());
    }
    return std::make_pair(spread, correlation);
  };
  const auto [white_spread, white_correlation] = stats(white);
  const auto [memory_spread, memory_correlation] = stats(memory);
  EXPECT_LT(std::abs(white_correlation), 0.15);
  EXPECT_GT(memory_correlation, 0.8);  // exp(-1 / (15 Hz * 2 s)) = 0.97 on a steady link
  EXPECT_NEAR(memory_spread / white_spread, 1.0, 0.35);
  EXPECT_EQ(memory.meta.source, "simulator (range memory 2 s)");
  options.range_error_time_constant_s = 0.0;
  ExpectSameRecording(white, Simulate(env, TestUwbParams(), VoModelParams{}, options));
}

TEST(SimulatorTest, PracticalHasMoreNlosAndRunIsFaster) {
  const Environment env = Load("office-1");
  SimOptions options;
  options.seed = 3;
  const Recording favorable = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  options.conditions = "practical";
  const Recording practical = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  EXPECT_LT(NlosShare(favorable), 0.05);
  EXPECT_GT(NlosShare(practical), NlosShare(favorable) + 0.25);
  // Dim zone: fewer keypoints on average under practical conditions.
  auto mean_keypoints = [](const Recording& r) {
    double sum = 0.0;
    for (const VoSample& v : r.vo) sum += v.keypoints;
    return sum / static_cast<double>(r.vo.size());
  };
  EXPECT_LT(mean_keypoints(practical), 0.95 * mean_keypoints(favorable));
  EXPECT_EQ(practical.meta.nlos_anchors, (std::vector<std::string>{"A2", "A3", "A5"}));
  EXPECT_TRUE(favorable.meta.nlos_anchors.empty());
  EXPECT_TRUE(favorable.meta.lighting_zones.empty());

  options.motion = "run";
  const Recording run = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  const double walk_s = NsToSeconds(practical.gt.back().t_ns);
  const double run_s = NsToSeconds(run.gt.back().t_ns);
  EXPECT_NEAR(walk_s / run_s, 3.0 / 1.4, 0.4);
  EXPECT_EQ(run.meta.motion, "run");
}

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

TEST(SimulatorTest, SixtySecondsThreeAgentsIsFast) {
  const Environment env = Load("office-3");
  SimOptions options;
  options.agents = 3;
  options.path = "atrium_loop";
  options.laps = 2;  // ~70 s per agent
  options.inter_agent_ranges = true;
  const double t0 = CpuSeconds();
  { const WallMap map(env); }  // built and destroyed, as inside Simulate
  const double t1 = CpuSeconds();
  const Recording rec = Simulate(env, TestUwbParams(), VoModelParams{}, options);
  const double t2 = CpuSeconds();
  const double map_s = t1 - t0, total_s = t2 - t1;
  const double duration_s = NsToSeconds(rec.gt.back().t_ns);
  std::printf(
      "office-3 atrium_loop x2, 3 agents, %.0f s recording: CPU WallMap %.2f s, "
      "Simulate %.2f s (%.2f s apart from the map)\n",
      duration_s, map_s, total_s, total_s - map_s);
  EXPECT_GT(duration_s, 60.0);
  EXPECT_LT(total_s - map_s, 2.0);  // loose for sanitizer builds; ~0.2 s in Release
}

// The shipped channel and VO configs drive the simulator end to end.
TEST(SimulatorTest, ShippedConfigsSmoke) {
  const UwbModelParams uwb = LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  const VoModelParams vo = LoadVoModelParams(SourcePath("config/sim/vo_model.yaml"));
  SimOptions options;
  options.conditions = "practical";
  options.agents = 2;
  const Recording rec = Simulate(Load("home"), uwb, vo, options);
  EXPECT_GT(rec.uwb.size(), 500u);
  EXPECT_GT(rec.vo.size(), 500u);
  EXPECT_GT(NlosShare(rec), 0.1);
}

}  // namespace
}  // namespace rovar::sim
