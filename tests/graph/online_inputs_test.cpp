// OnlineInputs (the streaming node inputs) against BuildNodeInputs (the batch path): a
// simulated recording replayed in time order gives the same nodes (times, ranges, fixes,
// VO features, inter-agent ranges) and the window smoother the same estimates; late,
// duplicated and unknown measurements are rejected and counted; a node waits for VO (and
// the IMU) only up to vo_wait_s; IMU samples go to the nodes the batch path gives them.
#include "rovar/graph/online_inputs.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/smoother.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::graph {
namespace {

using testing::SourcePath;

Recording Office(const std::string& conditions,
                 uint64_t seed,
                 int agents,
                 bool inter_agent,
                 double imu_rate_hz = 0.0) {
  const sim::Environment env =
      sim::LoadEnvironment(SourcePath("config/environments/office-1.yaml"));
  const sim::UwbModelParams uwb = sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  const sim::VoModelParams vo = sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml"));
  sim::SimOptions options;
  options.conditions = conditions;
  options.seed = seed;
  options.agents = agents;
  options.inter_agent_ranges = inter_agent;
  options.imu_rate_hz = imu_rate_hz;
  return sim::Simulate(env, uwb, vo, options);
}

struct Replay {
  std::vector<NodeInput> nodes;   // in the order Pop() gave them
  std::vector<int64_t> delay_ns;  // clock at release - node time, per node
  OnlineInputReport report;
};

// Every measurement of `rec` pushed in time order (ties: uwb, vo, peer, imu), Pop() after
// each.
// `every_twice` > 0 pushes every n-th measurement twice (the second must be rejected).
Replay ReplayRecording(const Recording& rec,
                       const GraphInputOptions& options = {},
                       const OnlineInputOptions& online = {},
                       int every_twice = 0) {
  struct Event {
    int64_t t_ns;
    int stream;
    size_t index;
  };
  std::vector<Event> events;
  for (size_t i = 0; i < rec.uwb.size(); ++i) events.push_back({rec.uwb[i].t_ns, 0, i});
  for (size_t i = 0; i < rec.vo.size(); ++i) events.push_back({rec.vo[i].t_ns, 1, i});
  for (size_t i = 0; i < rec.inter_agent.size(); ++i) {
    events.push_back({rec.inter_agent[i].t_ns, 2, i});
  }
  for (size_t i = 0; i < rec.imu.size(); ++i) events.push_back({rec.imu[i].t_ns, 3, i});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return std::tie(a.t_ns, a.stream) < std::tie(b.t_ns, b.stream);
  });
  OnlineInputs online_inputs(rec.anchors, OnlineInputSettings::FromMeta(rec.meta), options, online);
  Replay replay;
  const auto take = [&]() {
    for (NodeInput& node : online_inputs.Pop()) {
      replay.delay_ns.push_back(online_inputs.clock_ns() - node.t_ns);
      replay.nodes.push_back(std::move(node));
    }
  };
  int n = 0;
  for (const Event& e : events) {
    const int times = every_twice > 0 && ++n % every_twice == 0 ? 2 : 1;
    for (int k = 0; k < times; ++k) {
      bool accepted = false;
      if (e.stream == 0) accepted = online_inputs.Push(rec.uwb[e.index]);
      if (e.stream == 1) accepted = online_inputs.Push(rec.vo[e.index]);
      if (e.stream == 2) accepted = online_inputs.Push(rec.inter_agent[e.index]);
      if (e.stream == 3) accepted = online_inputs.Push(rec.imu[e.index]);
      EXPECT_EQ(accepted, k == 0) << "stream " << e.stream << " at " << e.t_ns;
      take();
    }
  }
  online_inputs.Finish();
  take();
  replay.report = online_inputs.report();
  return replay;
}

std::vector<NodeInput> ByAgentAndTime(std::vector<NodeInput> nodes) {
  std::stable_sort(nodes.begin(), nodes.end(), [](const NodeInput& a, const NodeInput& b) {
    return std::tie(a.agent, a.t_ns) < std::tie(b.agent, b.t_ns);
  });
  return nodes;
}

// Node by node: equal times, ranges and inter-agent ranges; fixes and VO deltas within
// `tol` (the same functions on the same samples: bit-identical in practice). Returns the
// number of nodes whose VO differs (validity or reset) in *vo_differences_out.
void ExpectSameNodes(const std::vector<NodeInput>& batch_in,
                     const std::vector<NodeInput>& online_in,
                     double tol,
                     const std::function<bool(const NodeInput&)>& vo_may_differ = nullptr,
                     int* vo_differences_out = nullptr) {
  const std::vector<NodeInput> batch = ByAgentAndTime(batch_in);
  const std::vector<NodeInput> online = ByAgentAndTime(online_in);
  EXPECT_EQ(batch.size(), online.size());
  int local_differences = 0;
  int& vo_differences = vo_differences_out ? *vo_differences_out : local_differences;
  for (size_t i = 0; i < std::min(batch.size(), online.size()); ++i) {
    const NodeInput& b = batch[i];
    const NodeInput& o = online[i];
    SCOPED_TRACE("node " + std::to_string(i) + " of " + b.agent + " at " +
                 std::to_string(NsToSeconds(b.t_ns)) + " s");
    ASSERT_EQ(b.agent, o.agent);
    ASSERT_EQ(b.t_ns, o.t_ns);
    ASSERT_EQ(b.ranges.size(), o.ranges.size());
    for (size_t k = 0; k < b.ranges.size(); ++k) {
      EXPECT_EQ(b.ranges[k].anchor, o.ranges[k].anchor);
      EXPECT_EQ(b.ranges[k].range_m, o.ranges[k].range_m);
      EXPECT_LE((b.ranges[k].offset_w - o.ranges[k].offset_w).norm(), tol);
      EXPECT_EQ(b.ranges[k].p_w_anchor, o.ranges[k].p_w_anchor);
    }
    EXPECT_EQ(b.ranges_unselected, o.ranges_unselected);
    ASSERT_EQ(b.fix_xy.has_value(), o.fix_xy.has_value());
    if (b.fix_xy) {
      EXPECT_LE((*b.fix_xy - *o.fix_xy).norm(), tol);
    }
    ASSERT_EQ(b.imu.size(), o.imu.size());
    for (size_t k = 0; k < b.imu.size(); ++k) {
      EXPECT_EQ(b.imu[k].t_ns, o.imu[k].t_ns);
      EXPECT_EQ(b.imu[k].acc, o.imu[k].acc);
      EXPECT_EQ(b.imu[k].gyro, o.imu[k].gyro);
    }
    ASSERT_EQ(b.peer_ranges.size(), o.peer_ranges.size());
    for (size_t k = 0; k < b.peer_ranges.size(); ++k) {
      EXPECT_EQ(b.peer_ranges[k].peer, o.peer_ranges[k].peer);
      EXPECT_EQ(b.peer_ranges[k].t_ns, o.peer_ranges[k].t_ns);
      EXPECT_EQ(b.peer_ranges[k].range_m, o.peer_ranges[k].range_m);
    }
    const bool differ = b.vo.has_value() != o.vo.has_value() ||
                        (b.vo && (b.vo->reset != o.vo->reset || b.vo->t0_ns != o.vo->t0_ns));
    if (differ) {
      ++vo_differences;
      if (!vo_may_differ || !vo_may_differ(b)) {
        ADD_FAILURE() << "VO differs: batch "
                      << (b.vo ? (b.vo->reset ? "reset" : "motion") : "none") << ", online "
                      << (o.vo ? (o.vo->reset ? "reset" : "motion") : "none");
      }
      continue;
    }
    if (!b.vo) continue;
    EXPECT_NEAR(b.vo->dx, o.vo->dx, tol);
    EXPECT_NEAR(b.vo->dy, o.vo->dy, tol);
    EXPECT_NEAR(b.vo->dyaw, o.vo->dyaw, tol);
    EXPECT_NEAR(b.vo->theta_rad, o.vo->theta_rad, tol);
    EXPECT_EQ(b.vo->keypoints_min, o.vo->keypoints_min);
    EXPECT_EQ(b.vo->samples, o.vo->samples);
  }
}

std::map<std::string, factors::TagMount> Mounts(const Recording& rec) {
  std::map<std::string, factors::TagMount> mounts;
  for (const std::string& agent : rec.Agents()) {
    mounts[agent].tag_height_m = rec.meta.tag_height_m.value_or(0.0);
  }
  return mounts;
}

std::vector<NodeEstimate> RunWindow(const std::vector<NodeInput>& inputs, const Recording& rec) {
  WindowSmoother window(SmootherOptions{}, FactorConfig::Default(), Mounts(rec));
  std::vector<NodeEstimate> newest;
  for (const NodeInput& input : inputs) {
    if (const auto e = window.Update(input)) newest.push_back(*e);
  }
  return newest;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

TEST(OnlineInputs, ReplayGivesTheBatchNodesAndEstimates) {
  const Recording rec = Office("favorable", 2, 2, true);
  ASSERT_FALSE(rec.inter_agent.empty());
  GraphInputReport batch_report;
  const std::vector<NodeInput> batch = BuildNodeInputs(rec, {}, &batch_report);
  const Replay online = ReplayRecording(rec);
  ExpectSameNodes(batch, online.nodes, 1e-12);
  EXPECT_EQ(online.report.inputs.epochs, batch_report.epochs);
  EXPECT_EQ(online.report.inputs.fill_nodes, batch_report.fill_nodes);
  EXPECT_EQ(online.report.inputs.vo_intervals, batch_report.vo_intervals);
  EXPECT_EQ(online.report.inputs.peer_ranges, batch_report.peer_ranges);
  EXPECT_EQ(online.report.inputs.peer_ranges_unused, batch_report.peer_ranges_unused);
  EXPECT_EQ(online.report.Rejected(), 0);
  // Only a last epoch after the end of its agent's VO goes out without VO reaching it.
  EXPECT_LE(online.report.vo_timeouts, 2);
  // How long a node waits (measurement time): the epoch closes with the next epoch's
  // first range (1 / 15 s later) and VO at 30 Hz must reach it.
  const double median_ms =
      Quantile(std::vector<double>(online.delay_ns.begin(), online.delay_ns.end()), 0.5) * 1e-6;
  const double max_ms = *std::max_element(online.delay_ns.begin(), online.delay_ns.end()) * 1e-6;
  std::printf("%zu nodes; release delay after the node time: median %.1f ms, max %.1f ms\n",
              online.nodes.size(), median_ms, max_ms);
  EXPECT_LT(median_ms, 100.0);
  EXPECT_LT(max_ms, 300.0);

  // The window smoother on both: per agent the same node sequence; across agents the
  // online order may differ where one agent's node waited for VO (one joint problem with
  // inter-agent ranges), so allow a small difference.
  const std::vector<NodeEstimate> eb = RunWindow(batch, rec);
  const std::vector<NodeEstimate> eo = RunWindow(online.nodes, rec);
  ASSERT_EQ(eb.size(), eo.size());
  std::map<std::pair<std::string, int64_t>, const NodeEstimate*> by_key;
  for (const NodeEstimate& e : eb) by_key[{e.agent, e.t_ns}] = &e;
  std::vector<double> dp;
  double dcov = 0.0;
  for (const NodeEstimate& e : eo) {
    const auto it = by_key.find({e.agent, e.t_ns});
    ASSERT_NE(it, by_key.end());
    dp.push_back(std::hypot(e.x - it->second->x, e.y - it->second->y));
    if (e.cov && it->second->cov) {
      dcov =
          std::max(dcov, (*e.cov - *it->second->cov).topLeftCorner<2, 2>().cwiseAbs().maxCoeff());
    }
  }
  std::printf("window estimates online vs batch inputs: median %.2g m, max %.2g m; cov max %.2g\n",
              Quantile(dp, 0.5), Quantile(dp, 1.0), dcov);
  EXPECT_LT(Quantile(dp, 0.5), 1e-6);
  EXPECT_LT(Quantile(dp, 1.0), 0.02);
  EXPECT_LT(dcov, 1e-3);
}

TEST(OnlineInputs, FixedRateNodesThroughAnOutageAndVoLossMatchTheBatchPath) {
  Recording rec = Office("practical", 1, 1, false);
  const int64_t t0 = rec.uwb.front().t_ns;
  rec.uwb.erase(std::remove_if(rec.uwb.begin(), rec.uwb.end(),
                               [t0](const UwbRange& r) {
                                 return r.t_ns > t0 + 5 * kNsPerSecond &&
                                        r.t_ns < t0 + 12 * kNsPerSecond;
                               }),
                rec.uwb.end());
  // UWB ends 3 s before VO: fixed-rate nodes after the last epoch too.
  const int64_t vo_end = rec.vo.back().t_ns;
  rec.uwb.erase(
      std::remove_if(rec.uwb.begin(), rec.uwb.end(),
                     [vo_end](const UwbRange& r) { return r.t_ns > vo_end - 3 * kNsPerSecond; }),
      rec.uwb.end());
  // A VO tracking loss (M under loss_keypoints) 10-14 s, partly inside the outage.
  for (VoSample& s : rec.vo) {
    if (s.t_ns > t0 + 10 * kNsPerSecond && s.t_ns < t0 + 14 * kNsPerSecond) s.keypoints = 20;
  }
  GraphInputReport batch_report;
  const std::vector<NodeInput> batch = BuildNodeInputs(rec, {}, &batch_report);
  ASSERT_GT(batch_report.fill_nodes, 40);
  ASSERT_GT(batch_report.vo_resets, 20);
  const Replay online = ReplayRecording(rec);
  ExpectSameNodes(batch, online.nodes, 1e-12);
  EXPECT_EQ(online.report.inputs.fill_nodes, batch_report.fill_nodes);
  EXPECT_EQ(online.report.inputs.vo_resets, batch_report.vo_resets);
  std::printf("outage and VO loss: %zu nodes, %d fixed-rate, %d VO resets (both paths)\n",
              batch.size(), batch_report.fill_nodes, batch_report.vo_resets);

  // VO ending 1 to 1.5 fixed-rate steps after the last epoch: the batch path adds no
  // fixed-rate node after it (VO must run on for more than 1.5 steps), nor may the stream.
  const int64_t last_range = rec.uwb.back().t_ns;
  for (const int64_t tail_ms : {250, 350}) {
    Recording cut = rec;
    cut.vo.erase(std::remove_if(
                     cut.vo.begin(), cut.vo.end(),
                     [&](const VoSample& s) { return s.t_ns > last_range + tail_ms * 1'000'000; }),
                 cut.vo.end());
    GraphInputReport cut_report;
    const std::vector<NodeInput> cut_batch = BuildNodeInputs(cut, {}, &cut_report);
    const Replay cut_online = ReplayRecording(cut);
    SCOPED_TRACE("VO ends " + std::to_string(tail_ms) + " ms after the last range");
    ExpectSameNodes(cut_batch, cut_online.nodes, 1e-12);
    EXPECT_EQ(cut_online.report.inputs.fill_nodes, cut_report.fill_nodes);
    EXPECT_EQ(cut_report.fill_nodes, batch_report.fill_nodes - (tail_ms == 250 ? 15 : 14));
  }
}

TEST(OnlineInputs, LateDuplicatedAndUnknownMeasurementsAreRejectedAndCounted) {
  const Recording rec = Office("favorable", 1, 1, false);
  const std::vector<NodeInput> batch = BuildNodeInputs(rec);
  // Every 7th measurement twice: each repeat is a duplicate, and the nodes do not change.
  const Replay twice = ReplayRecording(rec, {}, {}, 7);
  ExpectSameNodes(batch, twice.nodes, 1e-12);
  EXPECT_GT(twice.report.duplicate, 100);
  EXPECT_EQ(twice.report.duplicate, twice.report.Rejected());

  OnlineInputs inputs(rec.anchors, OnlineInputSettings::FromMeta(rec.meta));
  UwbRange r = rec.uwb[10];
  std::string why;
  EXPECT_TRUE(inputs.Push(r, &why)) << why;
  UwbRange unknown = r;
  unknown.anchor = "no-such-anchor";
  EXPECT_FALSE(inputs.Push(unknown, &why));
  EXPECT_NE(why.find("unknown anchor 'no-such-anchor'"), std::string::npos) << why;
  UwbRange late = rec.uwb[2];
  late.agent = r.agent;
  EXPECT_FALSE(inputs.Push(late, &why));
  EXPECT_NE(why.find("late"), std::string::npos) << why;
  UwbRange bad = r;
  bad.t_ns += 1;
  bad.range_m = NAN;
  EXPECT_FALSE(inputs.Push(bad, &why));
  bad.range_m = -1.0;
  EXPECT_FALSE(inputs.Push(bad, &why));
  VoSample s = rec.vo[5];
  EXPECT_TRUE(inputs.Push(s));
  EXPECT_FALSE(inputs.Push(s, &why));  // same time
  EXPECT_NE(why.find("duplicate"), std::string::npos) << why;
  s.t_ns -= 1;
  EXPECT_FALSE(inputs.Push(s));  // late
  s.t_ns += 10 * kNsPerSecond;
  s.yaw = INFINITY;
  EXPECT_FALSE(inputs.Push(s));
  InterAgentRange self{r.t_ns, r.agent, r.agent, 3.0};
  EXPECT_FALSE(inputs.Push(self));
  const OnlineInputReport& report = inputs.report();
  EXPECT_EQ(report.unknown_anchor, 1);
  EXPECT_EQ(report.late, 2);
  EXPECT_EQ(report.duplicate, 1);
  EXPECT_EQ(report.invalid, 4);
  EXPECT_EQ(report.messages.size(), 8u);
  inputs.Finish();
  EXPECT_FALSE(inputs.Push(rec.uwb[11]));  // after Finish
  EXPECT_EQ(inputs.Pop().size(), 1u);      // the one epoch

  EXPECT_THROW(OnlineInputs({}, {}), DataError);
  EXPECT_THROW(OnlineInputs({rec.anchors[0], rec.anchors[0]}, {}), DataError);
  OnlineInputOptions wrong;
  wrong.vo_wait_s = -1.0;
  EXPECT_THROW(OnlineInputs(rec.anchors, {}, {}, wrong), DataError);
}

// A 200 Hz IMU: every sample goes to the node the batch path gives it (the first node
// takes those before it); without with_imu the samples are counted and go nowhere.
TEST(OnlineInputs, ImuSamplesGoToTheNodesOfTheBatchPath) {
  const Recording rec = Office("favorable", 3, 1, false, 200.0);
  ASSERT_GT(rec.imu.size(), 2000u);
  GraphInputOptions options;
  options.with_imu = true;
  GraphInputReport batch_report;
  const std::vector<NodeInput> batch = BuildNodeInputs(rec, options, &batch_report);
  const Replay online = ReplayRecording(rec, options);
  ExpectSameNodes(batch, online.nodes, 1e-12);
  EXPECT_EQ(online.report.Rejected(), 0);
  EXPECT_EQ(online.report.imu, static_cast<int>(rec.imu.size()));
  EXPECT_EQ(online.report.inputs.imu_samples, batch_report.imu_samples);
  EXPECT_EQ(online.report.inputs.imu_samples_unused, batch_report.imu_samples_unused);
  EXPECT_EQ(online.report.imu_timeouts, 0);

  const Replay without = ReplayRecording(rec);
  EXPECT_EQ(without.report.imu, static_cast<int>(rec.imu.size()));
  EXPECT_EQ(without.report.inputs.imu_samples, 0);
  for (const NodeInput& node : without.nodes) EXPECT_TRUE(node.imu.empty());
}

// A node waits for its agent's IMU up to vo_wait_s; a sample at or before the agent's
// last node is late.
TEST(OnlineInputs, ANodeWaitsForTheImuAndALateSampleIsRejected) {
  const std::vector<Anchor> anchors = {{"A", {0, 0, 2}}, {"B", {6, 0, 2}}, {"C", {0, 6, 2}}};
  const auto range = [&](double t_s, const Anchor& a) {
    UwbRange r;
    r.t_ns = SecondsToNs(t_s);
    r.agent = "a0";
    r.anchor = a.id;
    r.range_m = (a.p_w_anchor - Eigen::Vector3d(2, 3, 1.2)).norm();
    return r;
  };
  const auto imu = [](double t_s) {
    ImuSample s;
    s.t_ns = SecondsToNs(t_s);
    s.agent = "a0";
    s.acc = Eigen::Vector3d(0, 0, 9.81);
    return s;
  };
  OnlineInputSettings settings;
  settings.tag_height_m = 1.2;
  GraphInputOptions options;
  options.with_imu = true;
  OnlineInputs inputs(anchors, settings, options);
  for (double t : {0.0, 0.005, 0.01}) ASSERT_TRUE(inputs.Push(imu(t)));
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(inputs.Push(range(0.02 + 0.01 * i, anchors[i])));
  ASSERT_TRUE(inputs.Push(range(0.2, anchors[0])));  // closes the epoch at 0.04 s
  EXPECT_TRUE(inputs.Pop().empty());                 // the IMU is at 0.01 s
  ASSERT_TRUE(inputs.Push(imu(0.04)));
  std::vector<NodeInput> nodes = inputs.Pop();
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].t_ns, SecondsToNs(0.04));
  EXPECT_EQ(nodes[0].imu.size(), 4u);

  // The IMU stops: the next epoch goes out vo_wait_s after its time, counted.
  for (int i = 1; i < 3; ++i) ASSERT_TRUE(inputs.Push(range(0.2 + 0.01 * i, anchors[i])));
  ASSERT_TRUE(inputs.Push(range(0.4, anchors[0])));  // closes the epoch at 0.22 s
  EXPECT_TRUE(inputs.Pop().empty());                 // 0.4 - 0.22 <= vo_wait_s
  ASSERT_TRUE(inputs.Push(range(0.5, anchors[1])));
  nodes = inputs.Pop();
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].t_ns, SecondsToNs(0.22));
  EXPECT_TRUE(nodes[0].imu.empty());
  EXPECT_EQ(inputs.report().imu_timeouts, 1);
  std::string why;
  EXPECT_FALSE(inputs.Push(imu(0.1), &why));  // its node (0.22 s) is out
  EXPECT_NE(why.find("late (the agent's node at 0.220000000 s is out)"), std::string::npos) << why;
  EXPECT_TRUE(inputs.Push(imu(0.3), &why)) << why;  // the next node's
  EXPECT_FALSE(inputs.Push(imu(0.3), &why));
  EXPECT_NE(why.find("duplicate"), std::string::npos) << why;
  ImuSample wild = imu(0.6);
  wild.gyro.x() = 1e3;
  EXPECT_FALSE(inputs.Push(wild, &why));
  EXPECT_NE(why.find("physical bounds"), std::string::npos) << why;
  EXPECT_EQ(inputs.report().late, 1);
  EXPECT_EQ(inputs.report().duplicate, 1);
  EXPECT_EQ(inputs.report().invalid, 1);
  EXPECT_EQ(inputs.report().imu, 5);
}

// Three anchors, one agent: an epoch closes by the next range or by the clock, and its
// node waits for VO up to vo_wait_s.
TEST(OnlineInputs, AnEpochClosesByTheClockAndWaitsForVoOnlyBriefly) {
  const std::vector<Anchor> anchors = {
      {"A", {0, 0, 2}}, {"B", {6, 0, 2}}, {"C", {0, 6, 2}}, {"D", {6, 6, 2}}};
  const Eigen::Vector3d tag(2, 3, 1.2);
  const auto range = [&](double t_s, const Anchor& a) {
    UwbRange r;
    r.t_ns = SecondsToNs(t_s);
    r.agent = "a0";
    r.anchor = a.id;
    r.range_m = (a.p_w_anchor - tag).norm();
    return r;
  };
  const auto vo = [](double t_s, const std::string& agent = "a0") {
    VoSample s;
    s.t_ns = SecondsToNs(t_s);
    s.agent = agent;
    s.keypoints = 500;
    return s;
  };
  OnlineInputSettings settings;
  settings.tag_height_m = 1.2;
  OnlineInputOptions online;
  online.vo_wait_s = 0.25;
  OnlineInputs inputs(anchors, settings, {}, online);
  ASSERT_TRUE(inputs.Push(vo(0.0)));
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(inputs.Push(range(0.01 * (i + 1), anchors[i])));
  EXPECT_TRUE(inputs.Pop().empty());    // open: another range may still join
  ASSERT_TRUE(inputs.Push(vo(0.1)));    // VO past the epoch time, but the clock only
  EXPECT_TRUE(inputs.Pop().empty());    // 0.09 s after the first range (< max_span)
  ASSERT_TRUE(inputs.Push(vo(0.111)));  // the clock passes first range + 0.1 s
  std::vector<NodeInput> nodes = inputs.Pop();
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].t_ns, SecondsToNs(0.04));
  EXPECT_EQ(nodes[0].ranges.size(), 4u);
  ASSERT_TRUE(nodes[0].fix_xy.has_value());
  EXPECT_LT((*nodes[0].fix_xy - tag.head<2>()).norm(), 1e-3);
  EXPECT_FALSE(nodes[0].vo.has_value());  // an agent's first node

  // The next epoch is closed by a repeated anchor; VO has not reached it: held.
  ASSERT_TRUE(inputs.Push(range(0.2, anchors[0])));
  ASSERT_TRUE(inputs.Push(range(0.21, anchors[1])));
  ASSERT_TRUE(inputs.Push(range(0.22, anchors[0])));  // repeats A: the epoch at 0.21 closes
  EXPECT_TRUE(inputs.Pop().empty());                  // VO is at 0.111 s
  ASSERT_TRUE(inputs.Push(vo(0.25)));
  nodes = inputs.Pop();
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].t_ns, SecondsToNs(0.21));
  ASSERT_TRUE(nodes[0].vo.has_value());
  EXPECT_EQ(nodes[0].vo->t0_ns, SecondsToNs(0.04));

  // VO stops at 0.25 s: the epoch (0.22, 0.30, 0.31) closes by the clock (another
  // agent's VO) and goes out vo_wait_s after its time, without VO.
  ASSERT_TRUE(inputs.Push(range(0.30, anchors[2])));
  ASSERT_TRUE(inputs.Push(range(0.31, anchors[3])));
  ASSERT_TRUE(inputs.Push(vo(0.40, "a1")));  // closes the epoch: 0.40 - 0.22 > max_span_s
  EXPECT_TRUE(inputs.Pop().empty());         // waits for VO: 0.40 - 0.31 <= vo_wait_s
  ASSERT_TRUE(inputs.Push(vo(0.57, "a1")));
  nodes = inputs.Pop();
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].t_ns, SecondsToNs(0.31));
  EXPECT_EQ(nodes[0].ranges.size(), 3u);
  EXPECT_FALSE(nodes[0].vo.has_value());  // 0.31 is beyond the VO end + max_extrapolation_s
  EXPECT_EQ(inputs.report().vo_timeouts, 1);
  inputs.Finish();
  EXPECT_TRUE(inputs.Pop().empty());
}

// A VO gap longer than vo_wait_s: the node times and ranges stay those of the batch path;
// only the VO of the nodes at the gap differs (documented in online_inputs.hpp).
TEST(OnlineInputs, AVoGapChangesOnlyTheVoOfTheNodesAtTheGap) {
  Recording rec = Office("favorable", 4, 1, false);
  const int64_t t0 = rec.vo.front().t_ns;
  const int64_t gap_begin = t0 + 8 * kNsPerSecond, gap_end = t0 + 10 * kNsPerSecond;
  rec.vo.erase(
      std::remove_if(rec.vo.begin(), rec.vo.end(),
                     [&](const VoSample& s) { return s.t_ns > gap_begin && s.t_ns < gap_end; }),
      rec.vo.end());
  const std::vector<NodeInput> batch = BuildNodeInputs(rec);
  const Replay online = ReplayRecording(rec);
  int differences = 0;
  ExpectSameNodes(
      batch, online.nodes, 1e-12,
      [&](const NodeInput& n) {
        return n.t_ns > gap_begin - kNsPerSecond / 10 && n.t_ns < gap_end + kNsPerSecond / 2;
      },
      &differences);
  std::printf("2 s VO gap: %d of %zu nodes with other VO than the batch path; %d timeouts\n",
              differences, batch.size(), online.report.vo_timeouts);
  EXPECT_GT(online.report.vo_timeouts, 10);
}

TEST(OnlineInputs, TheDeadReckoningHorizonAndRestartsMatchTheBatchPath) {
  Recording rec = Office("practical", 2, 1, false);
  const int64_t t0 = rec.uwb.front().t_ns, s = kNsPerSecond;
  // UWB silent 5-17 s (past a 5 s horizon) and 20-24 s, VO silent 21-22.5 s.
  rec.uwb.erase(std::remove_if(rec.uwb.begin(), rec.uwb.end(),
                               [&](const UwbRange& r) {
                                 return (r.t_ns > t0 + 5 * s && r.t_ns < t0 + 17 * s) ||
                                        (r.t_ns > t0 + 20 * s && r.t_ns < t0 + 24 * s);
                               }),
                rec.uwb.end());
  const int64_t gap_begin = t0 + 21 * s, gap_end = t0 + 22 * s + s / 2;
  rec.vo.erase(
      std::remove_if(rec.vo.begin(), rec.vo.end(),
                     [&](const VoSample& v) { return v.t_ns > gap_begin && v.t_ns < gap_end; }),
      rec.vo.end());
  GraphInputOptions options;
  options.horizon_s = 5.0;
  GraphInputReport batch_report;
  const std::vector<NodeInput> batch = BuildNodeInputs(rec, options, &batch_report);
  const Replay online = ReplayRecording(rec, options);
  ExpectSameNodes(batch, online.nodes, 1e-12, [&](const NodeInput& n) {
    return n.t_ns > gap_begin - s / 10 && n.t_ns < gap_end + s / 2;
  });
  EXPECT_EQ(batch_report.fill_horizon_stops, 1);
  EXPECT_EQ(online.report.inputs.fill_horizon_stops, 1);
  EXPECT_EQ(batch_report.restarts, 1);
  EXPECT_EQ(online.report.inputs.restarts, 1);
  const std::vector<NodeInput> b = ByAgentAndTime(batch), o = ByAgentAndTime(online.nodes);
  ASSERT_EQ(b.size(), o.size());
  for (size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(b[i].restart, o[i].restart) << NsToSeconds(b[i].t_ns - t0) << " s";
    const bool fill = b[i].ranges.empty();
    EXPECT_FALSE(fill && b[i].t_ns > t0 + 10 * s + s / 10 && b[i].t_ns < t0 + 17 * s)
        << "a fixed-rate node past the horizon at " << NsToSeconds(b[i].t_ns - t0) << " s";
    EXPECT_FALSE(fill && b[i].t_ns > gap_begin && b[i].t_ns < gap_end)
        << "a fixed-rate node in the VO gap at " << NsToSeconds(b[i].t_ns - t0) << " s";
    if (b[i].restart) {
      EXPECT_GT(b[i].t_ns, t0 + 16 * s);
    }
  }
}

}  // namespace
}  // namespace rovar::graph
