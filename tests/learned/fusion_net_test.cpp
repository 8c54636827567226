// FusionNet: size, streaming, a tiny training run, save and reload.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/learned/fusion_model.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::learned {
namespace {

using testing::SourcePath;

#if ROVAR_WITH_TORCH

std::vector<Sequence> Simulated(const std::string& env,
                                uint64_t seed,
                                const std::string& path = "") {
  const sim::Environment e = sim::LoadEnvironment(SourcePath("config/environments/" + env));
  sim::SimOptions options;
  options.conditions = "practical";
  options.seed = seed;
  options.path = path;
  const Recording rec =
      sim::Simulate(e, sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml")),
                    sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml")), options);
  return BuildSequences(rec, env + "/" + std::to_string(seed));
}

TEST(FusionNet, DefaultSizeIsWithinThePapersBudget) {
  const FusionModel model;
  std::printf("FusionNet default: %lld parameters\n",
              static_cast<long long>(model.parameter_count()));
  EXPECT_GT(model.parameter_count(), 10000);
  EXPECT_LE(model.parameter_count(), 1200000);  // the paper's 1.2 M
  FusionNetConfig bad;
  bad.lstm_layers = 0;
  EXPECT_THROW(FusionModel{bad}, DataError);
}

TEST(FusionNet, StreamingStepsEqualTheWholeSequence) {
  const std::vector<Sequence> seqs = Simulated("home.yaml", 3);
  ASSERT_EQ(seqs.size(), 1u);
  FusionModel model;
  model.set_normalization(ComputeNormalization(seqs));
  const std::vector<FusionOutput> whole = model.Run(seqs[0]);
  model.Reset();
  FeatureEncoder encoder;
  for (int i = 0; i < 50; ++i) {
    const FusionOutput step = model.Step(encoder.Encode(seqs[0].nodes[i]));
    EXPECT_NEAR(step.xy.x(), whole[i].xy.x(), 1e-4) << i;
    EXPECT_NEAR(step.xy.y(), whole[i].xy.y(), 1e-4) << i;
    EXPECT_NEAR(step.a_rf, whole[i].a_rf, 1e-5) << i;
    EXPECT_GT(step.a_vo, 0.0);
    EXPECT_LT(step.a_vo, 1.0);
    EXPECT_GT(step.cov.determinant(), 0.0);
  }
}

TEST(FusionNet, TinyTrainingLowersTheLossAndTheSavedModelReloadsExactly) {
  std::vector<Sequence> train = Simulated("office-1.yaml", 21);
  for (Sequence& s : Simulated("office-1.yaml", 23)) train.push_back(std::move(s));
  const std::vector<Sequence> validation = Simulated("office-1.yaml", 22);
  FusionNetConfig config;
  config.embed = 16;
  config.lstm_hidden = 16;
  TrainOptions options;
  options.max_epochs = 8;
  options.l2_warmup_epochs = 6;
  options.sequence_length = 16;
  options.batch_size = 8;
  options.learning_rate = 5e-3;
  options.patience = 10;
  TrainReport report;
  const auto start = std::chrono::steady_clock::now();
  FusionModel model = TrainFusion(train, validation, config, options, &report);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(report.epochs.size(), 8u);
  for (const TrainEpoch& e : report.epochs) {
    std::printf("epoch %d: loss %.4f, validation median %.3f m\n", e.epoch, e.train_loss,
                e.validation_median_m);
  }
  std::printf("tiny FusionNet (%lld parameters): %.1f s\n",
              static_cast<long long>(report.parameters), seconds);
  // L2 epochs (1-6): the loss falls; the kept model is the best validation epoch.
  EXPECT_LT(report.epochs[5].train_loss, 0.8 * report.epochs[0].train_loss);
  EXPECT_LT(report.best_validation_median_m, report.epochs[0].validation_median_m + 1e-9);

  testing::TempDir tmp;
  const std::string path = tmp.File("fusion.pt");
  model.Save(path);
  FusionModel loaded = FusionModel::Load(path);
  EXPECT_EQ(loaded.config().embed, 16);
  EXPECT_EQ(loaded.parameter_count(), model.parameter_count());
  const std::vector<FusionOutput> a = model.Run(validation[0]), b = loaded.Run(validation[0]);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].xy, b[i].xy) << i;
    ASSERT_EQ(a[i].cov, b[i].cov) << i;
    ASSERT_EQ(a[i].a_rf, b[i].a_rf) << i;
  }
  // The same seed trains the same model.
  const FusionModel again = TrainFusion(train, validation, config, options);
  EXPECT_EQ(again.Run(validation[0]).back().xy, a.back().xy);
}

// The attention supervision (TrainOptions::attention_supervision) makes the masks follow
// the reliability targets: after a short training a_vo is lower where q_vo is low (and
// a_rf where q_rf is), which the position loss alone does not do. office-1's open_loop
// path: a dim corridor, then a room with every anchor behind concrete.
TEST(FusionNet, SupervisedMasksFollowTheReliabilityTargets) {
  std::vector<Sequence> train = Simulated("office-1.yaml", 21, "open_loop");
  for (Sequence& s : Simulated("office-1.yaml", 23, "open_loop")) train.push_back(std::move(s));
  const std::vector<Sequence> validation = Simulated("office-1.yaml", 22, "open_loop");
  FusionNetConfig config;
  config.embed = 16;
  config.lstm_hidden = 16;
  TrainOptions options;
  options.max_epochs = 10;
  options.l2_warmup_epochs = 10;
  options.sequence_length = 16;
  options.batch_size = 8;
  options.learning_rate = 5e-3;
  options.patience = 10;
  // Mean a over the validation nodes with the lowest / highest quarter of the targets.
  const auto split_means = [&](const FusionModel& model, bool rf) {
    std::vector<std::pair<float, double>> qa;
    for (const Sequence& s : validation) {
      const std::vector<FusionOutput> out = model.Run(s);
      for (int i = 0; i < s.size(); ++i) {
        if (s.has_label[i])
          qa.push_back({rf ? s.q_rf[i] : s.q_vo[i], rf ? out[i].a_rf : out[i].a_vo});
      }
    }
    std::sort(qa.begin(), qa.end());
    double low = 0.0, high = 0.0;
    const size_t quarter = qa.size() / 4;
    for (size_t i = 0; i < quarter; ++i) {
      low += qa[i].second;
      high += qa[qa.size() - 1 - i].second;
    }
    return std::make_pair(low / quarter, high / quarter);
  };
  const FusionModel supervised = TrainFusion(train, validation, config, options);
  options.attention_supervision = 0.0;
  const FusionModel plain = TrainFusion(train, validation, config, options);
  for (const bool rf : {true, false}) {
    const auto [s_low, s_high] = split_means(supervised, rf);
    const auto [p_low, p_high] = split_means(plain, rf);
    std::printf("%s: supervised %.3f (low q) / %.3f (high q), plain %.3f / %.3f\n",
                rf ? "a_rf" : "a_vo", s_low, s_high, p_low, p_high);
    EXPECT_GT(s_high - s_low, 0.06) << (rf ? "a_rf" : "a_vo");
    EXPECT_GT(s_high - s_low, (p_high - p_low) + 0.05) << (rf ? "a_rf" : "a_vo");
  }
  options.attention_supervision = -1.0;
  EXPECT_THROW(TrainFusion(train, validation, config, options), DataError);
}

TEST(FusionNet, TheBlackBoxIsLargerAndRoundTrips) {
  FusionNetConfig bb;
  bb.kind = "bb";
  bb.anchor_selection = false;
  bb.embed = bb.lstm_hidden = 128;
  FusionModel model(bb);
  const FusionModel rovar;
  std::printf("BlackBoxNet: %lld parameters, FusionNet %lld\n",
              static_cast<long long>(model.parameter_count()),
              static_cast<long long>(rovar.parameter_count()));
  EXPECT_GT(model.parameter_count(), 3 * rovar.parameter_count());
  DatasetOptions raw;
  raw.features = bb.Features();
  const sim::Environment e = sim::LoadEnvironment(SourcePath("config/environments/home.yaml"));
  sim::SimOptions options;
  options.seed = 4;
  const Recording rec =
      sim::Simulate(e, sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml")),
                    sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml")), options);
  const std::vector<Sequence> seqs = BuildSequences(rec, "home/4", raw);
  model.set_normalization(ComputeNormalization(seqs));
  testing::TempDir tmp;
  model.Save(tmp.File("bb.pt"));
  const FusionModel loaded = FusionModel::Load(tmp.File("bb.pt"));
  EXPECT_EQ(loaded.config().kind, "bb");
  EXPECT_EQ(loaded.Run(seqs[0]).back().xy, model.Run(seqs[0]).back().xy);
  bb.anchor_selection = true;
  EXPECT_THROW(FusionModel{bb}, DataError) << "the black box takes every anchor";
}

TEST(FusionNet, UnreadableModelFilesNameTheFile) {
  testing::TempDir tmp;
  const std::string path = tmp.File("junk.pt");
  std::ofstream(path) << "not a model";
  try {
    FusionModel::Load(path);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW(FusionModel::Load(tmp.File("missing.pt")), DataError);
}

#else

TEST(FusionNet, SaysItIsNotBuiltIn) {
  try {
    FusionModel model;
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("ROVAR_WITH_TORCH"), std::string::npos) << e.what();
  }
}

#endif

}  // namespace
}  // namespace rovar::learned
