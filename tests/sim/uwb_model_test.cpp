#include "rovar/sim/uwb_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/recording.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::sim {
namespace {

using rovar::testing::ReadFile;
using rovar::testing::SourcePath;
using rovar::testing::TempDir;
using rovar::testing::WriteFile;

// The user manual's formula written out here, next to the library's rovar::RxPowerDbm.
double FormulaRxDbm(double cir_power, double preamble_count, double prf_mhz) {
  const double a = prf_mhz == 16.0 ? 113.77 : 121.74;
  return 10.0 * std::log10(cir_power * 131072.0 / (preamble_count * preamble_count)) - a;
}

UwbModelParams TestParams() {
  UwbModelParams p;
  p.los_bias_m = 0.04;
  p.los_sigma_m = 0.08;
  p.nlos_bias_per_wall_m = 0.25;
  p.nlos_bias_log_sigma = 0.5;
  p.nlos_sigma_per_wall_m = 0.1;
  p.p0_dbm = -75.0;
  p.path_loss_exponent = 1.2;
  p.power_sigma_db = 0.7;
  p.link_path_loss_exponent = 2.0;
  p.sensitivity_dbm = -75.0 - 20.0 * std::log10(38.0);
  p.materials["drywall"] = {2.5, 0.6};
  p.materials["concrete"] = {12.0, 2.5};
  p.materials["reference"] = {0.0, 1.0};
  return p;
}

LinkGeometry Link(double d, std::vector<std::string> walls = {}) {
  LinkGeometry link;
  link.distance_m = d;
  link.walls_crossed = static_cast<int>(walls.size());
  link.nlos = !walls.empty();
  link.materials = std::move(walls);
  return link;
}

std::vector<double> Errors(const UwbChannelModel& model,
                           const LinkGeometry& link,
                           int n,
                           uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    const auto obs = model.Sample(link, rng);
    if (obs) out.push_back(obs->range_m - link.distance_m);
  }
  return out;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

TEST(UwbModelTest, SampleIsDeterministicForASeed) {
  const UwbChannelModel model(TestParams());
  std::mt19937_64 a(7), b(7), c(8);
  bool any_differs = false;
  for (int i = 0; i < 200; ++i) {
    const LinkGeometry link = Link(1.0 + i * 0.2, i % 3 == 0 ? std::vector<std::string>{"drywall"}
                                                             : std::vector<std::string>{});
    const auto x = model.Sample(link, a), y = model.Sample(link, b), z = model.Sample(link, c);
    ASSERT_EQ(x.has_value(), y.has_value());
    if (!x) continue;
    EXPECT_EQ(x->range_m, y->range_m);
    EXPECT_EQ(x->cir_power, y->cir_power);
    EXPECT_EQ(x->preamble_count, y->preamble_count);
    EXPECT_EQ(x->rx_power_dbm, y->rx_power_dbm);
    EXPECT_EQ(x->fp_power_dbm, y->fp_power_dbm);
    if (z && z->range_m != x->range_m) any_differs = true;
  }
  EXPECT_TRUE(any_differs) << "another seed should give other draws";
}

// A link's memory: a time constant of 0 passes each draw through (the channel without
// memory, draw for draw); else a stationary Gauss-Markov process: unit variance, the
// correlation exp(-dt / tau) at a lag of dt, each process (index) its own.
TEST(UwbModelTest, RangeErrorMemoryIsAGaussMarkovProcess) {
  RangeErrorMemory white;
  EXPECT_EQ(white.Next(0, 0, 0.7), 0.7);
  EXPECT_EQ(white.Next(0, 1000, -1.2), -1.2);
  const double tau_s = 0.5, dt_s = 0.1;
  RangeErrorMemory memory(tau_s);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> z0, z1;
  for (int k = 0; k < 20000; ++k) {
    const int64_t t_ns = static_cast<int64_t>(k) * 100000000;  // dt_s apart
    z0.push_back(memory.Next(0, t_ns, normal(rng)));
    z1.push_back(memory.Next(1, t_ns, normal(rng)));
  }
  double var = 0.0, lag = 0.0, cross = 0.0;
  for (size_t k = 1; k < z0.size(); ++k) {
    var += z0[k] * z0[k];
    lag += z0[k] * z0[k - 1];
    cross += z0[k] * z1[k];
  }
  const double n = static_cast<double>(z0.size() - 1);
  EXPECT_NEAR(var / n, 1.0, 0.1);
  EXPECT_NEAR(lag / var, std::exp(-dt_s / tau_s), 0.02);
  EXPECT_NEAR(cross / var, 0.0, 0.1);
  // Its first draw is the generator's; a draw after a long gap nearly so.
  RangeErrorMemory fresh(tau_s);
  EXPECT_EQ(fresh.Next(3, 5, 0.25), 0.25);
  EXPECT_NEAR(fresh.Next(3, 5 + 60000000000, 0.5), 0.5, 1e-12);
}

TEST(UwbModelTest, LosErrorDistributionMatchesParams) {
  const UwbModelParams p = TestParams();
  const UwbChannelModel model(p);
  const std::vector<double> err = Errors(model, Link(10.0), 5000, 42);
  ASSERT_EQ(err.size(), 5000u);
  double mean = 0, sq = 0;
  for (double e : err) mean += e;
  mean /= err.size();
  for (double e : err) sq += (e - mean) * (e - mean);
  const double sigma = std::sqrt(sq / (err.size() - 1));
  EXPECT_NEAR(mean, p.los_bias_m, 4.0 * p.los_sigma_m / std::sqrt(5000.0));
  EXPECT_NEAR(sigma, p.los_sigma_m, 0.05 * p.los_sigma_m);
}

TEST(UwbModelTest, NlosBiasGrowsWithWallsAndMaterial) {
  const UwbModelParams p = TestParams();
  const UwbChannelModel model(p);
  // 2 m: even the concrete wall (12 dB) leaves the link above the sensitivity.
  auto median = [&](std::vector<std::string> walls, uint64_t seed) {
    const std::vector<double> err = Errors(model, Link(2.0, std::move(walls)), 4000, seed);
    EXPECT_EQ(err.size(), 4000u);
    return Median(err);
  };
  const double los = median({}, 1);
  const double one = median({"reference"}, 2);
  const double two = median({"reference", "reference"}, 3);
  const double dry = median({"drywall"}, 4);
  const double concrete = median({"concrete"}, 5);
  EXPECT_NEAR(los, p.los_bias_m, 0.01);
  EXPECT_GT(one, los + 0.5 * p.nlos_bias_per_wall_m);
  EXPECT_GT(two, one + 0.5 * p.nlos_bias_per_wall_m);
  EXPECT_GT(one, dry);
  EXPECT_GT(concrete, one + p.nlos_bias_per_wall_m);
  // The excess is positive: NLoS never shortens a range much below the LoS noise.
  const std::vector<double> err = Errors(model, Link(2.0, {"concrete"}), 2000, 6);
  ASSERT_FALSE(err.empty());
  EXPECT_GT(*std::min_element(err.begin(), err.end()), -0.5);
}

TEST(UwbModelTest, NlosFlagWithoutListedWallCountsAsOneReferenceWall) {
  const UwbModelParams p = TestParams();
  const UwbChannelModel model(p);
  LinkGeometry link = Link(8.0);
  link.nlos = true;
  const double flagged = Median(Errors(model, link, 4000, 9));
  const double one = Median(Errors(model, Link(8.0, {"reference"}), 4000, 9));
  EXPECT_NEAR(flagged, one, 1e-12);
  EXPECT_DOUBLE_EQ(model.MeanRxPowerDbm(link), model.MeanRxPowerDbm(Link(8.0)));
}

TEST(UwbModelTest, RxPowerFallsWithDistanceAndWalls) {
  const UwbModelParams p = TestParams();
  const UwbChannelModel model(p);
  EXPECT_DOUBLE_EQ(model.MeanRxPowerDbm(Link(1.0)), p.p0_dbm);
  EXPECT_DOUBLE_EQ(model.MeanRxPowerDbm(Link(10.0)), p.p0_dbm - 10.0 * p.path_loss_exponent);
  EXPECT_DOUBLE_EQ(model.MeanRxPowerDbm(Link(0.1)), model.MeanRxPowerDbm(Link(0.5)));
  // The link budget uses the physical exponent; the reported power the fitted one.
  EXPECT_DOUBLE_EQ(model.MeanLinkPowerDbm(Link(10.0)), p.p0_dbm - 10.0 * p.link_path_loss_exponent);
  EXPECT_DOUBLE_EQ(model.MeanRxPowerDbm(Link(5.0, {"drywall", "concrete"})),
                   model.MeanRxPowerDbm(Link(5.0)) - 14.5);
  double previous = 1e9;
  for (double d : {1.0, 3.0, 10.0, 30.0}) {
    std::mt19937_64 rng(11);
    double sum = 0;
    int n = 0;
    for (int i = 0; i < 500; ++i) {
      if (const auto obs = model.Sample(Link(d), rng)) {
        sum += obs->rx_power_dbm;
        ++n;
      }
    }
    ASSERT_GT(n, 400);
    const double mean = sum / n;
    EXPECT_NEAR(mean, model.MeanRxPowerDbm(Link(d)), 0.15);
    EXPECT_LT(mean, previous);
    previous = mean;
  }
}

double SuccessRate(const UwbChannelModel& model, const LinkGeometry& link, int n = 2000) {
  std::mt19937_64 rng(5);
  int ok = 0;
  for (int i = 0; i < n; ++i) ok += model.Sample(link, rng).has_value() ? 1 : 0;
  return static_cast<double>(ok) / n;
}

TEST(UwbModelTest, SensitivityGivesDropoutsBeyondAbout40mLos) {
  const UwbChannelModel model(TestParams());  // sensitivity = mean LoS link budget at 38 m
  EXPECT_EQ(SuccessRate(model, Link(15.0)), 1.0);
  EXPECT_GT(SuccessRate(model, Link(30.0)), 0.9);
  EXPECT_NEAR(SuccessRate(model, Link(38.0)), 0.5, 0.05);
  EXPECT_LT(SuccessRate(model, Link(45.0)), 0.15);
  EXPECT_LT(SuccessRate(model, Link(60.0)), 0.005);
  // Walls shorten the range by 10^(attenuation / 20): concrete (12 dB) to ~9.5 m,
  // drywall (2.5 dB) to ~28 m.
  EXPECT_EQ(SuccessRate(model, Link(15.0, {"concrete"})), 0.0);
  EXPECT_GT(SuccessRate(model, Link(7.0, {"concrete"})), 0.9);
  EXPECT_GT(SuccessRate(model, Link(22.0, {"drywall"})), 0.9);
  EXPECT_LT(SuccessRate(model, Link(34.0, {"drywall"})), 0.1);
}

TEST(UwbModelTest, CommittedConfigLosRangeEndsAt35To40m) {
  const UwbChannelModel model(LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml")));
  EXPECT_GT(SuccessRate(model, Link(30.0)), 0.9);
  const double at_35 = SuccessRate(model, Link(35.0)), at_40 = SuccessRate(model, Link(40.0));
  EXPECT_GT(at_35, 0.5);
  EXPECT_LT(at_40, 0.5);
  EXPECT_LT(SuccessRate(model, Link(50.0)), 0.05);
}

TEST(UwbModelTest, CirPowerAndPreambleCountGiveBackRxPower) {
  for (double prf : {16.0, 64.0}) {
    UwbModelParams p = TestParams();
    p.prf_mhz = prf;
    p.preamble_count_mean = 1000.0;
    p.preamble_count_sigma = 300.0;
    const UwbChannelModel model(p);
    std::mt19937_64 rng(3);
    int n = 0;
    for (int i = 0; i < 2000; ++i) {
      const auto obs = model.Sample(Link(1.0 + 0.01 * i, i % 2 ? std::vector<std::string>{"drywall"}
                                                               : std::vector<std::string>{}),
                                    rng);
      if (!obs) continue;
      ++n;
      EXPECT_NEAR(RxPowerDbm(obs->cir_power, obs->preamble_count, prf), obs->rx_power_dbm, 1e-9);
      EXPECT_NEAR(FormulaRxDbm(obs->cir_power, obs->preamble_count, prf), obs->rx_power_dbm, 1e-9);
      EXPECT_EQ(obs->preamble_count, std::round(obs->preamble_count));
      EXPECT_GE(obs->preamble_count, 100.0);   // mean - 3 sigma
      EXPECT_LE(obs->preamble_count, 1900.0);  // mean + 3 sigma
      EXPECT_GT(obs->cir_power, 0.0);
      EXPECT_LE(obs->fp_power_dbm, obs->rx_power_dbm);
    }
    EXPECT_GT(n, 1500);
  }
}

TEST(UwbModelTest, NlosRxMinusFpLargerThanLos) {
  UwbModelParams p = TestParams();
  p.los_rx_minus_fp_db = 2.4;
  p.nlos_rx_minus_fp_per_wall_db = 3.7;
  const UwbChannelModel model(p);
  auto median_pd = [&](const LinkGeometry& link) {
    std::mt19937_64 rng(21);
    std::vector<double> pd;
    for (int i = 0; i < 3000; ++i) {
      if (const auto obs = model.Sample(link, rng))
        pd.push_back(obs->rx_power_dbm - obs->fp_power_dbm);
    }
    EXPECT_GE(*std::min_element(pd.begin(), pd.end()), 0.0);
    return Median(pd);
  };
  const double los = median_pd(Link(5.0));
  const double one = median_pd(Link(5.0, {"reference"}));
  const double two = median_pd(Link(5.0, {"reference", "reference"}));
  EXPECT_NEAR(los, 2.4, 0.15);
  EXPECT_NEAR(one, 2.4 + 3.7, 0.3);
  EXPECT_GT(two, one + 2.0);
}

TEST(UwbModelTest, ARangeAtOrBelowZeroIsNotReported) {
  UwbModelParams p = TestParams();
  p.los_bias_m = -0.3;
  p.los_sigma_m = 0.3;
  const UwbChannelModel model(p);
  std::mt19937_64 rng(1);
  int lost = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto obs = model.Sample(Link(0.05), rng);
    if (!obs) {
      ++lost;
      continue;
    }
    EXPECT_GT(obs->range_m, 0.0);  // the readers take ranges > 0 only
  }
  EXPECT_GT(lost, 500);
}

TEST(UwbModelTest, UnknownMaterialIsADataErrorNamingIt) {
  const UwbChannelModel model(TestParams());
  std::mt19937_64 rng(1);
  try {
    model.Sample(Link(5.0, {"drywall", "unobtainium"}), rng);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("unobtainium"), std::string::npos) << e.what();
  }
  EXPECT_THROW(model.MeanRxPowerDbm(Link(5.0, {"unobtainium"})), DataError);
}

TEST(UwbModelTest, IsValidRejectsBadValues) {
  std::string error;
  EXPECT_TRUE(TestParams().IsValid(&error)) << error;
  auto bad = [](auto mutate) {
    UwbModelParams p = TestParams();
    mutate(p);
    std::string message;
    EXPECT_FALSE(p.IsValid(&message));
    EXPECT_FALSE(message.empty());
  };
  bad([](UwbModelParams& p) { p.prf_mhz = 32.0; });
  bad([](UwbModelParams& p) { p.los_sigma_m = -0.1; });
  bad([](UwbModelParams& p) { p.path_loss_exponent = 0.0; });
  bad([](UwbModelParams& p) { p.sensitivity_dbm = p.p0_dbm + 1.0; });
  bad([](UwbModelParams& p) { p.preamble_count_mean = 5.0; });
  bad([](UwbModelParams& p) { p.nlos_bias_log_sigma = std::nan(""); });
  bad([](UwbModelParams& p) { p.materials["Bad Name"] = {}; });
  bad([](UwbModelParams& p) { p.materials["drywall"].attenuation_db = -1.0; });
}

TEST(UwbModelTest, YamlRoundTrip) {
  TempDir dir;
  const UwbModelParams committed = LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  for (const UwbModelParams& params : {TestParams(), committed}) {
    SaveUwbModelParams(params, dir.File("a.yaml"));
    const UwbModelParams loaded = LoadUwbModelParams(dir.File("a.yaml"));
    EXPECT_TRUE(loaded == params);
    SaveUwbModelParams(loaded, dir.File("b.yaml"));
    EXPECT_TRUE(LoadUwbModelParams(dir.File("b.yaml")) == loaded);
    EXPECT_EQ(ReadFile(dir.File("a.yaml")), ReadFile(dir.File("b.yaml")));
  }
  UwbModelParams other = TestParams();
  other.materials["drywall"].bias_scale = 0.7;
  EXPECT_FALSE(other == TestParams());
}

TEST(UwbModelTest, CommittedConfigHasPlausibleMaterials) {
  const UwbModelParams p = LoadUwbModelParams(SourcePath("config/sim/uwb_model.yaml"));
  struct Range {
    const char* name;
    double lo, hi;
  };
  for (const Range& r :
       {Range{"drywall", 2, 3}, Range{"glass", 2, 4}, Range{"wood", 3, 5}, Range{"brick", 6, 10},
        Range{"concrete", 10, 15}, Range{"metal", 20, 40}}) {
    ASSERT_EQ(p.materials.count(r.name), 1u) << r.name;
    EXPECT_GE(p.materials.at(r.name).attenuation_db, r.lo) << r.name;
    EXPECT_LE(p.materials.at(r.name).attenuation_db, r.hi) << r.name;
  }
  EXPECT_LT(p.materials.at("drywall").bias_scale, p.materials.at("concrete").bias_scale);
  EXPECT_LT(p.materials.at("concrete").bias_scale, p.materials.at("metal").bias_scale);
}

// Loads `text` and expects a DataError whose message names the file and `needle`.
void ExpectLoadError(const std::string& text, const std::string& needle) {
  TempDir dir;
  const std::string path = dir.File("uwb.yaml");
  WriteFile(path, text);
  try {
    LoadUwbModelParams(path);
    ADD_FAILURE() << "expected DataError for " << needle;
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(UwbModelTest, LoadIsStrict) {
  TempDir dir;
  SaveUwbModelParams(TestParams(), dir.File("good.yaml"));
  const std::string good = ReadFile(dir.File("good.yaml"));
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  ExpectLoadError(good + "extra_key: 1\n", "extra_key");
  ExpectLoadError(replace("los_sigma_m: 0.08", "los_sigmaa_m: 0.08"), "los_sigmaa_m");
  ExpectLoadError(replace("p0_dbm: -75", "# p0 removed"), "p0_dbm");
  ExpectLoadError(replace("path_loss_exponent: 1.2", "path_loss_exponent: fast"),
                  "path_loss_exponent");
  ExpectLoadError(replace("path_loss_exponent: 1.2", "path_loss_exponent: [1, 2]"),
                  "path_loss_exponent");
  ExpectLoadError(replace("bias_scale: 2.5}", "bias_scale: 2.5, colour: 1}"),
                  "materials.concrete.colour");
  ExpectLoadError(replace("{attenuation_db: 2.5, bias_scale: 0.6}", "{attenuation_db: 2.5}"),
                  "materials.drywall.bias_scale");
  ExpectLoadError(replace("attenuation_db: 12,", "attenuation_db: thick,"),
                  "materials.concrete.attenuation_db");
  ExpectLoadError(replace("prf_mhz: 64", "prf_mhz: 32"), "prf_mhz must be 16 or 64");
  ExpectLoadError("materials: [1, 2]\n", "materials");
  ExpectLoadError("prf_mhz: [64\n", "uwb.yaml");
  EXPECT_THROW(LoadUwbModelParams(dir.File("absent.yaml")), DataError);
}

}  // namespace
}  // namespace rovar::sim
