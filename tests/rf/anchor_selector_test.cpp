#include "rovar/rf/anchor_selector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/recording.hpp"
#include "rovar/rf/selector_training.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/sim/uwb_model.hpp"
#include "rovar/sim/vo_model.hpp"
#include "rovar/sim/wall_map.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::rf {
namespace {

using rovar::testing::ReadFile;
using rovar::testing::SourcePath;
using rovar::testing::TempDir;
using rovar::testing::WriteFile;

// A synthetic selection problem with a known best subset: 5..7 of 8 anchors around a
// 20 m x 14 m floor are heard; exactly K = 3 of them are in LoS (a few cm of noise,
// strong rx power, rx - fp of 1..3 dB), the others are NLoS (a 1..3 m positive bias,
// weaker rx, rx - fp of 8..14 dB). The best set is the LoS one. Readings are shuffled.
std::vector<SelectorSample> Synthetic(int n, uint64_t seed, int min_heard = 5, int max_heard = 7) {
  const std::vector<Eigen::Vector3d> anchors = {
      {0.0, 0.0, 2.4},   {10.0, 0.0, 2.5},  {20.0, 0.0, 2.4}, {20.0, 7.0, 2.3},
      {20.0, 14.0, 2.4}, {10.0, 14.0, 2.5}, {0.0, 14.0, 2.4}, {0.0, 7.0, 2.3}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(1.0, 19.0), uy(1.0, 13.0), u01(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<SelectorSample> out;
  for (int s = 0; s < n; ++s) {
    const Eigen::Vector3d tag(ux(rng), uy(rng), 1.2);
    std::vector<int> ids(anchors.size());
    for (size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
    std::shuffle(ids.begin(), ids.end(), rng);
    const int heard = min_heard + static_cast<int>(rng() % (max_heard - min_heard + 1));
    ids.resize(heard);
    SelectorSample sample;
    for (int h = 0; h < heard; ++h) {
      const bool los = h < 3;  // ids are shuffled: the first three are the LoS ones
      const double d = (anchors[ids[h]] - tag).norm();
      AnchorReading r;
      r.range.anchor = "A" + std::to_string(ids[h]);
      r.range.p_w_anchor = anchors[ids[h]];
      r.range.range_m = d + 0.05 * noise(rng) + (los ? 0.0 : 1.0 + 2.0 * u01(rng));
      const double rx = -60.0 - 20.0 * std::log10(d) - (los ? 0.0 : 8.0) + 2.0 * noise(rng);
      r.rx_power_dbm = rx;
      r.fp_power_dbm = rx - (los ? 1.0 + 2.0 * u01(rng) : 8.0 + 6.0 * u01(rng));
      sample.readings.push_back(r);
    }
    // Shuffle the readings; the best subset is where the LoS ones land.
    std::vector<int> perm(heard);
    for (int i = 0; i < heard; ++i) perm[i] = i;
    std::shuffle(perm.begin(), perm.end(), rng);
    SelectorSample shuffled;
    for (int i = 0; i < heard; ++i) {
      shuffled.readings.push_back(sample.readings[perm[i]]);
      if (perm[i] < 3) shuffled.best_subset.push_back(i);
    }
    out.push_back(shuffled);
  }
  return out;
}

std::vector<SelectorSample> WithoutPower(std::vector<SelectorSample> samples) {
  for (SelectorSample& s : samples) {
    for (AnchorReading& r : s.readings) {
      r.rx_power_dbm.reset();
      r.fp_power_dbm.reset();
    }
  }
  return samples;
}

AnchorSelectorOptions Options(const std::string& model) {
  AnchorSelectorOptions options;
  options.model = model;
  return options;
}

void ExpectValidSelection(const std::vector<int>& selected, int k, int heard) {
  ASSERT_EQ(static_cast<int>(selected.size()), std::min(k, heard));
  const std::set<int> unique(selected.begin(), selected.end());
  EXPECT_EQ(unique.size(), selected.size());
  for (int i : selected) {
    EXPECT_GE(i, 0);
    EXPECT_LT(i, heard);
  }
}

// One trained selector per model kind, shared by the tests below (training is the slow
// part; each is trained once per test process).
class AnchorSelectorKindTest : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() {
    train_ = new std::vector<SelectorSample>(Synthetic(400, 1));
    test_ = new std::vector<SelectorSample>(Synthetic(300, 2));
    selectors_ = new std::map<std::string, AnchorSelector>();
    reports_ = new std::map<std::string, SelectorTrainReport>();
  }
  static void TearDownTestSuite() {
    delete train_;
    delete test_;
    delete selectors_;
    delete reports_;
  }
  static const AnchorSelector& Trained(const std::string& model) {
    auto it = selectors_->find(model);
    if (it == selectors_->end()) {
      SelectorTrainReport report;
      it =
          selectors_->emplace(model, AnchorSelector::Train(*train_, Options(model), &report)).first;
      (*reports_)[model] = report;
    }
    return it->second;
  }
  static std::vector<SelectorSample>* train_;
  static std::vector<SelectorSample>* test_;
  static std::map<std::string, AnchorSelector>* selectors_;
  static std::map<std::string, SelectorTrainReport>* reports_;
};
std::vector<SelectorSample>* AnchorSelectorKindTest::train_ = nullptr;
std::vector<SelectorSample>* AnchorSelectorKindTest::test_ = nullptr;
std::map<std::string, AnchorSelector>* AnchorSelectorKindTest::selectors_ = nullptr;
std::map<std::string, SelectorTrainReport>* AnchorSelectorKindTest::reports_ = nullptr;

TEST_P(AnchorSelectorKindTest, SelectsTheLosAnchorsOnHeldOutSamples) {
  const AnchorSelector& selector = Trained(GetParam());
  const SelectorTrainReport& report = (*reports_)[GetParam()];
  ASSERT_TRUE(selector.trained());
  EXPECT_EQ(selector.k(), 3);
  EXPECT_TRUE(selector.uses_power());
  EXPECT_TRUE(report.uses_power);
  EXPECT_EQ(report.model, selector.model());
  if (GetParam() != "auto") {
    EXPECT_EQ(report.model, GetParam());
  }
  EXPECT_GT(report.train_samples, 0);
  EXPECT_GT(report.validation_samples, 0);
  EXPECT_FALSE(report.validation_accuracy.empty());
  EXPECT_EQ(report.validation_accuracy.size(), report.validation_per_anchor_accuracy.size());
  EXPECT_FALSE(report.hyperparameters.empty());

  const SelectionAccuracyReport acc = SelectionAccuracy(selector, *test_);
  EXPECT_EQ(acc.samples, 300);
  EXPECT_GE(acc.subset_accuracy, 0.9) << GetParam();
  EXPECT_GE(acc.per_anchor_accuracy, 0.95) << GetParam();
  for (const SelectorSample& s : *test_) {
    ExpectValidSelection(selector.Select(s.readings), 3, static_cast<int>(s.readings.size()));
  }
  std::printf("[ %s ] held-out subset accuracy %.3f, per-anchor %.3f, %s, trained in %.2f s\n",
              GetParam().c_str(), acc.subset_accuracy, acc.per_anchor_accuracy,
              report.hyperparameters.c_str(), report.train_seconds);
}

using AnchorSelectorSaveLoadTest = AnchorSelectorKindTest;

TEST_P(AnchorSelectorSaveLoadTest, SelectsIdentically) {
  const AnchorSelector& selector = Trained(GetParam());
  TempDir dir;
  const std::string path = dir.File("selector.yaml");
  selector.Save(path);
  const AnchorSelector loaded = AnchorSelector::Load(path);
  ASSERT_TRUE(loaded.trained());
  EXPECT_EQ(loaded.k(), selector.k());
  EXPECT_EQ(loaded.model(), selector.model());
  EXPECT_EQ(loaded.uses_power(), selector.uses_power());
  const std::vector<SelectorSample> probe = Synthetic(200, 3, 1, 8);
  const std::vector<SelectorSample> probe_no_power = WithoutPower(probe);
  for (size_t i = 0; i < probe.size(); ++i) {
    EXPECT_EQ(loaded.Select(probe[i].readings), selector.Select(probe[i].readings)) << i;
    // The range-only chain travels in the file too.
    EXPECT_EQ(loaded.Select(probe_no_power[i].readings),
              selector.Select(probe_no_power[i].readings))
        << i;
  }
  // Saving the loaded model gives the same file.
  const std::string again = dir.File("again.yaml");
  loaded.Save(again);
  EXPECT_EQ(ReadFile(again), ReadFile(path));
}

INSTANTIATE_TEST_SUITE_P(Models,
                         AnchorSelectorKindTest,
                         ::testing::Values("svm", "logreg", "rtrees", "auto"));
// "auto" keeps one of these, so its file is one of theirs.
INSTANTIATE_TEST_SUITE_P(Models,
                         AnchorSelectorSaveLoadTest,
                         ::testing::Values("svm", "logreg", "rtrees"));

TEST(AnchorSelectorTest, OptionsIsValid) {
  std::string error;
  EXPECT_TRUE(AnchorSelectorOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(error.empty());
  auto invalid = [](auto edit) {
    AnchorSelectorOptions o;
    edit(o);
    std::string why;
    const bool ok = o.IsValid(&why);
    EXPECT_FALSE(why.empty());
    return !ok;
  };
  EXPECT_TRUE(invalid([](AnchorSelectorOptions& o) { o.k = 0; }));
  EXPECT_TRUE(invalid([](AnchorSelectorOptions& o) { o.k = 9; }));
  EXPECT_TRUE(invalid([](AnchorSelectorOptions& o) { o.model = "knn"; }));
  EXPECT_TRUE(invalid([](AnchorSelectorOptions& o) { o.validation_fraction = 0.0; }));
  EXPECT_TRUE(invalid([](AnchorSelectorOptions& o) { o.validation_fraction = 1.0; }));
  EXPECT_TRUE(invalid([](AnchorSelectorOptions& o) { o.validation_fraction = std::nan(""); }));
  EXPECT_TRUE(invalid([](AnchorSelectorOptions& o) { o.max_slots = 0; }));
  EXPECT_TRUE(invalid([](AnchorSelectorOptions& o) { o.max_slots = 17; }));
  EXPECT_TRUE(invalid([](AnchorSelectorOptions& o) { o.max_train_samples = 5; }));
  for (const char* model : {"svm", "logreg", "rtrees", "auto"}) {
    AnchorSelectorOptions o;
    o.model = model;
    EXPECT_TRUE(o.IsValid(nullptr)) << model;
  }
  // Train rejects invalid options and too few samples with DataError.
  AnchorSelectorOptions bad;
  bad.k = 0;
  EXPECT_THROW(AnchorSelector::Train(Synthetic(50, 9), bad), DataError);
  EXPECT_THROW(AnchorSelector::Train(Synthetic(5, 9), AnchorSelectorOptions{}), DataError);
  std::vector<SelectorSample> broken = Synthetic(50, 9);
  broken[7].best_subset.push_back(99);
  EXPECT_THROW(AnchorSelector::Train(broken, AnchorSelectorOptions{}), DataError);
}

TEST(AnchorSelectorTest, LabelOptionsIsValid) {
  std::string error;
  EXPECT_TRUE(SelectorLabelOptions{}.IsValid(&error)) << error;
  SelectorLabelOptions o;
  o.k = 0;
  EXPECT_FALSE(o.IsValid(&error));
  o = SelectorLabelOptions{};
  o.epoch_window_s = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  o = SelectorLabelOptions{};
  o.max_anchors = 2;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THROW(BuildSelectorSamples(Recording{}, o), DataError);
}

TEST(AnchorSelectorTest, AlwaysKWhenKHeardFewerWhenFewer) {
  AnchorSelectorOptions options = Options("logreg");
  const AnchorSelector selector = AnchorSelector::Train(Synthetic(300, 4), options);
  // 1..8 heard, and more than max_slots heard (only the nearest 8 can be selected).
  for (const SelectorSample& s : Synthetic(200, 5, 1, 8)) {
    ExpectValidSelection(selector.Select(s.readings), 3, static_cast<int>(s.readings.size()));
  }
  EXPECT_TRUE(selector.Select({}).empty());
  std::vector<AnchorReading> many = Synthetic(1, 6, 8, 8)[0].readings;
  for (int extra = 0; extra < 4; ++extra) {
    AnchorReading far = many[extra];
    far.range.anchor = "far" + std::to_string(extra);
    far.range.range_m = 100.0 + extra;
    many.push_back(far);
  }
  const std::vector<int> selected = selector.Select(many);
  ExpectValidSelection(selected, 3, static_cast<int>(many.size()));
  for (int i : selected) EXPECT_LT(i, 8) << "a reading beyond the 8 nearest was selected";
  // K = 5 is honoured as well.
  options.k = 5;
  std::vector<SelectorSample> k5 = Synthetic(200, 7, 5, 8);
  for (SelectorSample& s : k5) {
    // Label the 5 nearest by measured range as best: any consistent rule will do here.
    std::vector<int> order(s.readings.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return s.readings[a].range.range_m < s.readings[b].range.range_m;
    });
    s.best_subset.assign(order.begin(), order.begin() + 5);
  }
  const AnchorSelector five = AnchorSelector::Train(k5, options);
  EXPECT_EQ(five.k(), 5);
  for (const SelectorSample& s : Synthetic(50, 8, 1, 8)) {
    ExpectValidSelection(five.Select(s.readings), 5, static_cast<int>(s.readings.size()));
  }
}

TEST(AnchorSelectorTest, RangeOnlyWhenPowerIsAbsent) {
  SelectorTrainReport report;
  const AnchorSelector selector =
      AnchorSelector::Train(WithoutPower(Synthetic(300, 10)), Options("logreg"), &report);
  EXPECT_FALSE(report.uses_power);
  EXPECT_FALSE(selector.uses_power());
  EXPECT_NE(report.note.find("range-only"), std::string::npos) << report.note;
  EXPECT_NE(report.note.find("no rx_power"), std::string::npos) << report.note;
  // A range-only model ignores power when it is there, and never reports a fallback.
  for (const SelectorSample& s : Synthetic(50, 11)) {
    ExpectValidSelection(selector.Select(s.readings), 3, static_cast<int>(s.readings.size()));
  }
  EXPECT_FALSE(selector.uses_power_fallback());
}

TEST(AnchorSelectorTest, RangeOnlyWhenPowerIsOffScaleOrSwitchedOff) {
  std::vector<SelectorSample> off_scale = Synthetic(300, 12);
  for (SelectorSample& s : off_scale) {
    for (AnchorReading& r : s.readings) *r.rx_power_dbm += 60.0;  // e.g. a raw RSSI scale
  }
  SelectorTrainReport report;
  AnchorSelector::Train(off_scale, Options("logreg"), &report);
  EXPECT_FALSE(report.uses_power);
  EXPECT_NE(report.note.find("DW1000 dBm scale"), std::string::npos) << report.note;

  AnchorSelectorOptions options = Options("logreg");
  options.use_power = false;
  AnchorSelector::Train(Synthetic(300, 12), options, &report);
  EXPECT_FALSE(report.uses_power);
  EXPECT_NE(report.note.find("use_power is off"), std::string::npos) << report.note;
}

TEST(AnchorSelectorTest, PowerModelFallsBackToRangeOnlyChain) {
  SelectorTrainReport report;
  const AnchorSelector selector =
      AnchorSelector::Train(Synthetic(300, 13), Options("logreg"), &report);
  ASSERT_TRUE(selector.uses_power());
  EXPECT_NE(report.note.find("range-only chain"), std::string::npos) << report.note;
  EXPECT_FALSE(selector.uses_power_fallback());
  const std::vector<SelectorSample> test = Synthetic(50, 14);
  for (const SelectorSample& s : test) selector.Select(s.readings);
  EXPECT_FALSE(selector.uses_power_fallback());
  for (const SelectorSample& s : WithoutPower(test)) {
    ExpectValidSelection(selector.Select(s.readings), 3, static_cast<int>(s.readings.size()));
  }
  EXPECT_TRUE(selector.uses_power_fallback());
  // Power on all but one anchor is not enough for the power chain either.
  std::vector<AnchorReading> partial = test[0].readings;
  partial[0].rx_power_dbm.reset();
  ExpectValidSelection(selector.Select(partial), 3, static_cast<int>(partial.size()));
}

TEST(AnchorSelectorTest, TrainingIsReproducible) {
  const std::vector<SelectorSample> train = Synthetic(300, 15);
  const AnchorSelector a = AnchorSelector::Train(train, Options("rtrees"));
  const AnchorSelector b = AnchorSelector::Train(train, Options("rtrees"));
  for (const SelectorSample& s : Synthetic(100, 16, 1, 8)) {
    EXPECT_EQ(a.Select(s.readings), b.Select(s.readings));
  }
}

TEST(AnchorSelectorTest, LoadRejectsMissingAndCorruptFiles) {
  TempDir dir;
  auto expect_data_error = [](const std::string& path) {
    try {
      AnchorSelector::Load(path);
      ADD_FAILURE() << "no DataError for " << path;
    } catch (const DataError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_data_error(dir.File("missing.yaml"));
  WriteFile(dir.File("garbage.yaml"), "this is : not [ a model\n{{{\n");
  expect_data_error(dir.File("garbage.yaml"));
  WriteFile(dir.File("other.yaml"), "%YAML:1.0\n---\nsomething_else: 3\n");
  expect_data_error(dir.File("other.yaml"));

  const AnchorSelector selector = AnchorSelector::Train(Synthetic(200, 17), Options("svm"));
  const std::string good = dir.File("good.yaml");
  selector.Save(good);
  const std::string text = ReadFile(good);
  WriteFile(dir.File("truncated.yaml"), text.substr(0, text.size() / 2));
  expect_data_error(dir.File("truncated.yaml"));
  std::string wrong_version = text;
  const size_t at = wrong_version.find("format_version: 2");
  ASSERT_NE(at, std::string::npos);
  wrong_version.replace(at, 17, "format_version: 7");
  WriteFile(dir.File("version.yaml"), wrong_version);
  expect_data_error(dir.File("version.yaml"));
  std::string no_slots = text;
  const size_t slots = no_slots.find("slots:");
  ASSERT_NE(slots, std::string::npos);
  no_slots.replace(slots, 6, "stols:");
  WriteFile(dir.File("noslots.yaml"), no_slots);
  expect_data_error(dir.File("noslots.yaml"));
  EXPECT_NO_THROW(AnchorSelector::Load(good));
  EXPECT_THROW(selector.Save(dir.File("no/such/folder/model.yaml")), DataError);
}

// Labelled samples from a short simulated practical recording in office-1.
TEST(BuildSelectorSamplesTest, LabelsSimulatedEpochs) {
  const sim::Environment env =
      sim::LoadEnvironment(SourcePath("config/environments/office-1.yaml"));
  const sim::UwbModelParams uwb = sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  const sim::VoModelParams vo = sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml"));
  sim::SimOptions sim_options;
  sim_options.conditions = "practical";
  sim_options.seed = 7;
  const Recording rec = sim::Simulate(env, uwb, vo, sim_options);
  ASSERT_TRUE(rec.meta.tag_height_m.has_value());

  SelectorLabelOptions options;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<SelectorSample> samples = BuildSelectorSamples(rec, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_GT(samples.size(), 100u);
  int best_beats_all = 0;
  std::vector<double> best_errors;
  for (const SelectorSample& s : samples) {
    ASSERT_GE(s.readings.size(), 3u);
    ASSERT_EQ(s.best_subset.size(), 3u);
    EXPECT_TRUE(std::is_sorted(s.best_subset.begin(), s.best_subset.end()));
    for (int i : s.best_subset) {
      ASSERT_GE(i, 0);
      ASSERT_LT(i, static_cast<int>(s.readings.size()));
    }
    std::set<std::string> anchors;
    for (const AnchorReading& r : s.readings) {
      EXPECT_TRUE(anchors.insert(r.range.anchor).second) << "anchor repeated in an epoch";
      EXPECT_NE(rec.FindAnchor(r.range.anchor), nullptr);
      EXPECT_TRUE(r.rx_power_dbm.has_value());
    }
    EXPECT_EQ(s.agent, rec.Agents()[0]);
    EXPECT_TRUE(std::isfinite(s.best_error_m));
    best_errors.push_back(s.best_error_m);
    if (!std::isnan(s.all_error_m) && s.best_error_m <= s.all_error_m) ++best_beats_all;
  }
  for (size_t i = 1; i < samples.size(); ++i) EXPECT_GT(samples[i].t_ns, samples[i - 1].t_ns);
  std::nth_element(best_errors.begin(), best_errors.begin() + best_errors.size() / 2,
                   best_errors.end());
  const double median = best_errors[best_errors.size() / 2];
  EXPECT_LT(median, 0.3) << "the best subset's fix should be close to GT";
  // The best subset is chosen against GT, so it beats all anchors in most epochs.
  EXPECT_GT(best_beats_all, static_cast<int>(samples.size() * 0.7));
  std::printf(
      "[ labels ] %zu samples in %.2f s, median best-subset error %.3f m, best <= all "
      "in %.0f%%\n",
      samples.size(), seconds, median, 100.0 * best_beats_all / samples.size());

  // A selector trains on them; its accuracy on its own training data is well above the
  // chance of picking 3 of 7 at random (1/35).
  SelectorTrainReport report;
  const AnchorSelector selector = AnchorSelector::Train(samples, Options("logreg"), &report);
  EXPECT_TRUE(report.uses_power) << report.note;
  const SelectionAccuracyReport acc = SelectionAccuracy(selector, samples);
  EXPECT_EQ(acc.samples, static_cast<int>(samples.size()));
  EXPECT_GT(acc.subset_accuracy, 0.1);
  std::printf("[ labels ] logreg on simulated labels: subset accuracy %.3f, per-anchor %.3f\n",
              acc.subset_accuracy, acc.per_anchor_accuracy);
}

// The context features name the biased ranges without GT or power: a range-only chain
// with them finds the LoS set on held-out epochs where one without them cannot.
TEST(AnchorSelectorTest, ContextFeaturesFindTheBiasedRangesWithoutPower) {
  MultilaterationOptions lateration;
  lateration.tag_height_m = 1.2;
  auto annotated = [&](std::vector<SelectorSample> samples) {
    for (SelectorSample& s : samples) AnnotateReadings(&s.readings, lateration);
    return samples;
  };
  const std::vector<SelectorSample> train = annotated(WithoutPower(Synthetic(400, 11, 6, 7)));
  const std::vector<SelectorSample> test = annotated(WithoutPower(Synthetic(300, 12, 6, 7)));
  AnchorSelectorOptions with = Options("rtrees");
  AnchorSelectorOptions without = with;
  without.use_context = false;
  SelectorTrainReport with_report, without_report;
  const AnchorSelector context = AnchorSelector::Train(train, with, &with_report);
  const AnchorSelector plain = AnchorSelector::Train(train, without, &without_report);
  EXPECT_TRUE(context.uses_context()) << with_report.note;
  EXPECT_TRUE(with_report.uses_context);
  EXPECT_FALSE(plain.uses_context()) << without_report.note;
  EXPECT_FALSE(context.uses_power());
  EXPECT_FALSE(context.uses_los());
  const SelectionAccuracyReport a = SelectionAccuracy(context, test);
  const SelectionAccuracyReport b = SelectionAccuracy(plain, test);
  EXPECT_GE(a.subset_accuracy, 0.5);
  EXPECT_GT(a.subset_accuracy, b.subset_accuracy + 0.2);
  std::printf("[ context ] range-only subset accuracy %.3f with context, %.3f without\n",
              a.subset_accuracy, b.subset_accuracy);

  // The context layout travels in the file.
  TempDir dir;
  context.Save(dir.File("context.yml"));
  const AnchorSelector loaded = AnchorSelector::Load(dir.File("context.yml"));
  EXPECT_TRUE(loaded.uses_context());
  for (const SelectorSample& s : test)
    EXPECT_EQ(loaded.Select(s.readings), context.Select(s.readings));
  // Readings never annotated still get exactly K (context at the training mean).
  const std::vector<SelectorSample> raw = WithoutPower(Synthetic(20, 13, 6, 7));
  for (const SelectorSample& s : raw) {
    ExpectValidSelection(context.Select(s.readings), 3, static_cast<int>(s.readings.size()));
  }
}

// The ray-cast wall counts from the all-anchor fix agree with the simulator's truth.
TEST(AnnotateReadingsTest, WallCountsFromTheMapMatchTheSimulatorTruth) {
  const sim::Environment env =
      sim::LoadEnvironment(SourcePath("config/environments/office-1.yaml"));
  const sim::UwbModelParams uwb = sim::LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  const sim::VoModelParams vo = sim::LoadVoModelParams(SourcePath("config/sim/vo_model.yaml"));
  sim::SimOptions sim_options;
  sim_options.conditions = "practical";
  sim_options.seed = 5;
  const Recording rec = sim::Simulate(env, uwb, vo, sim_options);
  const sim::WallMap map(env);
  // Per anchor, time -> walls crossed (one agent); an epoch's range of an anchor is its
  // last truth row at or before the epoch time (the epoch's last range).
  std::map<std::string, std::map<int64_t, int>> truth;
  for (const UwbRangeTruth& t : rec.uwb_truth) truth[t.anchor][t.t_ns] = t.walls_crossed;

  SelectorLabelOptions options;
  options.wall_map = &map;
  const std::vector<SelectorSample> samples = BuildSelectorSamples(rec, options);
  ASSERT_GT(samples.size(), 100u);
  int agree = 0, total = 0, nlos = 0;
  for (const SelectorSample& s : samples) {
    for (const AnchorReading& r : s.readings) {
      EXPECT_TRUE(r.annotated);
      if (!r.walls_predicted) continue;
      ++total;
      const std::map<int64_t, int>& rows = truth.at(r.range.anchor);
      auto it = rows.upper_bound(s.t_ns);
      ASSERT_NE(it, rows.begin());
      const int walls = std::prev(it)->second;
      nlos += walls > 0 ? 1 : 0;
      agree += (*r.walls_predicted > 0) == (walls > 0) ? 1 : 0;
    }
  }
  ASSERT_GT(total, 500);
  EXPECT_GT(nlos, total / 10) << "the practical recording should have NLoS ranges";
  EXPECT_GT(static_cast<double>(agree) / total, 0.85);
  std::printf("[ walls ] LoS/NLoS from the map agrees with truth on %.1f%% of %d ranges\n",
              100.0 * agree / total, total);
}

}  // namespace
}  // namespace rovar::rf
