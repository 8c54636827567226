// Factor-graph smoother benchmarks (issue 5 "Measured").
//
// 1. BM_WindowUpdate/agents/cov/imu/noise/tr: online per-update latency of
//    graph::WindowSmoother (default options: 2 s lag, iterations to convergence;
//    FactorConfig::Default()), one agent, and three or four agents jointly with inter-agent ranges
//    (one smoother, the agents' inputs interleaved in time); cov:1 the default newest_covariance =
//    true, cov:0 without it and without the initialisation hold (init_max_s = 0; see
//    BM_WindowUpdate): what the newest pose's covariance costs. Warm-up: until the window
//    marginalises, then kWarmupS more (counter warmup_s: the time of the first timed node); then
//    every Update() is timed alone (steady_clock, manual time). Counters (ms): median_ms, p99_ms,
//    max_ms, mean_ms per Update(); for several agents also epoch_median_ms / epoch_p99_ms, the sum
//    of the agents' updates of one UWB epoch; paper_ratio = median_ms / 2.61 ms (the paper's fusion
//    step on a desktop; target median <= 0.5 ms, p99 <= 2 ms); rmse_m of the newest estimates
//    against the truth (a sanity check), window_nodes, gated (ranges rejected by the chi-square
//    gate). imu:1 - UWB + a 200 Hz IMU instead of the VO (the imu factor of FactorConfig::Default;
//    the case). noise:0 - FactorConfig::Default's range noise (auto: sigma_m until the
//    errors refute it; its look at the window's errors included); noise:1 - a mixture estimated
//    (uwb_range noise_model: sum_mixture), its refits included. tr:1 - the default
//    carry_trust_region (each update's Levenberg-Marquardt starts from the trust region
//    the previous one ended with); tr:0 - from Ceres' default radius each time.
//    Counter iterations: the solver's per timed update (its iteration 0 included).
// 2. BM_Batch/minutes/joint/imu/ftol/tr: graph::BatchSmoother on minutes x 3 agents at 15 Hz.
//    joint:0 - one BatchSmoother per agent, each in its own thread (as the tracker runs
//    agents without inter-agent ranges), all three kept alive until the end; joint:1 -
//    one problem with the inter-agent ranges. ftol: SmootherOptions::
//    batch_function_tolerance = 1e-ftol; tr: batch_carry_trust_region (a re-solve's trust
//    region where the solve before ended; 0: Ceres' default). Time = the wall time from the first
//    Update() to the last Estimate() (on a machine with fewer cores than problems, the threads
//    share them); counters build_s, solve_s, ceres_s, thread_s (their sums over the
//    threads), s_per_min (wall), mem_mb, mb_per_min, nodes, factors, outliers, rmse_m,
//    iterations (the solver's, over every solve of every problem).
//    Memory: the node inputs are made before the measurement; then malloc_trim, the
//    process's peak RSS is reset (writing "5" to /proc/self/clear_refs, Linux >= 4.0),
//    VmRSS is read, the case runs, and mem_mb = VmHWM after - VmRSS before (the case's
//    own peak growth). Where the reset is refused (hwm_reset = 0) VmHWM is monotone and
//    process-wide, so mem_mb is only the growth over the earlier cases' peak; the cases
//    are registered in increasing size for that reason.
//
// Inputs are synthetic and deterministic (std::mt19937_64, fixed seeds): agents walk a
// 20 m x 10 m rounded rectangle (corner radius 2 m) at 1.4 m/s, a third of the loop
// apart; 7 anchors at 2.5 m height around it; a node per UWB epoch at 15 Hz with the 7
// ranges (noise 0.1 m), the VO features since the previous node (the true body-frame
// delta plus noise, ~500 keypoints), and in the three-agent joint cases one range per
// agent pair and epoch (noise 0.1 m). Tags at 1.2 m, no lever arm. With the IMU: no
// VO; 200 Hz samples of the true specific force and rate (central differences of the
// loop, 5 ms) with BMI088-grade white noise (sim/imu_model.hpp's densities), level.
// Run: build/bench/bench_graph --benchmark_repetitions=1
#include <benchmark/benchmark.h>
#include <glog/logging.h>
#include <malloc.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "factors/pose2.hpp"
#include "rovar/graph/node_input.hpp"
#include "rovar/graph/smoother.hpp"

namespace {

using rovar::graph::NodeInput;
using Clock = std::chrono::steady_clock;

constexpr double kPaperFusionMs = 2.61;
constexpr double kRateHz = 15.0;
constexpr double kSpeedMps = 1.4;
constexpr double kTagHeightM = 1.2;
constexpr double kRangeSigmaM = 0.1;
constexpr double kVoSigmaXyM = 0.005;     // per interval (~0.093 m travelled)
constexpr double kVoSigmaYawRad = 0.002;  // per interval
constexpr double kWarmupS = 5.0;          // > the 2 s lag
constexpr double kTimedS = 120.0;         // timed updates after the warm-up
constexpr int64_t kTimedEpochs = 1800;    // kTimedS * kRateHz
static_assert(kTimedEpochs == static_cast<int64_t>(kTimedS * kRateHz), "kTimedEpochs");

struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

// The loop: corners (0, 0) - (20, 10), corner radius 2, walked counter-clockwise by arc
// length s (m). Side k (heading k * 90 deg): a straight, then a quarter arc around c_k.
class Loop {
 public:
  double Length() const { return 2.0 * (kW - 2 * kR) + 2.0 * (kH - 2 * kR) + 2.0 * M_PI * kR; }

  Pose2 At(double s) const {
    s = std::fmod(s, Length());
    if (s < 0.0) s += Length();
    const double centres[4][2] = {{kW - kR, kR}, {kW - kR, kH - kR}, {kR, kH - kR}, {kR, kR}};
    const double straight[4] = {kW - 2 * kR, kH - 2 * kR, kW - 2 * kR, kH - 2 * kR};
    const double arc = 0.5 * M_PI * kR;
    for (int k = 0; k < 4; ++k) {
      const double heading = 0.5 * M_PI * k;
      const double cx = centres[k][0], cy = centres[k][1];
      const double c = std::cos(heading), n = std::sin(heading);
      if (s < straight[k]) {
        // The straight ends at c_k + r * (sin h, -cos h).
        const double ex = cx + kR * n, ey = cy - kR * c;
        const double back = straight[k] - s;
        return {ex - back * c, ey - back * n, rovar::factors::NormalizeAngle(heading)};
      }
      s -= straight[k];
      if (s < arc || k == 3) {
        const double phi = std::min(s, arc) / kR;
        const double a = heading - 0.5 * M_PI + phi;
        return {cx + kR * std::cos(a), cy + kR * std::sin(a),
                rovar::factors::NormalizeAngle(heading + phi)};
      }
      s -= arc;
    }
    return {};
  }

 private:
  static constexpr double kW = 20.0, kH = 10.0, kR = 2.0;
};

std::string AgentName(int k) { return "a" + std::to_string(k); }

int64_t EpochTime(int64_t i) { return static_cast<int64_t>(std::llround(i * 1e9 / kRateHz)); }

// The true pose of agent k at t_ns.
Pose2 Truth(int k, int64_t t_ns, int agents) {
  const Loop loop;
  return loop.At(k * loop.Length() / agents + kSpeedMps * static_cast<double>(t_ns) * 1e-9);
}

std::vector<Eigen::Vector3d> Anchors() {
  const double z = 2.5;
  return {{-2.0, -2.0, z}, {10.0, -2.5, z}, {22.0, -2.0, z}, {22.5, 5.0, z},
          {22.0, 12.0, z}, {10.0, 12.5, z}, {-2.0, 12.0, z}};
}

std::map<std::string, rovar::factors::TagMount> Mounts(int agents) {
  std::map<std::string, rovar::factors::TagMount> mounts;
  for (int k = 0; k < agents; ++k) mounts[AgentName(k)].tag_height_m = kTagHeightM;
  return mounts;
}

// Node inputs of `agents` agents over duration_s, merged in time order (per epoch agent
// 0, 1, ...). With peers, agent k's node carries the ranges to the agents j < k (their
// node at the same time is already in the graph), one per pair and epoch. only_agent
// >= 0: that agent's inputs alone (the same numbers as in the merged stream).
// The IMU samples of agent k in (t0_ns, t1_ns] on the 200 Hz grid.
void AddImu(int k, int agents, int64_t t0_ns, int64_t t1_ns, std::mt19937_64& g, NodeInput* in) {
  constexpr int64_t kStepNs = 5'000'000, kHalfNs = 5'000'000;
  std::normal_distribution<double> unit(0.0, 1.0);
  const double gyro_sigma = 2.44e-4 * std::sqrt(200.0), acc_sigma = 1.72e-3 * std::sqrt(200.0);
  for (int64_t t = (t0_ns / kStepNs + 1) * kStepNs; t <= t1_ns; t += kStepNs) {
    const Pose2 a = Truth(k, t - kHalfNs, agents), b = Truth(k, t, agents),
                c = Truth(k, t + kHalfNs, agents);
    const double h = 1e-9 * kHalfNs;
    const double ax = (a.x - 2.0 * b.x + c.x) / (h * h), ay = (a.y - 2.0 * b.y + c.y) / (h * h);
    const double cy = std::cos(b.yaw), sy = std::sin(b.yaw);
    rovar::ImuSample s;
    s.t_ns = t;
    s.agent = in->agent;
    s.acc = Eigen::Vector3d(cy * ax + sy * ay + acc_sigma * unit(g),
                            -sy * ax + cy * ay + acc_sigma * unit(g), 9.81 + acc_sigma * unit(g));
    s.gyro = Eigen::Vector3d(
        gyro_sigma * unit(g), gyro_sigma * unit(g),
        rovar::factors::NormalizeAngle(c.yaw - a.yaw) / (2.0 * h) + gyro_sigma * unit(g));
    in->imu.push_back(s);
  }
}

std::vector<NodeInput> MakeInputs(int agents,
                                  double duration_s,
                                  bool peers,
                                  int only_agent = -1,
                                  uint64_t seed = 20240505,
                                  bool imu = false) {
  const std::vector<Eigen::Vector3d> anchors = Anchors();
  const int64_t epochs = static_cast<int64_t>(duration_s * kRateHz);
  std::vector<NodeInput> out;
  out.reserve(static_cast<size_t>(epochs) * (only_agent >= 0 ? 1 : agents));
  std::vector<std::mt19937_64> rng;
  for (int k = 0; k < agents; ++k) rng.emplace_back(seed + 7919 * k);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> keypoints(450, 550);
  for (int64_t i = 0; i < epochs; ++i) {
    const int64_t t_ns = EpochTime(i);
    for (int k = 0; k < agents; ++k) {
      std::mt19937_64& g = rng[k];
      const Pose2 p = Truth(k, t_ns, agents);
      NodeInput in;
      in.agent = AgentName(k);
      in.t_ns = t_ns;
      for (size_t a = 0; a < anchors.size(); ++a) {
        rovar::rf::RangeObs r;
        r.anchor = "A" + std::to_string(a);
        r.p_w_anchor = anchors[a];
        r.range_m =
            (Eigen::Vector3d(p.x, p.y, kTagHeightM) - anchors[a]).norm() + kRangeSigmaM * unit(g);
        r.sigma_m = kRangeSigmaM;
        in.ranges.push_back(r);
      }
      in.fix_xy = Eigen::Vector2d(p.x + 0.1 * unit(g), p.y + 0.1 * unit(g));
      in.fix_cov = Eigen::Matrix2d::Identity() * 0.01;
      if (imu) AddImu(k, agents, i > 0 ? EpochTime(i - 1) : -1, t_ns, g, &in);
      if (i > 0 && !imu) {
        const int64_t t0 = EpochTime(i - 1);
        const Pose2 q = Truth(k, t0, agents);
        const double c = std::cos(q.yaw), s = std::sin(q.yaw);
        rovar::vo::VoFeatures f;
        f.t0_ns = t0;
        f.t1_ns = t_ns;
        f.valid = true;
        f.reset = false;
        f.dx = c * (p.x - q.x) + s * (p.y - q.y) + kVoSigmaXyM * unit(g);
        f.dy = -s * (p.x - q.x) + c * (p.y - q.y) + kVoSigmaXyM * unit(g);
        f.dyaw = rovar::factors::NormalizeAngle(p.yaw - q.yaw) + kVoSigmaYawRad * unit(g);
        f.r_m = std::hypot(f.dx, f.dy);
        f.direction_rad = std::atan2(f.dy, f.dx);
        f.theta_rad = p.yaw;
        f.keypoints_min = keypoints(g);
        f.keypoints_mean = f.keypoints_min + 30.0;
        f.samples = 2;
        in.vo = f;
      }
      if (peers) {
        for (int j = 0; j < k; ++j) {
          const Pose2 o = Truth(j, t_ns, agents);
          rovar::graph::PeerRange r;
          r.peer = AgentName(j);
          r.t_ns = t_ns;
          r.range_m = std::hypot(p.x - o.x, p.y - o.y) + kRangeSigmaM * unit(g);
          in.peer_ranges.push_back(r);
        }
      }
      if (only_agent < 0 || only_agent == k) out.push_back(std::move(in));
    }
  }
  return out;
}

// Linear interpolation between order statistics (R's type 7). values non-empty.
double Quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const double at = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (at - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

int AgentIndex(const std::string& agent) { return std::stoi(agent.substr(1)); }

// ---- online window -----------------------------------------------------------------

void BM_WindowUpdate(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  const bool peers = agents > 1;
  const bool imu = state.range(2) != 0;
  rovar::graph::SmootherOptions options;
  options.newest_covariance = state.range(1) != 0;
  options.carry_trust_region = state.range(4) != 0;
  // Without the covariance the initialisation hold cannot end by the yaw std, only after
  // init_max_s (30 s); then one agent's 30 s of nodes are marginalised in one burst and
  // with inter-agent ranges that prior fills in over every held node of the others (a
  // dense prior over thousands of variables: the update takes minutes). No hold here.
  if (!options.newest_covariance) options.init_max_s = 0.0;
  const std::vector<NodeInput> inputs =
      MakeInputs(agents, options.init_max_s + options.lag_s + 2 * kWarmupS + kTimedS + 1.0, peers,
                 -1, 20240505, imu);
  rovar::graph::FactorConfig factors = rovar::graph::FactorConfig::Default();
  if (state.range(3) != 0) factors.Set("uwb_range", "noise_model", "sum_mixture");
  rovar::graph::WindowSmoother smoother(options, factors, Mounts(agents));
  // Warm-up: until the window marginalises (the smoother holds an agent's nodes while
  // it initialises), then kWarmupS more.
  size_t next = 0;
  const int64_t warmup_ns = static_cast<int64_t>(kWarmupS * 1e9);
  int64_t steady_ns = -1;  // when marginalisation started
  while (next < inputs.size() &&
         (steady_ns < 0 || inputs[next].t_ns < std::max(warmup_ns, steady_ns + warmup_ns))) {
    smoother.Update(inputs[next++]);
    if (steady_ns < 0 && smoother.stats().marginalised > 0) steady_ns = inputs[next - 1].t_ns;
  }
  CHECK_GE(steady_ns, 0) << "BM_WindowUpdate: the window never marginalised";
  state.counters["warmup_s"] = static_cast<double>(inputs[next].t_ns) * 1e-9;
  const int gated_before = smoother.stats().rejected.count("uwb_range") != 0
                               ? smoother.stats().rejected.at("uwb_range")
                               : 0;
  const int iterations_before = smoother.stats().iterations;

  std::vector<double> update_ms, epoch_ms;
  update_ms.reserve(state.max_iterations);
  double err_sq = 0.0;
  int estimates = 0;
  int64_t epoch_t = -1;
  for (auto _ : state) {
    CHECK_LT(next, inputs.size()) << "BM_WindowUpdate: more iterations than inputs";
    const NodeInput& input = inputs[next++];
    const Clock::time_point start = Clock::now();
    const std::optional<rovar::graph::NodeEstimate> newest = smoother.Update(input);
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    state.SetIterationTime(seconds);
    update_ms.push_back(1e3 * seconds);
    if (input.t_ns != epoch_t) {
      epoch_ms.push_back(0.0);
      epoch_t = input.t_ns;
    }
    epoch_ms.back() += 1e3 * seconds;
    if (newest) {
      const Pose2 truth = Truth(AgentIndex(newest->agent), newest->t_ns, agents);
      err_sq += std::pow(newest->x - truth.x, 2) + std::pow(newest->y - truth.y, 2);
      ++estimates;
    }
  }
  const rovar::graph::SmootherStats& stats = smoother.stats();
  state.counters["median_ms"] = Quantile(update_ms, 0.5);
  state.counters["p99_ms"] = Quantile(update_ms, 0.99);
  state.counters["max_ms"] = *std::max_element(update_ms.begin(), update_ms.end());
  state.counters["mean_ms"] = Mean(update_ms);
  state.counters["paper_ratio"] = Quantile(update_ms, 0.5) / kPaperFusionMs;
  if (agents > 1) {
    state.counters["epoch_median_ms"] = Quantile(epoch_ms, 0.5);
    state.counters["epoch_p99_ms"] = Quantile(epoch_ms, 0.99);
    state.counters["epoch_paper_ratio"] = Quantile(epoch_ms, 0.5) / kPaperFusionMs;
  }
  state.counters["rmse_m"] = std::sqrt(err_sq / std::max(estimates, 1));
  state.counters["window_nodes"] = stats.nodes - stats.marginalised;
  state.counters["gated"] =
      (stats.rejected.count("uwb_range") != 0 ? stats.rejected.at("uwb_range") : 0) - gated_before;
  state.counters["unusable_solves"] = stats.unusable_solves;
  state.counters["iterations"] =
      static_cast<double>(stats.iterations - iterations_before) / update_ms.size();
}
// One update per iteration: kTimedS of 15 Hz epochs (x 3 agents); cov: newest_covariance.
BENCHMARK(BM_WindowUpdate)
    ->ArgNames({"agents", "cov", "imu", "noise", "tr"})
    ->Args({1, 1, 0, 0, 1})
    ->Args({1, 1, 0, 0, 0})
    ->Args({1, 0, 0, 0, 1})
    ->Args({1, 1, 1, 0, 1})
    ->Args({1, 1, 1, 0, 0})
    ->Args({1, 1, 0, 1, 1})
    ->Iterations(kTimedEpochs)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WindowUpdate)
    ->ArgNames({"agents", "cov", "imu", "noise", "tr"})
    ->Args({3, 1, 0, 0, 1})
    ->Args({3, 1, 0, 0, 0})
    ->Args({3, 0, 0, 0, 1})
    ->Iterations(3 * kTimedEpochs)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
// Four agents with inter-agent ranges (issue 14 item 7: p99 <= 10 ms an update).
BENCHMARK(BM_WindowUpdate)
    ->ArgNames({"agents", "cov", "imu", "noise", "tr"})
    ->Args({4, 1, 0, 0, 1})
    ->Args({4, 1, 0, 0, 0})
    ->Iterations(4 * kTimedEpochs)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// ---- batch -------------------------------------------------------------------------

// A field of /proc/self/status ("VmRSS", "VmHWM") in MB; -1 when unreadable.
double StatusMb(const std::string& field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.compare(0, field.size() + 1, field + ":") == 0) {
      return std::stod(line.substr(field.size() + 1)) / 1024.0;  // kB
    }
  }
  return -1.0;
}

// Resets the process's peak RSS to the current RSS; false when the kernel refuses.
bool ResetPeakRss() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.flush();
  return static_cast<bool>(clear);
}

// One smoother's figures (BM_Batch): the time to build and to solve, what it made.
struct BatchRun {
  double build_s = 0.0, solve_s = 0.0, ceres_s = 0.0, err_sq = 0.0;
  int nodes = 0, factors = 0, outliers = 0, estimates = 0, iterations = 0;
};

std::unique_ptr<rovar::graph::BatchSmoother> RunBatch(const rovar::graph::SmootherOptions& options,
                                                      const std::vector<NodeInput>& stream,
                                                      int agents,
                                                      BatchRun* run) {
  auto smoother = std::make_unique<rovar::graph::BatchSmoother>(
      options, rovar::graph::FactorConfig::Default(), Mounts(agents));
  const Clock::time_point t0 = Clock::now();
  for (const NodeInput& input : stream) smoother->Update(input);
  const Clock::time_point t1 = Clock::now();
  const std::vector<rovar::graph::NodeEstimate> estimate = smoother->Estimate();
  run->build_s = std::chrono::duration<double>(t1 - t0).count();
  run->solve_s = std::chrono::duration<double>(Clock::now() - t1).count();
  run->ceres_s = smoother->last_solve_s();
  for (const rovar::graph::NodeEstimate& e : estimate) {
    const Pose2 truth = Truth(AgentIndex(e.agent), e.t_ns, agents);
    run->err_sq += std::pow(e.x - truth.x, 2) + std::pow(e.y - truth.y, 2);
    ++run->estimates;
  }
  const rovar::graph::SmootherStats& stats = smoother->stats();
  run->nodes = stats.nodes;
  run->iterations = stats.iterations;
  for (const auto& [type, n] : stats.factors) run->factors += n;
  for (const auto& [type, n] : stats.rejected) run->outliers += n;
  return smoother;
}

void BM_Batch(benchmark::State& state) {
  const int agents = 3;
  const double minutes = static_cast<double>(state.range(0));
  const bool joint = state.range(1) != 0;
  const bool imu = state.range(2) != 0;
  // One input stream per problem (made before the measurement).
  std::vector<std::vector<NodeInput>> streams;
  if (joint) {
    streams.push_back(MakeInputs(agents, 60.0 * minutes, true, -1, 20240505, imu));
  } else {
    for (int k = 0; k < agents; ++k)
      streams.push_back(MakeInputs(agents, 60.0 * minutes, false, k, 20240505, imu));
  }
  rovar::graph::SmootherOptions options;  // batch: 50 iterations, no covariances, 1 thread
  options.batch_function_tolerance = std::pow(10.0, -static_cast<double>(state.range(3)));
  options.batch_carry_trust_region = state.range(4) != 0;

  for (auto _ : state) {
    malloc_trim(0);
    const bool reset = ResetPeakRss();
    const double rss_before = StatusMb("VmRSS");
    const double hwm_before = StatusMb("VmHWM");
    std::vector<BatchRun> runs(streams.size());
    const Clock::time_point start = Clock::now();
    {
      // A thread per problem, as the tracker runs its agent groups.
      std::vector<std::unique_ptr<rovar::graph::BatchSmoother>> smoothers(streams.size());
      std::vector<std::thread> threads;
      for (size_t k = 0; k < streams.size(); ++k) {
        threads.emplace_back(
            [&, k] { smoothers[k] = RunBatch(options, streams[k], agents, &runs[k]); });
      }
      for (std::thread& thread : threads) thread.join();
      state.SetIterationTime(std::chrono::duration<double>(Clock::now() - start).count());
      const double hwm_after = StatusMb("VmHWM");
      state.counters["mem_mb"] = hwm_after - (reset ? rss_before : hwm_before);
      state.counters["mb_per_min"] = state.counters["mem_mb"] / minutes;
    }  // the smoothers are freed here, outside the timed part's figures
    BatchRun sum;
    for (const BatchRun& run : runs) {
      sum.build_s += run.build_s;
      sum.solve_s += run.solve_s;
      sum.ceres_s += run.ceres_s;
      sum.err_sq += run.err_sq;
      sum.nodes += run.nodes;
      sum.factors += run.factors;
      sum.outliers += run.outliers;
      sum.estimates += run.estimates;
      sum.iterations += run.iterations;
    }
    state.counters["hwm_reset"] = reset ? 1 : 0;
    state.counters["build_s"] = sum.build_s;  // summed over the problems' threads
    state.counters["solve_s"] = sum.solve_s;
    state.counters["ceres_s"] = sum.ceres_s;  // BatchSmoother::last_solve_s (solve + outliers)
    state.counters["thread_s"] = sum.build_s + sum.solve_s;
    state.counters["s_per_min"] =
        std::chrono::duration<double>(Clock::now() - start).count() / minutes;
    state.counters["nodes"] = sum.nodes;
    state.counters["factors"] = sum.factors;
    state.counters["iterations"] = sum.iterations;  // summed over the problems' solves
    state.counters["outliers"] = sum.outliers;
    state.counters["rmse_m"] = std::sqrt(sum.err_sq / std::max(sum.estimates, 1));
  }
}
// Increasing size (see the file comment on VmHWM); ftol: batch_function_tolerance 1e-ftol
// (8 the default; 6 Ceres' default); tr: batch_carry_trust_region (1 the default).
BENCHMARK(BM_Batch)
    ->ArgNames({"minutes", "joint", "imu", "ftol", "tr"})
    ->Args({1, 0, 0, 8, 1})
    ->Args({1, 1, 0, 8, 1})
    ->Args({1, 0, 1, 8, 1})
    ->Args({10, 0, 0, 8, 1})
    ->Args({10, 1, 0, 8, 1})
    ->Args({10, 0, 1, 8, 1})
    ->Args({10, 0, 1, 8, 0})
    ->Args({10, 0, 1, 6, 1})
    ->Args({60, 0, 0, 8, 1})
    ->Args({60, 0, 1, 8, 1})
    ->Args({60, 0, 1, 8, 0})
    ->Args({60, 0, 1, 6, 1})
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kSecond);

}  // namespace
