// rovar-net, bb and rovar: a tiny model trained in the test, tracked through the registry.
#include "rovar/trackers/learned_trackers.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/learned/fusion_model.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/trackers/tracker.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

using testing::SourcePath;

#if ROVAR_WITH_TORCH

Recording Simulated(uint64_t seed) {
  const sim::Environment e = sim::LoadEnvironment(SourcePath("config/environments/office-1.yaml"));
  sim::SimOptions options;
  options.conditions = "practical";
  options.seed = seed;
  return sim::Simulate(e, sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml")),
                       sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml")), options);
}

// A small model of `kind`, trained in seconds on two recordings (all anchors).
std::string TrainSmall(const std::string& kind, const testing::TempDir& tmp) {
  learned::FusionNetConfig config;
  config.kind = kind;
  config.anchor_selection = false;
  config.embed = config.lstm_hidden = 16;
  learned::DatasetOptions dataset;
  dataset.features = config.Features();
  std::vector<learned::Sequence> train, validation;
  for (uint64_t seed : {31, 32}) {
    for (auto& s : learned::BuildSequences(Simulated(seed), std::to_string(seed), dataset)) {
      train.push_back(std::move(s));
    }
  }
  validation = learned::BuildSequences(Simulated(33), "33", dataset);
  learned::TrainOptions options;
  options.max_epochs = 4;
  options.l2_warmup_epochs = 2;
  options.sequence_length = 16;
  const learned::FusionModel model = learned::TrainFusion(train, validation, config, options);
  const std::string path = tmp.File(kind + ".pt");
  model.Save(path);
  return path;
}

double Median(const Trajectories& est, const Recording& rec) {
  return eval::ComputeStats(eval::PooledAteErrors(est, rec)).median;
}

TEST(LearnedTrackers, RovarNetBbAndRovarTrackARecording) {
  testing::TempDir tmp;
  const std::string rovar_model = TrainSmall("rovar", tmp);
  const std::string bb_model = TrainSmall("bb", tmp);
  RegisterBuiltinTrackers();
  TrackerRegistry& registry = TrackerRegistry::Instance();
  const Recording rec = Simulated(34);
  const Trajectories net = registry.Create("rovar-net", {{"model", rovar_model}})->Track(rec);
  const Trajectories bb = registry.Create("bb", {{"model", bb_model}})->Track(rec);
  std::unique_ptr<Tracker> rovar = registry.Create("rovar", {{"model", rovar_model}});
  const Trajectories fused = rovar->Track(rec);
  const Trajectories weights_only =
      registry
          .Create("rovar",
                  {{"model", rovar_model}, {"learned_prior", "false"}, {"learned_weights", "true"}})
          ->Track(rec);
  const Trajectories graph = registry.Create("rovar-graph", {{"mode", "online"}})->Track(rec);
  std::printf(
      "tiny models on office-1 seed 34: rovar-net %.3f, bb %.3f, rovar %.3f, rovar "
      "without the prior %.3f, rovar-graph online %.3f m median\n",
      Median(net, rec), Median(bb, rec), Median(fused, rec), Median(weights_only, rec),
      Median(graph, rec));
  for (const Trajectories* t : {&net, &bb, &fused, &weights_only}) {
    ASSERT_EQ(t->size(), 1u);
    EXPECT_GT(t->begin()->second.points.size(), 200u);
  }
  // The graph keeps rovar within reach of rovar-graph even with a barely trained network.
  EXPECT_LT(Median(fused, rec), Median(graph, rec) + 0.1);
  EXPECT_NE(rovar->ReportLines().front().find("learned_prior"), std::string::npos)
      << rovar->ReportLines().front();

  // Attention over time: practical office-1 has a dim corridor and NLoS anchors.
  const std::vector<AttentionPoint> attention =
      AttentionOverTime(rec, LearnedFusion(rovar_model), {});
  ASSERT_GT(attention.size(), 200u);
  int dim = 0, nlos = 0;
  for (const AttentionPoint& p : attention) {
    dim += p.dim ? 1 : 0;
    nlos += p.nlos_share > 0.0 ? 1 : 0;
    ASSERT_GT(p.a_rf, 0.0);
    ASSERT_LT(p.a_rf, 1.0);
    ASSERT_LE(p.nlos_share, 1.0);
  }
  EXPECT_GT(dim, 20);
  EXPECT_GT(nlos, 20);
}

TEST(LearnedTrackers, MismatchedModelsAndSettingsAreErrors) {
  testing::TempDir tmp;
  const std::string rovar_model = TrainSmall("rovar", tmp);
  RegisterBuiltinTrackers();
  TrackerRegistry& registry = TrackerRegistry::Instance();
  EXPECT_THROW(registry.Create("rovar-net"), DataError) << "no model";
  EXPECT_THROW(registry.Create("bb", {{"model", rovar_model}}), DataError) << "wrong kind";
  // Trained on all anchors: running it through the selector would feed other features.
  EXPECT_THROW(
      registry.Create("rovar", {{"model", rovar_model},
                                {"selector", SourcePath("data/models/anchor_selector.yml")}}),
      DataError);
  EXPECT_THROW(registry.Create("rovar", {{"model", rovar_model}, {"learned_prior", "maybe"}}),
               DataError);
  EXPECT_THROW(registry.Create("rovar", {{"model", tmp.File("none.pt")}}), DataError);
}

#else

TEST(LearnedTrackers, SayTheyAreNotBuiltIn) {
  RegisterBuiltinTrackers();
  EXPECT_THROW(TrackerRegistry::Instance().Create("rovar-net", {{"model", "x.pt"}}), DataError);
}

#endif

}  // namespace
}  // namespace rovar
