// The learned fusion's per-epoch cost (issue 6, the paper's Table 3), on the embedded
// sample recording (data/sample/home-practical-walk, agent a0) with the shipped models:
//
// 1. BM_NetworkStep/bb:0|1: one node through the feature encoder and the network
//    (FusionModel::Step, the LSTM state kept): rovar-net (FusionNet) and bb
//    (BlackBoxNet). Counters: median_ms, p99_ms per step, parameters, model_mb (file).
// 2. BM_RovarUpdate: what `rovar` costs per node online: the FusionNet step and the
//    window update with its learned prior and weights (graph::WindowSmoother::Update).
//    Counters median_ms, p99_ms; paper_ratio = median / 2.61 ms (the paper's fusion step
//    on a desktop; BB there 126.91 ms).
//
// Every step is timed alone (steady_clock, manual time); nodes cycle over the sample's
// (the LSTM state and window restart at the end of the recording, outside the timing).
// Run: build/bench/bench_learned
#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "rovar/graph/graph_config.hpp"
#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/smoother.hpp"
#include "rovar/learned/dataset.hpp"
#include "rovar/learned/fusion_model.hpp"
#include "rovar/learned/runtime.hpp"
#include "rovar/recording.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/rf/rf_features.hpp"
#include "rovar/trackers/learned_trackers.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPaperFusionMs = 2.61;

std::string Source(const std::string& relative) {
  return std::string(ROVAR_SOURCE_DIR) + "/" + relative;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

struct Sample {
  rovar::Recording recording;
  std::vector<rovar::graph::NodeInput> selected, all;  // agent a0's nodes
  std::vector<std::string> anchors;
};

const Sample& LoadSample() {
  static const Sample sample = [] {
    Sample s;
    s.recording = rovar::ReadRecording(Source("data/sample/home-practical-walk"));
    for (const rovar::Anchor& a : s.recording.anchors) s.anchors.push_back(a.id);
    static const rovar::rf::AnchorSelector selector =
        rovar::rf::AnchorSelector::Load(Source("data/models/anchor_selector.yml"));
    rovar::graph::GraphInputOptions options;
    options.select = rovar::rf::SelectWith(selector);
    for (const auto& node : rovar::graph::BuildNodeInputs(s.recording, options)) {
      if (node.agent == "a0") s.selected.push_back(node);
    }
    for (const auto& node : rovar::graph::BuildNodeInputs(s.recording)) {
      if (node.agent == "a0") s.all.push_back(node);
    }
    return s;
  }();
  return sample;
}

void Finish(benchmark::State& state, const std::vector<double>& ms) {
  state.counters["median_ms"] = Quantile(ms, 0.5);
  state.counters["p99_ms"] = Quantile(ms, 0.99);
  state.counters["paper_ratio"] = Quantile(ms, 0.5) / kPaperFusionMs;
}

void BM_NetworkStep(benchmark::State& state) {
  const bool bb = state.range(0) != 0;
  const std::string path = Source(bb ? "data/models/bb_net.pt" : "data/models/fusion_net.pt");
  rovar::learned::FusionModel model = rovar::learned::FusionModel::Load(path);
  const Sample& sample = LoadSample();
  const std::vector<rovar::graph::NodeInput>& nodes = bb ? sample.all : sample.selected;
  std::vector<double> ms;
  size_t next = 0;
  rovar::learned::FeatureEncoder encoder(model.config().Features(), sample.anchors);
  for (auto _ : state) {
    if (next == nodes.size()) {
      state.PauseTiming();
      next = 0;
      model.Reset();
      encoder = rovar::learned::FeatureEncoder(model.config().Features(), sample.anchors);
      state.ResumeTiming();
    }
    const auto start = Clock::now();
    const rovar::learned::FusionOutput out = model.Step(encoder.Encode(nodes[next++]));
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    benchmark::DoNotOptimize(out.xy);
    state.SetIterationTime(seconds);
    ms.push_back(1e3 * seconds);
  }
  Finish(state, ms);
  state.counters["parameters"] = static_cast<double>(model.parameter_count());
  state.counters["model_mb"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
}
BENCHMARK(BM_NetworkStep)
    ->ArgName("bb")
    ->Arg(0)
    ->Arg(1)
    ->Iterations(2000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

void BM_RovarUpdate(benchmark::State& state) {
  const Sample& sample = LoadSample();
  rovar::learned::FusionModel model =
      rovar::learned::FusionModel::Load(Source("data/models/fusion_net.pt"));
  const rovar::graph::GraphConfig config =
      rovar::graph::LoadGraphConfig(Source("config/tracker.yaml"));
  const std::map<std::string, rovar::factors::TagMount> mounts =
      rovar::graph::TagMounts(sample.recording.meta, {"a0"});
  auto window =
      std::make_unique<rovar::graph::WindowSmoother>(config.smoother, config.factors, mounts);
  rovar::learned::FeatureEncoder encoder(model.config().Features(), sample.anchors);
  rovar::LearnedFactorOptions learned;
  std::vector<double> ms;
  size_t next = 0;
  for (auto _ : state) {
    if (next == sample.selected.size()) {
      state.PauseTiming();
      next = 0;
      model.Reset();
      encoder = rovar::learned::FeatureEncoder(model.config().Features(), sample.anchors);
      window =
          std::make_unique<rovar::graph::WindowSmoother>(config.smoother, config.factors, mounts);
      state.ResumeTiming();
    }
    const auto start = Clock::now();
    // The network reads the selected anchors, the graph every range (rovar's default).
    std::vector<rovar::graph::NodeInput> input = {sample.all[next]};
    rovar::WeightUnselected({sample.selected[next]}, learned.unselected_weight, &input);
    const rovar::learned::FusionOutput out = model.Step(encoder.Encode(sample.selected[next]));
    rovar::ApplyLearnedOutputs({out}, model.attention_mean(), learned, &input);
    benchmark::DoNotOptimize(window->Update(input.front()));
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    ++next;
    state.SetIterationTime(seconds);
    ms.push_back(1e3 * seconds);
  }
  Finish(state, ms);
}
BENCHMARK(BM_RovarUpdate)->Iterations(2000)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
