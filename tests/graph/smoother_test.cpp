// The window and batch smoothers on simulated recordings: accuracy against the
// baselines, consistency (NEES), robustness to outages, outliers and bad inputs, the
// committed configuration, and a research factor added by configuration alone (the
// configuration's strict errors: graph_config_test.cpp).
#include "rovar/graph/smoother.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "rovar/baselines/rf_only.hpp"
#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/graph/graph_config.hpp"
#include "rovar/graph/graph_inputs.hpp"
#include "rovar/io/importers.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::graph {
namespace {

using testing::SourcePath;

Recording Office(const std::string& conditions = "favorable", uint64_t seed = 1) {
  const sim::Environment env =
      sim::LoadEnvironment(SourcePath("config/environments/office-1.yaml"));
  const sim::UwbModelParams uwb = sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  const sim::VoModelParams vo = sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml"));
  sim::SimOptions options;
  options.conditions = conditions;
  options.seed = seed;
  return sim::Simulate(env, uwb, vo, options);
}

std::map<std::string, factors::TagMount> Mounts(const Recording& rec) {
  return TagMounts(rec.meta, rec.Agents());
}

// Position errors of estimates against GT (no alignment: the world frame is absolute).
std::vector<double> Errors(const std::vector<NodeEstimate>& estimates, const Recording& rec) {
  std::vector<double> errors;
  const std::vector<GtSample> gt = eval::GtOfAgent(rec, rec.Agents().front());
  for (const NodeEstimate& e : estimates) {
    Eigen::Vector2d p;
    std::optional<double> z;
    if (!eval::InterpolateGt(gt, e.t_ns, 0.1, &p, &z)) continue;
    errors.push_back(std::hypot(e.x - p.x(), e.y - p.y()));
  }
  return errors;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

std::vector<NodeEstimate> RunWindow(const std::vector<NodeInput>& inputs,
                                    const Recording& rec,
                                    const FactorConfig& factors = FactorConfig::Default(),
                                    SmootherStats* stats = nullptr) {
  WindowSmoother window(SmootherOptions{}, factors, Mounts(rec));
  std::vector<NodeEstimate> newest;
  for (const NodeInput& input : inputs) {
    if (const auto e = window.Update(input)) newest.push_back(*e);
  }
  if (stats) *stats = window.stats();
  return newest;
}

std::vector<NodeEstimate> RunBatch(const std::vector<NodeInput>& inputs,
                                   const Recording& rec,
                                   const FactorConfig& factors = FactorConfig::Default(),
                                   SmootherStats* stats = nullptr) {
  BatchSmoother batch(SmootherOptions{}, factors, Mounts(rec));
  for (const NodeInput& input : inputs) batch.Update(input);
  std::vector<NodeEstimate> estimates = batch.Estimate();
  if (stats) *stats = batch.stats();
  return estimates;
}

TEST(Smoothers, WindowAndBatchBeatMultilaterationOnTheSimulatedOffice) {
  const Recording rec = Office("practical");
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  ASSERT_GT(inputs.size(), 200u);
  const std::vector<double> window = Errors(RunWindow(inputs, rec), rec);
  const std::vector<double> batch = Errors(RunBatch(inputs, rec), rec);
  std::vector<double> rf;
  for (const auto& [agent, trajectory] : baselines::RfOnly(rec)) {
    std::vector<NodeEstimate> fixes;
    for (const TrajectoryPoint& p : trajectory.points) {
      fixes.push_back({agent, p.t_ns, p.p_w_b.x(), p.p_w_b.y(), 0.0, p.p_w_b.z(), std::nullopt});
    }
    rf = Errors(fixes, rec);
  }
  std::printf(
      "office-1 practical: window median %.3f p90 %.3f, batch %.3f / %.3f, rf %.3f / %.3f m\n",
      Quantile(window, 0.5), Quantile(window, 0.9), Quantile(batch, 0.5), Quantile(batch, 0.9),
      Quantile(rf, 0.5), Quantile(rf, 0.9));
  EXPECT_LT(Quantile(batch, 0.5), Quantile(rf, 0.5));
  EXPECT_LT(Quantile(window, 0.5), Quantile(rf, 0.5));
  EXPECT_LT(Quantile(batch, 0.9), Quantile(rf, 0.9));
  EXPECT_LE(Quantile(batch, 0.5), Quantile(window, 0.5) * 1.1);  // smoothing sees the future
}

TEST(Smoothers, WindowCovarianceIsConsistent) {
  const Recording rec = Office("favorable", 3);
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  const std::vector<NodeEstimate> newest = RunWindow(inputs, rec);
  const std::vector<GtSample> gt = eval::GtOfAgent(rec, "a0");
  int inside = 0, n = 0;
  double nees = 0.0;
  for (const NodeEstimate& e : newest) {
    Eigen::Vector2d p;
    std::optional<double> z;
    if (!e.cov || !eval::InterpolateGt(gt, e.t_ns, 0.1, &p, &z)) continue;
    const Eigen::Vector2d err(e.x - p.x(), e.y - p.y());
    const double d2 = err.dot(e.cov->topLeftCorner<2, 2>().inverse() * err);
    nees += d2;
    inside += d2 <= 5.991;  // chi-square 2 dof, 95 %
    ++n;
  }
  ASSERT_GT(n, 100);
  std::printf(
      "window NEES (x, y): mean %.2f (2 = consistent), inside the 2-sigma (95%%) ellipse %.1f%%\n",
      nees / n, 100.0 * inside / n);
  EXPECT_GT(static_cast<double>(inside) / n, 0.80);
  EXPECT_LT(nees / n, 4.0);
  EXPECT_GT(nees / n, 0.5);  // not absurdly conservative either
}

// Window errors after `from_s` seconds of the recording's span.
double MedianAfter(const std::vector<NodeEstimate>& estimates,
                   const Recording& rec,
                   double from_s,
                   double to_s) {
  const int64_t t0 = rec.uwb.front().t_ns;
  std::vector<NodeEstimate> part;
  for (const NodeEstimate& e : estimates) {
    const double t = (e.t_ns - t0) * 1e-9;
    if (t >= from_s && t < to_s) part.push_back(e);
  }
  return Quantile(Errors(part, rec), 0.5);
}

TEST(Smoothers, SurvivesATenSecondUwbOutage) {
  Recording rec = Office();
  const int64_t t0 = rec.uwb.front().t_ns;
  const auto in_outage = [t0](int64_t t) {
    return t > t0 + 5 * kNsPerSecond && t < t0 + 15 * kNsPerSecond;
  };
  rec.uwb.erase(std::remove_if(rec.uwb.begin(), rec.uwb.end(),
                               [&](const UwbRange& r) { return in_outage(r.t_ns); }),
                rec.uwb.end());
  GraphInputReport report;
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec, {}, &report);
  EXPECT_GT(report.fill_nodes, 40);  // VO-only nodes at 5 Hz through the outage
  const std::vector<NodeEstimate> newest = RunWindow(inputs, rec);
  const double during = MedianAfter(newest, rec, 6.0, 15.0);
  const double after = MedianAfter(newest, rec, 18.0, 1e9);
  std::printf("UWB outage 5-15 s: median error during %.3f m, after 18 s %.3f m\n", during, after);
  EXPECT_LT(during, 1.5);  // VO dead reckoning
  EXPECT_LT(after, 0.3);   // recovered
}

// The window holds an agent's nodes until its heading is known only where a factor reads
// the heading: with a lever arm (the tag 0.3 m off the body origin) and UWB alone it
// holds them past the lag (the ranges see the heading only as the agent turns); with UWB
// alone and the tag at the origin there is nothing to wait for and its nodes leave at
// the lag from the first (a 100 Hz tag held 30 s of nodes, 10 iterations an update:
// LIAS fast online 7x slower than real time). And at most max_nodes (31) stay per agent
// whatever the lag spans, so an update's cost does not grow with the stream's rate.
TEST(Smoothers, AnAgentWithUwbAloneHasNoHeadingToWaitFor) {
  Recording uwb_only = Office();
  uwb_only.vo.clear();
  const int64_t end = uwb_only.uwb.front().t_ns + 8 * kNsPerSecond;  // the first 8 s
  uwb_only.uwb.erase(std::remove_if(uwb_only.uwb.begin(), uwb_only.uwb.end(),
                                    [end](const UwbRange& r) { return r.t_ns > end; }),
                     uwb_only.uwb.end());
  Recording lever_arm = uwb_only;
  lever_arm.meta.p_b_tag = Eigen::Vector3d(0.3, 0.0, 0.0);
  const auto largest_window = [](const Recording& rec, const SmootherOptions& options) {
    WindowSmoother window(options, FactorConfig::Default(), Mounts(rec));
    size_t largest = 0;
    for (const NodeInput& input : BuildNodeInputs(rec)) {
      window.Update(input);
      largest = std::max(largest, window.Window().size());
    }
    return largest;
  };
  SmootherOptions long_lag;
  long_lag.lag_s = 5.0;  // 75 nodes at 15 Hz
  const size_t held = largest_window(lever_arm, {}), uwb = largest_window(uwb_only, {});
  const size_t capped = largest_window(uwb_only, long_lag);
  long_lag.max_nodes = 0;
  const size_t uncapped = largest_window(uwb_only, long_lag);
  std::printf(
      "largest window: %zu nodes with a lever arm, %zu without; 5 s lag: %zu, %zu "
      "without max_nodes\n",
      held, uwb, capped, uncapped);
  EXPECT_GT(held, 100u);  // 8 s at 15 Hz: all of them
  EXPECT_LE(uwb, 31u);    // 2 s
  EXPECT_EQ(capped, 31u);
  EXPECT_GT(uncapped, 70u);
}

// The first 10 s only NLoS: every range 0.5-2.5 m long (a start behind a wall). Both
// smoothers are off while it lasts (the ranges agree on no position; the tracker cannot
// tell) and recover once LoS returns: the window within a few seconds (the gate's
// per-anchor reset), the batch at once.
TEST(Smoothers, RecoversFromAStartWhereEveryRangeIsNlos) {
  Recording rec = Office("practical", 4);
  const int64_t t0 = rec.uwb.front().t_ns;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> excess(0.5, 2.5);
  for (UwbRange& r : rec.uwb) {
    if (r.t_ns < t0 + 10 * kNsPerSecond) r.range_m += excess(rng);
  }
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  const std::vector<NodeEstimate> window = RunWindow(inputs, rec);
  const std::vector<NodeEstimate> batch = RunBatch(inputs, rec);
  const double window_after = MedianAfter(window, rec, 15.0, 1e9);
  const double batch_after = MedianAfter(batch, rec, 11.0, 1e9);
  std::printf(
      "NLoS start (0-10 s): median error during %.3f (window) %.3f (batch), window after "
      "15 s %.3f, batch after 11 s %.3f m\n",
      MedianAfter(window, rec, 0.0, 10.0), MedianAfter(batch, rec, 0.0, 10.0), window_after,
      batch_after);
  EXPECT_LT(window_after, 0.15);
  EXPECT_LT(batch_after, 0.15);
}

TEST(Smoothers, SurvivesAFiveSecondVoLoss) {
  Recording rec = Office();
  const int64_t t0 = rec.vo.front().t_ns;
  for (VoSample& s : rec.vo) {
    if (s.t_ns > t0 + 6 * kNsPerSecond && s.t_ns < t0 + 11 * kNsPerSecond) s.keypoints = 20;
  }
  GraphInputReport report;
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec, {}, &report);
  EXPECT_GT(report.vo_resets, 50);
  SmootherStats stats;
  const std::vector<NodeEstimate> newest = RunWindow(inputs, rec, FactorConfig::Default(), &stats);
  const double during = MedianAfter(newest, rec, 6.5, 11.0);
  const double after = MedianAfter(newest, rec, 13.0, 1e9);
  std::printf("VO loss 6-11 s: median error during %.3f m, after 13 s %.3f m\n", during, after);
  EXPECT_LT(during, 0.5);  // UWB alone
  EXPECT_LT(after, 0.3);
  EXPECT_EQ(stats.rejected_inputs, 0);
}

TEST(Smoothers, NlosOutlierBurstIsGatedOrDownweighted) {
  const Recording clean = Office();
  Recording rec = clean;
  const int64_t t0 = rec.uwb.front().t_ns;
  int biased = 0;
  for (size_t i = 0; i < rec.uwb.size(); ++i) {
    UwbRange& r = rec.uwb[i];
    if (r.t_ns > t0 + 8 * kNsPerSecond && r.t_ns < t0 + 11 * kNsPerSecond && i % 3 == 0) {
      r.range_m += 2.0;
      ++biased;
    }
  }
  ASSERT_GT(biased, 20);
  SmootherStats stats;
  const std::vector<NodeEstimate> newest =
      RunWindow(BuildNodeInputs(rec), rec, FactorConfig::Default(), &stats);
  const std::vector<NodeEstimate> reference = RunWindow(BuildNodeInputs(clean), clean);
  const double burst = MedianAfter(newest, rec, 8.0, 11.0);
  const double clean_burst = MedianAfter(reference, clean, 8.0, 11.0);
  std::printf("2 m NLoS burst 8-11 s (%d ranges): median error %.3f m (clean %.3f m), %d gated\n",
              biased, burst, clean_burst, stats.rejected["uwb_range"]);
  EXPECT_GT(stats.rejected["uwb_range"], biased / 2);
  EXPECT_LT(burst, clean_burst + 0.15);
}

TEST(Smoothers, ReacquiresAfterTheGateLockedItOut) {
  // For the first 8 s every range reads as if the tag were 3 m further along +x (a
  // consistent, wrong start: the window settles there, confident). From 8 s on the ranges
  // are true, 3 m from the prediction: every one fails the chi-square gate and, with no
  // reset, nothing brings the window back (VO agrees with it). After gate_reset_s (2 s)
  // of an anchor's ranges all gated they go in ungated and the window re-acquires.
  Recording rec = Office();
  const int64_t t0 = rec.uwb.front().t_ns;
  const std::vector<GtSample> gt = eval::GtOfAgent(rec, rec.Agents().front());
  std::map<std::string, Eigen::Vector3d> anchors;
  for (const Anchor& a : rec.anchors) anchors[a.id] = a.p_w_anchor;
  const double tag_z = rec.meta.tag_height_m.value_or(0.0);
  int shifted = 0;
  for (UwbRange& r : rec.uwb) {
    if (r.t_ns >= t0 + 8 * kNsPerSecond) continue;
    Eigen::Vector2d p;
    std::optional<double> z;
    ASSERT_TRUE(eval::InterpolateGt(gt, r.t_ns, 0.1, &p, &z));
    const Eigen::Vector3d tag(p.x(), p.y(), z.value_or(tag_z));
    const Eigen::Vector3d& a = anchors.at(r.anchor);
    const double noise = r.range_m - (tag - a).norm();
    r.range_m = (tag + Eigen::Vector3d(3.0, 0.0, 0.0) - a).norm() + noise;
    ++shifted;
  }
  ASSERT_GT(shifted, 100);
  FactorConfig no_reset = FactorConfig::Default();
  for (auto& [name, params] : no_reset.factors) {
    if (name != "uwb_range") continue;
    params = graph::FactorParams("test", "uwb_range",
                                 {{"sigma_m", "0.1"},
                                  {"loss", "huber"},
                                  {"loss_scale", "1"},
                                  {"gate_chi2", "16"},
                                  {"gate_reset_s", "0"}});
  }
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  SmootherStats stats, stats_no_reset;
  const std::vector<NodeEstimate> reset = RunWindow(inputs, rec, FactorConfig::Default(), &stats);
  const std::vector<NodeEstimate> locked = RunWindow(inputs, rec, no_reset, &stats_no_reset);
  const double after = MedianAfter(reset, rec, 14.0, 1e9);
  const double after_locked = MedianAfter(locked, rec, 14.0, 1e9);
  std::printf(
      "ranges 3 m off until 8 s: median error after 14 s %.3f m with the gate reset (%d gated), "
      "%.3f m without (%d gated)\n",
      after, stats.rejected["uwb_range"], after_locked, stats_no_reset.rejected["uwb_range"]);
  EXPECT_LT(after, 0.3);
  EXPECT_GT(after_locked, 1.0) << "the scenario no longer locks the gate out";
}

TEST(Smoothers, LateDuplicatedAndNonFiniteInputsAreRejected) {
  const Recording rec = Office();
  std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  inputs.resize(60);
  WindowSmoother window(SmootherOptions{}, FactorConfig::Default(), Mounts(rec));
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(window.Update(inputs[i]).has_value());
  EXPECT_FALSE(window.Update(inputs[49]).has_value());  // duplicated
  EXPECT_FALSE(window.Update(inputs[20]).has_value());  // late
  NodeInput bad = inputs[50];
  ASSERT_FALSE(bad.ranges.empty());
  bad.ranges[0].range_m = NAN;
  EXPECT_FALSE(window.Update(bad).has_value());
  for (int i = 50; i < 60; ++i) EXPECT_TRUE(window.Update(inputs[i]).has_value());
  EXPECT_EQ(window.stats().rejected_inputs, 3);
  const std::optional<NodeEstimate> last = window.Newest("a0");
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->t_ns, inputs[59].t_ns);
  EXPECT_TRUE(std::isfinite(last->x) && std::isfinite(last->y));
  // The window holds ~2 s of nodes (15 Hz).
  const std::vector<NodeEstimate> w = window.Window();
  EXPECT_GE(w.size(), 25u);
  EXPECT_LE(w.size(), 35u);
  EXPECT_LE(w.back().t_ns - w.front().t_ns, 2 * kNsPerSecond);
}

TEST(Smoothers, OneRangeAnEpochOnTheRealLibrsfRobot) {
  // libRSF: 4 anchors ranged one at a time, wheel odometry as the VO stream, tag and
  // anchors in one plane. With 0.1 s epochs (no epoch has a multilateration fix) the graph
  // needs no fix: a first node off the anchor, single-range factors, the initialisation
  // guard. By default the epochs follow the stream's rate, a round of the anchors each.
  const std::string src = testing::SharedDataPath("TUC-ProAut+libRSF/datasets/Indoor_UWB");
  if (!testing::SharedDataAvailable("TUC-ProAut+libRSF/datasets/Indoor_UWB"))
    GTEST_SKIP() << src << " absent";
  const Recording rec = io::ImportLibrsf(src, io::ImportOptions{});
  const auto fixes = [](const std::vector<NodeInput>& inputs) {
    int with_fix = 0;
    for (const NodeInput& input : inputs) with_fix += input.fix_xy.has_value();
    return with_fix;
  };
  EXPECT_GT(fixes(BuildNodeInputs(rec)), 50);
  GraphInputOptions single;
  single.epochs.follow_rate = false;
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec, single);
  EXPECT_EQ(fixes(inputs), 0);
  const std::vector<double> batch = Errors(RunBatch(inputs, rec), rec);
  const std::vector<double> window = Errors(RunWindow(inputs, rec), rec);
  std::printf("libRSF robot: batch median %.3f p90 %.3f m, window %.3f / %.3f m\n",
              Quantile(batch, 0.5), Quantile(batch, 0.9), Quantile(window, 0.5),
              Quantile(window, 0.9));
  EXPECT_LT(Quantile(batch, 0.5), 0.15);
  EXPECT_LT(Quantile(window, 0.5), 0.3);
}

// One anchor at a time, 8 ranges a second (libRSF's robot's pace): an epoch of four
// spans half a second, 0.7 m of a walk, with 5 Hz nodes inside it. A range older than
// the previous node is a factor at its own time, on the motion the graph estimates
// between the nodes around it. Compared with every range at its epoch's time, the anchor
// moved by the offset of the multilateration's velocity (the placement before; kept for
// ranges since the previous node), and with the true offsets (the GT's motion): the
// window gains most, the batch is as good as with the true motion.
TEST(Smoothers, RangesOfASlowRoundAreAtTheirOwnTimes) {
  Recording rec = Office("favorable", 4);
  std::vector<UwbRange> thinned;
  for (size_t i = 0; i < rec.uwb.size(); i += 13) thinned.push_back(rec.uwb[i]);
  rec.uwb = thinned;
  rec.meta.uwb_rate_hz = 0.0;  // the epochs from the stream's own rate
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  std::vector<NodeInput> rf_offsets = inputs, true_offsets = inputs;
  const std::vector<GtSample> gt = eval::GtOfAgent(rec, rec.Agents().front());
  int spread = 0;
  for (size_t k = 0; k < inputs.size(); ++k) {
    for (size_t j = 0; j < inputs[k].ranges.size(); ++j) {
      const int64_t dt_ns = inputs[k].ranges[j].dt_ns;
      spread += dt_ns < -SecondsToNs(0.2);
      rf_offsets[k].ranges[j].dt_ns = true_offsets[k].ranges[j].dt_ns = 0;
      Eigen::Vector2d at_range, at_node;
      std::optional<double> z;
      ASSERT_TRUE(eval::InterpolateGt(gt, inputs[k].t_ns + dt_ns, 0.1, &at_range, &z));
      ASSERT_TRUE(eval::InterpolateGt(gt, inputs[k].t_ns, 0.1, &at_node, &z));
      true_offsets[k].ranges[j].offset_w << at_range - at_node, 0.0;
    }
  }
  ASSERT_GT(spread, 100);
  const double own = Quantile(Errors(RunBatch(inputs, rec), rec), 0.5);
  const double moved = Quantile(Errors(RunBatch(rf_offsets, rec), rec), 0.5);
  const double truth = Quantile(Errors(RunBatch(true_offsets, rec), rec), 0.5);
  const double window = Quantile(Errors(RunWindow(inputs, rec), rec), 0.5);
  const double window_moved = Quantile(Errors(RunWindow(rf_offsets, rec), rec), 0.5);
  std::printf(
      "one anchor at a time, 8 Hz: batch median %.3f at the ranges' times, %.3f at the "
      "epochs' (rf's offsets), %.3f with the true offsets; window %.3f / %.3f m\n",
      own, moved, truth, window, window_moved);
  EXPECT_LT(own, 1.15 * truth);
  EXPECT_LT(window, 0.8 * window_moved);
}

// The factor table with uwb_range's noise model set (the shipped settings otherwise).
FactorConfig WithRangeNoise(const std::string& noise_model) {
  FactorConfig config = FactorConfig::Default();
  config.Set("uwb_range", "noise_model", noise_model);
  EXPECT_THROW(config.Set("wheel_odometry", "sigma_m", "1"), DataError);
  return config;
}

// Every range reads 0.3 m long (a device's constant delay) and is 2x noisier than the
// configured sigma: the self-tuned models move to the common bias (e = predicted -
// measured: -0.3) and the scale from the errors at the solution, batch and window, and
// track better than the fixed model that assumes neither (a Student-t finds Gaussian
// tails: its largest dof). auto (the default) finds the configured noise refuted and is
// the Gaussian; on the same recording unmodified it keeps the configured noise: the
// fixed model's estimates exactly.
TEST(Smoothers, SelfTunedRangeNoiseFindsACommonBiasAndTheScale) {
  Recording rec = Office("favorable", 2);
  std::mt19937 rng(9);
  std::normal_distribution<double> extra(0.0, 0.17);  // sqrt(0.2^2 - 0.1^2)
  for (UwbRange& u : rec.uwb) u.range_m += 0.3 + extra(rng);
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  const auto batch = [&](const std::string& model, SmootherStats* stats) {
    return Quantile(Errors(RunBatch(inputs, rec, WithRangeNoise(model), stats), rec), 0.5);
  };
  SmootherStats fixed_stats, gaussian_stats, mixture_stats, window_stats, auto_stats, t_stats;
  const double fixed = batch("fixed", &fixed_stats);
  const double gaussian = batch("gaussian", &gaussian_stats);
  const double mixture = batch("sum_mixture", &mixture_stats);
  const double student = batch("student_t", &t_stats);
  EXPECT_NEAR(batch("auto", &auto_stats), gaussian, 1e-9);
  EXPECT_EQ(auto_stats.tuned, gaussian_stats.tuned);
  const double window_fixed =
      Quantile(Errors(RunWindow(inputs, rec, WithRangeNoise("fixed")), rec), 0.5);
  const double window =
      Quantile(Errors(RunWindow(inputs, rec, WithRangeNoise("gaussian"), &window_stats), rec), 0.5);
  std::printf(
      "biased ranges: batch median fixed %.3f, gaussian %.3f, sum_mixture %.3f, student_t "
      "%.3f (dof %.0f); window fixed %.3f, gaussian %.3f m\n",
      fixed, gaussian, mixture, student, t_stats.tuned.at("uwb_range dof"), window_fixed, window);
  EXPECT_TRUE(fixed_stats.tuned.empty());
  // The positions take up part of the bias at each solve, so the alternation approaches
  // it from 0: -0.24 after 10 rounds, the window -0.18 (it sees its newest errors only).
  EXPECT_NEAR(gaussian_stats.tuned.at("uwb_range k0 mean_m"), -0.27, 0.05);
  EXPECT_NEAR(gaussian_stats.tuned.at("uwb_range k0 sigma_m"), 0.2, 0.06);
  EXPECT_NEAR(window_stats.tuned.at("uwb_range k0 mean_m"), -0.22, 0.07);
  ASSERT_EQ(mixture_stats.tuned.count("uwb_range k1 weight"), 1u);
  EXPECT_LT(gaussian, 0.7 * fixed);
  EXPECT_LT(mixture, 0.7 * fixed);
  EXPECT_LT(student, 0.7 * fixed);
  EXPECT_NEAR(t_stats.tuned.at("uwb_range k0 mean_m"), -0.27, 0.05);
  EXPECT_GE(t_stats.tuned.at("uwb_range dof"), 24.0);  // Gaussian errors: a Gaussian's tails
  EXPECT_LT(window, 0.8 * window_fixed);

  const Recording plain = Office("favorable", 2);
  const std::vector<NodeInput> plain_inputs = BuildNodeInputs(plain);
  std::vector<std::vector<NodeEstimate>> estimates;
  for (const char* model : {"fixed", "auto"}) {
    SmootherStats stats;
    estimates.push_back(RunBatch(plain_inputs, plain, WithRangeNoise(model), &stats));
    EXPECT_TRUE(stats.tuned.empty()) << model;
  }
  ASSERT_EQ(estimates[0].size(), estimates[1].size());
  for (size_t i = 0; i < estimates[0].size(); ++i) {
    EXPECT_NEAR(estimates[0][i].x, estimates[1][i].x, 1e-9);
    EXPECT_NEAR(estimates[0][i].y, estimates[1][i].y, 1e-9);
  }
}

// ---- configuration ---------------------------------------------------------------------

TEST(GraphConfig, CommittedFileLoadsAndMatchesTheDefaults) {
  const GraphConfig file = LoadGraphConfig(SourcePath("config/tracker.yaml"));
  const GraphConfig defaults;
  EXPECT_EQ(file.mode, defaults.mode);
  EXPECT_EQ(file.smoother.lag_s, defaults.smoother.lag_s);
  EXPECT_EQ(file.smoother.max_nodes, defaults.smoother.max_nodes);
  EXPECT_EQ(file.smoother.max_iterations, defaults.smoother.max_iterations);
  EXPECT_EQ(file.smoother.function_tolerance, defaults.smoother.function_tolerance);
  EXPECT_EQ(file.smoother.carry_trust_region, defaults.smoother.carry_trust_region);
  EXPECT_EQ(file.smoother.max_solve_time_s, defaults.smoother.max_solve_time_s);
  EXPECT_EQ(file.smoother.covariance_scale, defaults.smoother.covariance_scale);
  EXPECT_EQ(file.fill_rate_hz, defaults.fill_rate_hz);
  EXPECT_EQ(file.horizon_s, defaults.horizon_s);
  EXPECT_EQ(file.vo_gap_s, defaults.vo_gap_s);
  EXPECT_EQ(file.vo_gap_intervals, defaults.vo_gap_intervals);
  EXPECT_EQ(file.smoother.height_walk_sigma_m, defaults.smoother.height_walk_sigma_m);
  EXPECT_EQ(file.smoother.height_floor_m, defaults.smoother.height_floor_m);
  std::vector<std::string> names, default_names;
  for (const auto& [name, params] : file.factors.factors) names.push_back(name);
  for (const auto& [name, params] : defaults.factors.factors) default_names.push_back(name);
  EXPECT_EQ(names, default_names);
  // Same numbers from both on a recording.
  const Recording rec = Office();
  std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  inputs.resize(100);
  const std::vector<NodeEstimate> a = RunWindow(inputs, rec, file.factors);
  const std::vector<NodeEstimate> b = RunWindow(inputs, rec, defaults.factors);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_DOUBLE_EQ(a[i].x, b[i].x);
    EXPECT_DOUBLE_EQ(a[i].y, b[i].y);
  }
}

TEST(GraphConfig, AResearchFactorJoinsByConfigurationAlone) {
  const Recording rec = Office();
  std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  inputs.resize(150);
  FactorConfig without = FactorConfig::Default();
  const auto is_cv = [](const auto& f) { return f.first == "constant_velocity"; };
  without.factors.erase(std::remove_if(without.factors.begin(), without.factors.end(), is_cv),
                        without.factors.end());
  FactorConfig with = without;
  with.factors.emplace_back("constant_velocity", graph::FactorParams("test", "constant_velocity",
                                                                     {{"sigma_acc_mps2", "0.5"},
                                                                      {"with_odometry", "true"}}));
  SmootherStats stats;
  const std::vector<NodeEstimate> a = RunWindow(inputs, rec, with, &stats);
  const std::vector<NodeEstimate> b = RunWindow(inputs, rec, without);
  EXPECT_EQ(stats.factors["constant_velocity"], 148);  // every node from the third
  ASSERT_EQ(a.size(), b.size());
  double diff = 0.0;
  for (size_t i = 0; i < a.size(); ++i) diff += std::hypot(a[i].x - b[i].x, a[i].y - b[i].y);
  EXPECT_GT(diff / a.size(), 1e-4);  // it really enters the solution
}

}  // namespace
}  // namespace rovar::graph
