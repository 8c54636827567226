#include "rovar/rf/nlos_classifier.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::rf {
namespace {

using rovar::testing::ReadFile;
using rovar::testing::SharedDataAvailable;
using rovar::testing::SharedDataPath;
using rovar::testing::TempDir;
using rovar::testing::WriteFile;

const char kJaron[] =
    "JaronFontaine+UWB-dataset-from-an-office-industrial-and-university-environment";

NlosFeatures Range(double range_m, double rx_dbm, double fp_dbm) {
  NlosFeatures f;
  f.range_m = range_m;
  f.rx_power_dbm = rx_dbm;
  f.fp_power_dbm = fp_dbm;
  return f;
}

// A synthetic problem over 8 locations, separable with a margin but not by rx - fp
// alone: NLoS iff (rx - fp) + range > 14, nothing within 1 of the boundary. The
// extra diagnostics are filled so both feature sets apply.
std::vector<NlosSample> Synthetic(int n, uint64_t seed, int first_location) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> range(1.0, 16.0), diff(0.0, 16.0), rx(-95.0, -78.0);
  std::uniform_real_distribution<double> ampl(2000.0, 18000.0), noise(40.0, 100.0);
  std::vector<NlosSample> samples;
  while (static_cast<int>(samples.size()) < n) {
    const double r = range(rng), d = diff(rng);
    const double margin = d + r - 14.0;
    if (std::abs(margin) < 1.0) continue;
    NlosSample s;
    s.features = Range(r, rx(rng), 0.0);
    s.features.fp_power_dbm = s.features.rx_power_dbm - d;
    s.features.cir_power = 5000.0 + ampl(rng);
    s.features.preamble_count = 1000.0;
    s.features.fp_ampl1 = ampl(rng);
    s.features.fp_ampl2 = ampl(rng);
    s.features.fp_ampl3 = ampl(rng);
    s.features.std_noise = noise(rng);
    s.nlos = margin > 0.0;
    s.location_id = first_location + static_cast<int>(samples.size()) % 8;
    samples.push_back(s);
  }
  return samples;
}

std::vector<NlosFeatures> FeaturesOf(const std::vector<NlosSample>& samples) {
  std::vector<NlosFeatures> out;
  for (const NlosSample& s : samples) out.push_back(s.features);
  return out;
}

// ---- metrics ---------------------------------------------------------------------

TEST(NlosMetrics, HandMadeConfusion) {
  NlosConfusion c;
  c.tp = 40;
  c.fp = 10;
  c.tn = 30;
  c.fn = 20;
  const NlosMetrics m = ComputeNlosMetrics(c);
  EXPECT_DOUBLE_EQ(m.accuracy, 0.7);
  EXPECT_DOUBLE_EQ(m.precision, 0.8);
  EXPECT_DOUBLE_EQ(m.recall, 40.0 / 60.0);
  EXPECT_DOUBLE_EQ(m.f1, 80.0 / 110.0);
  EXPECT_DOUBLE_EQ(m.specificity, 0.75);
  EXPECT_EQ(m.confusion.total(), 100);
}

TEST(NlosMetrics, AddCountsEachCell) {
  NlosConfusion c;
  c.Add(true, true);
  c.Add(true, false);
  c.Add(true, false);
  c.Add(false, true);
  c.Add(false, false);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fn, 2);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.tn, 1);
  NlosConfusion d = c;
  d += c;
  EXPECT_EQ(d.total(), 10);
  EXPECT_EQ(d.fn, 4);
}

TEST(NlosMetrics, LosOnlyAndEmptyAreUndefinedNotZero) {
  NlosConfusion los_only;
  los_only.tn = 9;
  los_only.fp = 1;
  const NlosMetrics m = ComputeNlosMetrics(los_only);
  EXPECT_DOUBLE_EQ(m.accuracy, 0.9);
  EXPECT_DOUBLE_EQ(m.specificity, 0.9);
  EXPECT_TRUE(std::isnan(m.f1));
  EXPECT_TRUE(std::isnan(m.recall));
  EXPECT_DOUBLE_EQ(m.precision, 0.0);  // one false alarm, no hit
  EXPECT_TRUE(std::isnan(ComputeNlosMetrics(NlosConfusion()).accuracy));
}

// ---- features and options --------------------------------------------------------

TEST(NlosFeatures, SetsAndVectors) {
  NlosFeatures f = Range(5.0, -85.0, -93.0);
  EXPECT_DOUBLE_EQ(f.RxMinusFpDb(), 8.0);
  EXPECT_TRUE(HasFeatures(f, NlosFeatureSet::kRangePower));
  EXPECT_FALSE(HasFeatures(f, NlosFeatureSet::kAllDiagnostics));
  EXPECT_EQ(FeatureVector(f, NlosFeatureSet::kRangePower),
            (std::vector<double>{5.0, -85.0, -93.0, 8.0}));
  f.cir_power = 1000.0;
  f.preamble_count = 1024.0;
  f.fp_ampl1 = 100.0;
  f.fp_ampl2 = 200.0;
  f.fp_ampl3 = 1000.0;
  f.std_noise = 10.0;
  ASSERT_TRUE(HasFeatures(f, NlosFeatureSet::kAllDiagnostics));
  const std::vector<double> v = FeatureVector(f, NlosFeatureSet::kAllDiagnostics);
  ASSERT_EQ(static_cast<int>(v.size()), FeatureDimension(NlosFeatureSet::kAllDiagnostics));
  EXPECT_DOUBLE_EQ(v[4], 1024.0);
  EXPECT_DOUBLE_EQ(v[5], 1000.0);
  EXPECT_DOUBLE_EQ(v[10], 40.0);  // 20 log10(1000 / 10)
  f.cir_power = 0.0;              // a zero register reading is kept
  EXPECT_TRUE(HasFeatures(f, NlosFeatureSet::kAllDiagnostics));
  f.std_noise = 0.0;
  EXPECT_FALSE(HasFeatures(f, NlosFeatureSet::kAllDiagnostics));

  NlosFeatureSet set;
  std::string error;
  EXPECT_TRUE(ParseNlosFeatureSet("all_diagnostics", &set, &error));
  EXPECT_EQ(set, NlosFeatureSet::kAllDiagnostics);
  EXPECT_FALSE(ParseNlosFeatureSet("power", &set, &error));
  EXPECT_NE(error.find("range_power"), std::string::npos);
}

TEST(NlosClassifierOptions, Validation) {
  NlosClassifierOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.model = "knn";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("knn"), std::string::npos);
  o = NlosClassifierOptions();
  o.validation_folds = 1;
  EXPECT_FALSE(o.IsValid(&error));
  o = NlosClassifierOptions();
  o.max_train_samples = 5;
  EXPECT_FALSE(o.IsValid(&error));
  NlosBenchmarkOptions b;
  EXPECT_TRUE(b.IsValid(&error)) << error;
  b.models = {"auto"};
  EXPECT_FALSE(b.IsValid(&error));
}

// ---- the rule ----------------------------------------------------------------------

TEST(NlosRule, HandMadeRows) {
  const NlosClassifier rule = NlosClassifier::Rule();
  EXPECT_EQ(rule.model(), "rule");
  EXPECT_DOUBLE_EQ(rule.threshold_db(), 6.0);
  // rx - fp = 2, 6 (not above the threshold), 6.5, 10 dB.
  const std::vector<NlosFeatures> rows = {Range(3.0, -80.0, -82.0), Range(3.0, -80.0, -86.0),
                                          Range(3.0, -80.0, -86.5), Range(3.0, -90.0, -100.0)};
  const std::vector<NlosPrediction> p = rule.Predict(rows);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_FALSE(p[0].nlos);
  EXPECT_FALSE(p[1].nlos);
  EXPECT_TRUE(p[2].nlos);
  EXPECT_TRUE(p[3].nlos);
  for (const NlosPrediction& q : p) EXPECT_EQ(q.score > 0.5, q.nlos);
  EXPECT_LT(p[0].score, p[2].score);
  EXPECT_LT(p[2].score, p[3].score);

  std::vector<NlosSample> samples;
  for (size_t i = 0; i < rows.size(); ++i) samples.push_back({rows[i], i >= 2, 1, 1});
  const NlosMetrics m = EvaluateNlos(rule, samples);
  EXPECT_DOUBLE_EQ(m.accuracy, 1.0);
  EXPECT_TRUE(NlosClassifier::Rule(8.0).Predict(rows[3]).nlos);
  EXPECT_FALSE(NlosClassifier::Rule(8.0).Predict(rows[2]).nlos);
}

TEST(NlosRule, FittedThresholdSeparatesTrainingRows) {
  std::vector<NlosSample> samples;
  for (double d : {0.5, 1.0, 2.0, 3.0})
    samples.push_back({Range(4.0, -80.0, -80.0 - d), false, 1, 1});
  for (double d : {3.6, 5.0, 9.0}) samples.push_back({Range(4.0, -80.0, -80.0 - d), true, 1, 1});
  NlosClassifierOptions o;
  o.model = "rule";
  NlosTrainReport report;
  const NlosClassifier rule = NlosClassifier::Train(samples, o, &report);
  EXPECT_EQ(report.model, "rule");
  EXPECT_GE(rule.threshold_db(), 3.0);
  EXPECT_LT(rule.threshold_db(), 3.6);
  EXPECT_DOUBLE_EQ(EvaluateNlos(rule, samples).accuracy, 1.0);
}

// ---- learned models ----------------------------------------------------------------

class NlosModelTest : public ::testing::TestWithParam<std::string> {};

TEST_P(NlosModelTest, LearnsSeparableProblemAndRoundTrips) {
  const std::vector<NlosSample> train = Synthetic(1200, 1, 0);
  const std::vector<NlosSample> test = Synthetic(600, 2, 100);
  NlosClassifierOptions o;
  o.model = GetParam();
  NlosTrainReport report;
  const NlosClassifier c = NlosClassifier::Train(train, o, &report);
  ASSERT_TRUE(c.trained());
  if (GetParam() != "auto") {
    EXPECT_EQ(c.model(), GetParam());
  }
  EXPECT_EQ(report.model, c.model());
  EXPECT_EQ(report.params, c.params());
  EXPECT_FALSE(report.grid.empty());
  EXPECT_EQ(report.train_locations, 8);
  EXPECT_EQ(report.validation_folds, 3);
  EXPECT_TRUE(report.validation_grouped);
  EXPECT_GT(report.validation_accuracy, 0.9);

  // The rule alone cannot reach this (the boundary depends on range too).
  EXPECT_LT(EvaluateNlos(NlosClassifier::Rule(6.0), test).accuracy, 0.85);
  const NlosMetrics m = EvaluateNlos(c, test);
  EXPECT_GT(m.accuracy, 0.95) << c.model() << " " << c.params();
  EXPECT_GT(m.f1, 0.95);

  const std::vector<NlosPrediction> p = c.Predict(FeaturesOf(test));
  for (const NlosPrediction& q : p) {
    EXPECT_GE(q.score, 0.0);
    EXPECT_LE(q.score, 1.0);
    EXPECT_EQ(q.score > 0.5, q.nlos);
  }
  EXPECT_EQ(c.Predict(test[7].features).score, p[7].score);  // single == batch

  // Deterministic: the same seed gives the same model.
  const NlosClassifier again = NlosClassifier::Train(train, o);
  const std::vector<NlosPrediction> p_again = again.Predict(FeaturesOf(test));
  for (size_t i = 0; i < p.size(); ++i) ASSERT_EQ(p_again[i].score, p[i].score) << i;

  TempDir dir;
  const std::string path = dir.File("nlos_" + GetParam() + ".yml");
  c.Save(path);
  const NlosClassifier loaded = NlosClassifier::Load(path);
  EXPECT_EQ(loaded.model(), c.model());
  EXPECT_EQ(loaded.params(), c.params());
  EXPECT_EQ(loaded.feature_set(), c.feature_set());
  const std::vector<NlosPrediction> q = loaded.Predict(FeaturesOf(test));
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(q[i].nlos, p[i].nlos) << i;
    ASSERT_EQ(q[i].score, p[i].score) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Models,
                         NlosModelTest,
                         ::testing::Values("logreg", "rtrees", "svm", "auto"),
                         [](const auto& info) { return info.param; });

TEST(NlosClassifier, AllDiagnosticsFeatureSet) {
  NlosClassifierOptions o;
  o.model = "rtrees";
  o.feature_set = NlosFeatureSet::kAllDiagnostics;
  const NlosClassifier c = NlosClassifier::Train(Synthetic(800, 3, 0), o);
  EXPECT_EQ(c.feature_set(), NlosFeatureSet::kAllDiagnostics);
  EXPECT_GT(EvaluateNlos(c, Synthetic(400, 4, 100)).accuracy, 0.9);
}

TEST(NlosClassifier, RuleRoundTripsAndBadFilesThrow) {
  TempDir dir;
  const NlosClassifier rule = NlosClassifier::Rule(4.5);
  rule.Save(dir.File("rule.yml"));
  const NlosClassifier loaded = NlosClassifier::Load(dir.File("rule.yml"));
  EXPECT_EQ(loaded.model(), "rule");
  EXPECT_DOUBLE_EQ(loaded.threshold_db(), 4.5);

  EXPECT_THROW(NlosClassifier::Load(dir.File("missing.yml")), DataError);
  EXPECT_THROW(rule.Save(dir.File("no_such_dir/rule.yml")), DataError);
  WriteFile(dir.File("garbage.yml"), "%YAML:1.0\n---\nformat: [unterminated\n");
  EXPECT_THROW(NlosClassifier::Load(dir.File("garbage.yml")), DataError);
  WriteFile(dir.File("other.yml"), "%YAML:1.0\n---\nformat: something_else\nversion: 1\n");
  EXPECT_THROW(NlosClassifier::Load(dir.File("other.yml")), DataError);

  // A learned model whose file claims another feature set (dimension mismatch).
  NlosClassifierOptions o;
  o.model = "svm";
  NlosClassifier::Train(Synthetic(300, 5, 0), o).Save(dir.File("svm.yml"));
  std::string text = ReadFile(dir.File("svm.yml"));
  const size_t at = text.find("range_power");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("range_power").size(), "all_diagnostics");
  WriteFile(dir.File("svm_bad.yml"), text);
  try {
    NlosClassifier::Load(dir.File("svm_bad.yml"));
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("svm_bad.yml"), std::string::npos) << e.what();
  }
}

// ---- the reader ------------------------------------------------------------------

const char kFeaturesHeader[] =
    "fp_ampl1,fp_ampl2,fp_ampl3,std_noise,CIRpower,RXPACC,fpindex,RX_power,FP_power,Pd,Pr,"
    "estimated_range,distance_GT,error,label\n";
const char kMetaHeader[] = ",location_ID,anchorNumber,x_tag,y_tag,estimated_range,model,NLOS\n";

TEST(ReadJaronFontaineNlos, ParsesAlignedFiles) {
  TempDir dir;
  WriteFile(
      dir.File("features_T.csv"),
      std::string(kFeaturesHeader) +
          "1958,3287,3313,88,17640,1518,46350,-91.274,-111.719,20.445,1.2,4485,4704.2,219.2,1\n"
          "17442,18524,18109,48,49152,1048,747.7,-79.948,-81.873,1.925,1.0,10786,10969.4,-183.4,"
          "0\n");
  WriteFile(dir.File("meta_T.csv"), std::string(kMetaHeader) +
                                        "0,10,10.0,13259,6100,4485.0,\"6d,\",NLOS\n"
                                        "1,11,3.0,9994,6148,10786.0,x,LOS\n");
  const NlosDataset d = ReadJaronFontaineNlos(dir.path(), "T");
  ASSERT_EQ(d.samples.size(), 2u);
  EXPECT_EQ(d.n_nlos, 1);
  EXPECT_EQ(d.n_los, 1);
  const NlosSample& s = d.samples[0];
  EXPECT_TRUE(s.nlos);
  EXPECT_DOUBLE_EQ(s.features.range_m, 4.485);
  EXPECT_DOUBLE_EQ(s.features.rx_power_dbm, -91.274);
  EXPECT_DOUBLE_EQ(s.features.fp_power_dbm, -111.719);
  EXPECT_DOUBLE_EQ(*s.features.preamble_count, 1518.0);
  EXPECT_DOUBLE_EQ(*s.features.cir_power, 17640.0);
  EXPECT_DOUBLE_EQ(*s.features.std_noise, 88.0);
  EXPECT_EQ(s.location_id, 10);
  EXPECT_EQ(s.anchor_id, 10);
  EXPECT_DOUBLE_EQ(s.x_tag_m, 13.259);
  EXPECT_EQ(d.samples[1].location_id, 11);
  EXPECT_FALSE(d.samples[1].nlos);
}

TEST(ReadJaronFontaineNlos, MismatchesAndBadFieldsThrowWithLocation) {
  TempDir dir;
  const std::string row =
      "1958,3287,3313,88,17640,1518,46350,-91.274,-111.719,20.4,1.2,4485,4704,219,1\n";
  WriteFile(dir.File("features_A.csv"), kFeaturesHeader + row);
  WriteFile(dir.File("meta_A.csv"), std::string(kMetaHeader) + "0,10,10.0,1,1,4485.0,x,LOS\n");
  try {
    ReadJaronFontaineNlos(dir.path(), "A");
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "NLOS");
  }
  WriteFile(
      dir.File("features_B.csv"),
      kFeaturesHeader +
          std::string("1958,3287,3313,88,17640,abc,46350,-91.2,-111.7,20.4,1.2,4485,4704,219,1\n"));
  WriteFile(dir.File("meta_B.csv"), std::string(kMetaHeader) + "0,10,10.0,1,1,4485.0,x,NLOS\n");
  try {
    ReadJaronFontaineNlos(dir.path(), "B");
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.column(), 6);
    EXPECT_EQ(e.field(), "RXPACC");
  }
  WriteFile(dir.File("features_C.csv"), kFeaturesHeader + row + row);
  WriteFile(dir.File("meta_C.csv"), std::string(kMetaHeader) + "0,10,10.0,1,1,4485.0,x,NLOS\n");
  EXPECT_THROW(ReadJaronFontaineNlos(dir.path(), "C"), DataError);  // meta is short
  WriteFile(dir.File("features_D.csv"), "fp_ampl1,label\n1,0\n");
  WriteFile(dir.File("meta_D.csv"), std::string(kMetaHeader));
  EXPECT_THROW(ReadJaronFontaineNlos(dir.path(), "D"), DataError);  // missing columns
  EXPECT_THROW(ReadJaronFontaineNlos(dir.path(), "missing"), DataError);
}

// ---- real data -------------------------------------------------------------------

TEST(NlosRealData, ReadsBothCampaigns) {
  if (!SharedDataAvailable(kJaron)) GTEST_SKIP() << "shared data " << kJaron << " not present";
  const NlosDataset d19 = ReadJaronFontaineNlos(SharedDataPath(kJaron), "IIoT_19");
  EXPECT_EQ(d19.samples.size(), 17160u);
  EXPECT_EQ(d19.n_nlos, 12138);
  EXPECT_EQ(d19.n_los, 5022);
  std::set<int> locations;
  for (const NlosSample& s : d19.samples) locations.insert(s.location_id);
  EXPECT_EQ(locations.size(), 14u);
  const NlosDataset d20 = ReadJaronFontaineNlos(SharedDataPath(kJaron), "IIoT_20");
  EXPECT_EQ(d20.samples.size(), 3925u);
  EXPECT_EQ(d20.n_nlos, 0);
}

TEST(NlosRealData, BenchmarkBeatsTheRuleOnHeldApartLocations) {
  if (!SharedDataAvailable(kJaron)) GTEST_SKIP() << "shared data " << kJaron << " not present";
  const auto t0 = std::chrono::steady_clock::now();
  NlosBenchmarkOptions options;
  const std::vector<NlosBenchmarkRow> rows = RunNlosBenchmark(SharedDataPath(kJaron), options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << FormatNlosBenchmark(rows) << "benchmark wall time " << seconds << " s\n";

  const auto find = [&rows](const std::string& split, const std::string& model,
                            const std::string& features) -> const NlosBenchmarkRow* {
    for (const NlosBenchmarkRow& r : rows) {
      if (r.split == split && r.model == model && r.feature_set == features) return &r;
    }
    return nullptr;
  };
  for (const NlosBenchmarkRow& r : rows) {
    // No leak: no location on both sides (LOLO rows union the folds, so skip them).
    if (r.split == "LOLO") continue;
    for (int id : r.test_locations) {
      EXPECT_FALSE(std::binary_search(r.train_locations.begin(), r.train_locations.end(), id))
          << r.split << " " << r.model << " location " << id;
    }
  }
  // The target: the model kept by the nested, location-grouped selection
  // ("auto", range + power features) beats the 6 dB rule by >= 5 points of accuracy on
  // held-apart locations. Measured margins over 5 seeds: 14-20 (west->east), 12-14
  // (east->west), 18 (LOLO), so 5 points is robust.
  for (const std::string split : {"west->east", "east->west", "LOLO"}) {
    const NlosBenchmarkRow* rule = find(split, "rule@6dB", "rx-fp");
    const NlosBenchmarkRow* best = find(split, "auto", "range_power");
    ASSERT_NE(rule, nullptr) << split;
    ASSERT_NE(best, nullptr) << split;
    EXPECT_EQ(rule->metrics.confusion.total(), best->metrics.confusion.total());
    EXPECT_GE(best->metrics.accuracy, rule->metrics.accuracy + 0.05) << split;
  }
  // And a threshold fitted on the training locations (rule-fit, the stronger baseline)
  // by a smaller margin on LOLO (measured 8-9 points over 5 seeds).
  const NlosBenchmarkRow* lolo_fit = find("LOLO", "rule-fit", "rx-fp");
  const NlosBenchmarkRow* lolo_best = find("LOLO", "auto", "range_power");
  ASSERT_NE(lolo_fit, nullptr);
  ASSERT_NE(lolo_best, nullptr);
  EXPECT_GE(lolo_best->metrics.accuracy, lolo_fit->metrics.accuracy + 0.03);
  EXPECT_EQ(lolo_fit->metrics.confusion.total(), 17160);  // every row tested once
  const NlosBenchmarkRow* los_only = find("IIoT_19->IIoT_20", "rule@6dB", "rx-fp");
  ASSERT_NE(los_only, nullptr);
  EXPECT_TRUE(std::isnan(los_only->metrics.f1));
  EXPECT_EQ(los_only->metrics.confusion.total(), 3925);
}

}  // namespace
}  // namespace rovar::rf
