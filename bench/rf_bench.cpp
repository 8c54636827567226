// RF module benchmarks: multilateration per epoch (7 anchors, known tag height), anchor
// selection by the shipped classifier chain (its context features come from a preliminary
// all-anchor fix, rf::AnnotateReadings), and the whole per-epoch pipeline - the issue's
// "selection + multilateration per epoch with 7 anchors" (paper: 1.8 ms on a desktop for
// RF): annotate + select + multilaterate.
// Run: build/bench/bench_rf
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "rovar/rf/anchor_selector.hpp"
#include "rovar/rf/epochs.hpp"
#include "rovar/rf/multilateration.hpp"
#include "rovar/rf/rf_features.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"

namespace {

std::string Source(const std::string& relative) {
  return std::string(ROVAR_SOURCE_DIR) + "/" + relative;
}

// The 7-anchor epochs of a simulated office-1 recording (practical, walking).
struct Epochs {
  std::vector<std::vector<rovar::rf::AnchorReading>> readings;
  std::vector<std::vector<rovar::rf::AnchorReading>> annotated;  // AnnotateReadings run
  double tag_height_m = 1.2;
};

const Epochs& SevenAnchorEpochs() {
  static const Epochs epochs = [] {
    const rovar::sim::Environment env =
        rovar::sim::LoadEnvironment(Source("config/environments/office-1.yaml"));
    rovar::sim::SimOptions options;
    options.conditions = "practical";
    const rovar::Recording rec = rovar::sim::Simulate(
        env, rovar::sim::LoadUwbModelParams(Source("config/sim/uwb_model.yaml")),
        rovar::sim::LoadVoModelParams(Source("config/sim/vo_model.yaml")), options);
    Epochs out;
    out.tag_height_m = rec.meta.tag_height_m.value_or(1.2);
    for (const rovar::rf::RangeEpoch& epoch : rovar::rf::GroupEpochs(rec, "a0")) {
      if (epoch.ranges.size() != 7) continue;
      out.readings.push_back(rovar::rf::BuildAnchorReadings(rec, epoch));
      out.annotated.push_back(out.readings.back());
      rovar::rf::MultilaterationOptions lateration;
      lateration.tag_height_m = out.tag_height_m;
      rovar::rf::AnnotateReadings(&out.annotated.back(), lateration);
    }
    return out;
  }();
  return epochs;
}

const rovar::rf::AnchorSelector& Selector() {
  static const rovar::rf::AnchorSelector selector =
      rovar::rf::AnchorSelector::Load(Source("data/models/anchor_selector.yml"));
  return selector;
}

std::vector<rovar::rf::RangeObs> Ranges(const std::vector<rovar::rf::AnchorReading>& readings,
                                        const std::vector<int>& chosen) {
  std::vector<rovar::rf::RangeObs> ranges;
  for (int i : chosen) ranges.push_back(readings[i].range);
  return ranges;
}

void BM_Multilaterate7(benchmark::State& state) {
  const Epochs& epochs = SevenAnchorEpochs();
  rovar::rf::MultilaterationOptions options;
  options.tag_height_m = epochs.tag_height_m;
  const std::vector<int> all = {0, 1, 2, 3, 4, 5, 6};
  size_t i = 0;
  for (auto _ : state) {
    const auto& readings = epochs.readings[i++ % epochs.readings.size()];
    benchmark::DoNotOptimize(rovar::rf::Multilaterate(Ranges(readings, all), options));
  }
}
BENCHMARK(BM_Multilaterate7)->Unit(benchmark::kMicrosecond);

void BM_Select7(benchmark::State& state) {
  const Epochs& epochs = SevenAnchorEpochs();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(Selector().Select(epochs.annotated[i++ % epochs.annotated.size()]));
  }
}
BENCHMARK(BM_Select7)->Unit(benchmark::kMicrosecond);

void BM_SelectAndMultilaterate7(benchmark::State& state) {
  const Epochs& epochs = SevenAnchorEpochs();
  rovar::rf::MultilaterationOptions options;
  options.tag_height_m = epochs.tag_height_m;
  size_t i = 0;
  for (auto _ : state) {
    std::vector<rovar::rf::AnchorReading> readings = epochs.readings[i++ % epochs.readings.size()];
    rovar::rf::AnnotateReadings(&readings, options);
    benchmark::DoNotOptimize(
        rovar::rf::Multilaterate(Ranges(readings, Selector().Select(readings)), options));
  }
}
BENCHMARK(BM_SelectAndMultilaterate7)->Unit(benchmark::kMicrosecond);

}  // namespace
