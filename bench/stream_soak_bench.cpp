// Soak benchmark of the online path `rovar stream` runs (graph::OnlineInputs into
// graph::AgentWindows, latencies into eval::QuantileSketch), over hours of measurement
// time: memory must stay flat however long it runs (issue 13).
//
// BM_StreamSoak/hours: one agent walks a circle (radius 4 m) at 1.4 m/s among 7 anchors
// (2.5 m up) spread over 20 m x 12 m; a UWB epoch of 7 ranges (noise 0.1 m) every 1/15 s and a VO
// pose at 30 Hz (the true pose plus a slow drift, 500 keypoints), pushed in time order as the
// stream's lines would be, with one line in 500 a late duplicate (rejected and counted).
// Counters: rss_start_mb (after the first simulated minute: the window and the sketches
// are warm), rss_end_mb, rss_growth_pct, lines_per_s (throughput, wall clock),
// update_p50_ms / update_p99_ms (per window update), estimates, rejected.
// Run: build/bench/bench_stream_soak --benchmark_filter='BM_StreamSoak/1/'
//      build/bench/bench_stream_soak --benchmark_filter='BM_StreamSoak/10/'   (~10x longer)
#include <benchmark/benchmark.h>
#include <glog/logging.h>
#include <malloc.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "rovar/eval/quantile_sketch.hpp"
#include "rovar/graph/online_inputs.hpp"
#include "rovar/graph/smoother.hpp"

namespace {

using namespace rovar;

double RssMb() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1e6;
}

// Position and heading at distance s along a circle of radius 4 m about (10, 5).
Eigen::Vector3d PathPose(double s) {
  const double radius = 4.0, angle = s / radius;
  return {10.0 + radius * std::cos(angle), 5.0 + radius * std::sin(angle), angle + M_PI / 2};
}

void BM_StreamSoak(benchmark::State& state) {
  FLAGS_minloglevel = 2;
  const double hours = static_cast<double>(state.range(0));
  std::vector<Anchor> anchors;
  const double xs[7] = {0, 10, 20, 20, 10, 0, 5}, ys[7] = {0, -1, 0, 10, 11, 10, 5};
  for (int i = 0; i < 7; ++i) anchors.push_back({"A" + std::to_string(i), {xs[i], ys[i], 2.5}});
  for (auto _ : state) {
    RecordingMeta meta;
    meta.tag_height_m = 1.2;
    meta.agents = {"a0"};
    graph::OnlineInputs inputs(anchors, graph::OnlineInputSettings::FromMeta(meta));
    graph::AgentWindows windows({}, graph::FactorConfig::Default(), graph::TagMounts(meta, {"a0"}),
                                false);
    eval::QuantileSketch update_ms;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 0.1), drift(0.0, 0.002);
    const int64_t end_ns = static_cast<int64_t>(hours * 3600.0 * 1e9);
    const int64_t epoch_ns = 66'666'667, vo_ns = 33'333'333;
    int64_t t_epoch = 0, t_vo = 0, lines = 0, estimates = 0;
    double vo_error_x = 0.0, vo_error_y = 0.0, rss_start = 0.0;
    const auto wall_start = std::chrono::steady_clock::now();
    const auto update = [&] {
      for (const graph::NodeInput& node : inputs.Pop()) {
        const auto start = std::chrono::steady_clock::now();
        if (windows.Update(node)) ++estimates;
        update_ms.Add(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count());
      }
    };
    while (t_epoch < end_ns || t_vo < end_ns) {
      if (t_vo <= t_epoch) {
        const Eigen::Vector3d p = PathPose(1.4 * NsToSeconds(t_vo));
        vo_error_x += drift(rng);
        vo_error_y += drift(rng);
        VoSample s{t_vo, "a0", p.x() + vo_error_x, p.y() + vo_error_y, p.z(), 500, std::nullopt};
        inputs.Push(s);
        if (++lines % 500 == 0) inputs.Push(s);  // a duplicate: rejected, counted
        t_vo += vo_ns;
      } else {
        for (size_t i = 0; i < anchors.size(); ++i) {
          const int64_t t = t_epoch + static_cast<int64_t>(i) * 1'000'000;
          const Eigen::Vector3d p = PathPose(1.4 * NsToSeconds(t));
          const double range =
              (anchors[i].p_w_anchor - Eigen::Vector3d(p.x(), p.y(), 1.2)).norm() + noise(rng);
          UwbRange r;
          r.t_ns = t;
          r.agent = "a0";
          r.anchor = anchors[i].id;
          r.range_m = range;
          inputs.Push(r);
          ++lines;
        }
        t_epoch += epoch_ns;
      }
      update();
      if (rss_start == 0.0 && t_vo > 60 * kNsPerSecond) {
        malloc_trim(0);
        rss_start = RssMb();
      }
    }
    inputs.Finish();
    update();
    malloc_trim(0);
    const double rss_end = RssMb();
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    state.counters["rss_start_mb"] = rss_start;
    state.counters["rss_end_mb"] = rss_end;
    state.counters["rss_growth_pct"] = 100.0 * (rss_end - rss_start) / rss_start;
    state.counters["lines_per_s"] = static_cast<double>(lines) / wall_s;
    state.counters["update_p50_ms"] = update_ms.Quantile(50);
    state.counters["update_p99_ms"] = update_ms.Quantile(99);
    state.counters["estimates"] = static_cast<double>(estimates);
    state.counters["rejected"] = inputs.report().Rejected();
  }
}
BENCHMARK(BM_StreamSoak)->Arg(1)->Arg(10)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
