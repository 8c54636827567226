// Foundation benchmarks: simulator (ray casting, a whole recording), recording I/O and
// ATE evaluation. Run: build/bench/bench_foundation
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <string>

#include "rovar/eval/metrics.hpp"
#include "rovar/recording.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/sim/wall_map.hpp"
#include "rovar/trackers/vo_tracker.hpp"

namespace {

std::string Source(const std::string& relative) {
  return std::string(ROVAR_SOURCE_DIR) + "/" + relative;
}

const rovar::sim::Environment& Office1() {
  static const rovar::sim::Environment env =
      rovar::sim::LoadEnvironment(Source("config/environments/office-1.yaml"));
  return env;
}

rovar::Recording SimulateOffice1(int agents) {
  rovar::sim::SimOptions options;
  options.agents = agents;
  options.conditions = "practical";
  return rovar::sim::Simulate(
      Office1(), rovar::sim::LoadUwbModelParams(Source("config/sim/uwb_model.yaml")),
      rovar::sim::LoadVoModelParams(Source("config/sim/vo_model.yaml")), options);
}

void BM_WallMapBuild(benchmark::State& state) {
  for (auto _ : state) {
    rovar::sim::WallMap map(Office1());
    benchmark::DoNotOptimize(map.NumOccupiedVoxels());
  }
}
BENCHMARK(BM_WallMapBuild)->Unit(benchmark::kMillisecond);

void BM_WallMapLink(benchmark::State& state) {
  const rovar::sim::WallMap map(Office1());
  const auto anchors = Office1().AnchorsFor("practical");
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector2d lo = Office1().rooms.front().min_xy, hi = Office1().rooms.front().max_xy;
  size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d tag(lo.x() + u(rng) * (hi.x() - lo.x()),
                              lo.y() + u(rng) * (hi.y() - lo.y()), 1.2);
    benchmark::DoNotOptimize(map.Link(tag, anchors[i++ % anchors.size()].p_w_anchor));
  }
}
BENCHMARK(BM_WallMapLink);

void BM_SimulateRecording(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(SimulateOffice1(static_cast<int>(state.range(0))).uwb.size());
  }
}
BENCHMARK(BM_SimulateRecording)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_WriteReadRecording(benchmark::State& state) {
  const rovar::Recording recording = SimulateOffice1(1);
  const std::string dir =
      (std::filesystem::temp_directory_path() / "rovar_bench_recording").string();
  for (auto _ : state) {
    rovar::WriteRecording(recording, dir);
    benchmark::DoNotOptimize(rovar::ReadRecording(dir).uwb.size());
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WriteReadRecording)->Unit(benchmark::kMillisecond);

void BM_VoTrackAndAte(benchmark::State& state) {
  const rovar::Recording recording = SimulateOffice1(1);
  rovar::VoTracker tracker;
  for (auto _ : state) {
    const rovar::Trajectories est = tracker.Track(recording);
    for (const auto& [agent, trajectory] : est) {
      benchmark::DoNotOptimize(
          rovar::eval::ComputeAte(trajectory, rovar::eval::GtOfAgent(recording, agent)).stats);
    }
  }
}
BENCHMARK(BM_VoTrackAndAte)->Unit(benchmark::kMillisecond);

}  // namespace
