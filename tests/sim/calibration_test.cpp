#include "rovar/sim/calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/recording.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::sim {
namespace {

namespace fs = std::filesystem;
using rovar::testing::ReadFile;
using rovar::testing::SharedDataAvailable;
using rovar::testing::SharedDataPath;
using rovar::testing::SourcePath;
using rovar::testing::TempDir;
using rovar::testing::WriteFile;

const char kJaron[] =
    "JaronFontaine+UWB-dataset-from-an-office-industrial-and-university-environment";
const char kCucu[] = "cucudasluv+UWB-dataset";
const char kConfig[] = "config/sim/uwb_model.yaml";

// C such that rovar::RxPowerDbm(C, N, 64) == rx_dbm.
double FormulaCir(double rx_dbm, double preamble) {
  return std::pow(10.0, (rx_dbm + RxPowerConstantA(64.0)) / 10.0) * preamble * preamble / 131072.0;
}

std::string Num(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.10g", v);
  return buffer;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Iqr(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    const double pos = p * (v.size() - 1);
    const size_t lo = static_cast<size_t>(pos);
    return lo + 1 < v.size() ? v[lo] + (pos - lo) * (v[lo + 1] - v[lo]) : v[lo];
  };
  return q(0.75) - q(0.25);
}

bool SameMaterials(const UwbModelParams& a, const UwbModelParams& b) {
  if (a.materials.size() != b.materials.size()) return false;
  for (const auto& [name, m] : a.materials) {
    const auto it = b.materials.find(name);
    if (it == b.materials.end() || it->second.attenuation_db != m.attenuation_db ||
        it->second.bias_scale != m.bias_scale) {
      return false;
    }
  }
  return true;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// ---- the readers on small synthetic files ----------------------------------------------

TEST(CalibrationTest, JaronFontaineReaderOnSyntheticFiles) {
  TempDir dir;
  WriteFile(dir.File("meta_X.csv"), ",channel,prf\n0,1,64\n");
  std::ostringstream f;
  f << "\xEF\xBB\xBF"
    << "CIRpower,RXPACC,RX_power,FP_power,estimated_range,distance_GT,label\n";
  // LoS on an exact path-loss line rx = -75 - 12 log10(d), C from the formula.
  const double n_pre = 1000.0;
  for (double d_mm : {2000.0, 4000.0, 8000.0, 16000.0}) {
    for (int k = 0; k < 6; ++k) {
      const double rx = -75.0 - 12.0 * std::log10(d_mm / 1000.0);
      f << Num(FormulaCir(rx, n_pre)) << "," << n_pre << "," << Num(rx) << "," << Num(rx - 2.0)
        << "," << d_mm + 10.0 * k << "," << d_mm << ",0\r\n";
    }
  }
  for (int k = 0; k < 3; ++k) {  // NLoS: +300 mm, rx 6 dB under the LoS line at 4 m
    const double rx = -75.0 - 12.0 * std::log10(4.0) - 6.0;
    f << Num(FormulaCir(rx, n_pre)) << ",1000," << Num(rx) << "," << Num(rx - 8.0)
      << ",4300,4000,1\n";
  }
  f << "1,2,x,4,5,6,0\n";  // not a number
  f << "1,2,3,4,5,6,2\n";  // label neither 0 nor 1
  f << "1,2,3,4,5\n";      // short
  f << "\n";               // blank: not a row
  WriteFile(dir.File("features_X.csv"), f.str());

  const UwbLinkStats s = JaronFontaineStats(dir.path(), {"features_X.csv"});
  EXPECT_EQ(s.n_los, 24);
  EXPECT_EQ(s.n_nlos, 3);
  EXPECT_EQ(s.n_rows_skipped, 3);
  EXPECT_NEAR(s.los_err_median_m, 0.025, 1e-9);  // mm -> m
  EXPECT_NEAR(s.nlos_err_median_m, 0.3, 1e-9);
  EXPECT_NEAR(s.los_rx_minus_fp_median_db, 2.0, 1e-6);
  EXPECT_NEAR(s.nlos_rx_minus_fp_median_db, 8.0, 1e-6);
  EXPECT_NEAR(s.p0_dbm, -75.0, 1e-6);
  EXPECT_NEAR(s.path_loss_exponent, 1.2, 1e-6);
  EXPECT_NEAR(s.path_loss_rms_db, 0.0, 1e-6);
  EXPECT_NEAR(s.nlos_excess_loss_median_db, 6.0, 1e-6);
  EXPECT_DOUBLE_EQ(s.max_los_range_m, 16.0);
  EXPECT_NEAR(s.range_within_link_sigma_m, 0.0171, 1e-3);  // 0..50 mm in 10 mm steps
  EXPECT_DOUBLE_EQ(s.preamble_count_median, 1000.0);
  ASSERT_EQ(s.rx_formula_checks.size(), 1u);
  EXPECT_EQ(s.rx_formula_checks[0].n, 27);
  EXPECT_DOUBLE_EQ(s.rx_formula_checks[0].prf_mhz, 64.0);
  EXPECT_LT(s.rx_formula_residual_p90_db, 1e-6);

  EXPECT_THROW(JaronFontaineStats(dir.path(), {"features_missing.csv"}), DataError);
  WriteFile(dir.File("meta_Y.csv"), ",prf\n0,64\n");
  WriteFile(dir.File("features_Y.csv"), "RX_power,label\n-80,0\n");
  try {
    JaronFontaineStats(dir.path(), {"features_Y.csv"});
    FAIL() << "expected a missing-column error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("features_Y.csv"), std::string::npos) << e.what();
  }
}

TEST(CalibrationTest, CucudasluvReaderOnSyntheticFiles) {
  TempDir dir;
  const std::string header =
      "timestamp,Distance,Max Growth CIR,Rx Preamble Count,RSSI(dBm),RSSI_fp(dBm),anchor_id\n";
  auto row = [](double range, double rx, double fp) {
    return "1.5," + Num(range) + "," + Num(FormulaCir(rx, 230.0)) + ",230," + Num(rx) + "," +
           Num(fp) + ",12\n";
  };
  const fs::path los = fs::path(dir.path()) / "Static_measurements/LOS/height_100.0cm";
  const fs::path nlos = fs::path(dir.path()) / "Static_measurements/NLOS/height_50.0cm";
  fs::create_directories(los);
  fs::create_directories(nlos);
  WriteFile((los / "2m.csv").string(), header + row(2.05, -79, -80) + row(2.07, -79, -80) +
                                           "Distance Mean,2.06\nRSSI(dBm) Std,0.1\n");
  WriteFile((los / "20m.csv").string(), header + row(20.2, -82, -82.5) +
                                            "1.5,20.1,a Growth CIR: 2598,230,-82,-83,12\n" +
                                            "1.5,20.1,7000,230,-inf,-83,12\n" + "1.5,20.1\n");
  WriteFile((nlos / "10m.csv").string(), header + row(10.4, -90, -95) + row(10.6, -91, -97));
  const UwbLinkStats s = CucudasluvStaticStats(dir.path());
  EXPECT_EQ(s.n_los, 3);
  EXPECT_EQ(s.n_nlos, 2);
  EXPECT_EQ(s.n_rows_skipped, 5);
  EXPECT_EQ(s.n_trailer_rows_skipped, 2);
  EXPECT_NEAR(s.los_err_median_m, 0.07, 1e-9);
  EXPECT_NEAR(s.nlos_err_median_m, 0.5, 1e-9);
  EXPECT_NEAR(s.nlos_rx_minus_fp_median_db, 5.5, 1e-9);
  EXPECT_DOUBLE_EQ(s.max_los_range_m, 20.0);
  EXPECT_NEAR(s.path_loss_exponent, 3.0 / 10.0, 1e-9);  // -79 at 2 m, -82 at 20 m
  EXPECT_LT(s.rx_formula_residual_p90_db, 1e-6);

  EXPECT_THROW(CucudasluvStaticStats(dir.File("nowhere")), DataError);
  WriteFile((nlos / "ten.csv").string(), header);
  EXPECT_THROW(CucudasluvStaticStats(dir.path()), DataError);
}

// ---- simulated statistics and the fit on a known model ---------------------------------

UwbModelParams KnownModel() {
  UwbModelParams p;
  p.los_bias_m = -0.03;
  p.los_sigma_m = 0.1;
  p.nlos_bias_per_wall_m = 0.08;
  p.nlos_bias_log_sigma = 1.2;
  p.nlos_sigma_per_wall_m = 0.05;
  p.p0_dbm = -75.0;
  p.path_loss_exponent = 1.2;
  p.power_sigma_db = 0.7;
  p.los_rx_minus_fp_db = 2.5;
  p.los_rx_minus_fp_sigma_db = 1.5;
  p.nlos_rx_minus_fp_per_wall_db = 3.5;
  p.nlos_rx_minus_fp_sigma_db = 3.5;
  p.preamble_count_mean = 1000.0;
  p.preamble_count_sigma = 200.0;
  p.sensitivity_dbm = -110.0;
  p.materials["reference"] = {0.0, 1.0};
  return p;
}

// LoS links at 2-25 m and NLoS links through 1 or 2 reference walls (half each).
Recording SimulatedRecording(const UwbModelParams& params, int n_per_class) {
  const UwbChannelModel model(params);
  std::mt19937_64 rng(17);
  Recording rec;
  rec.meta.prf_mhz = params.prf_mhz;
  for (int i = 0; i < 2 * n_per_class; ++i) {
    LinkGeometry link;
    link.distance_m = 2.0 + 23.0 * (i % 97) / 96.0;
    if (i % 2 == 1) {
      link.nlos = true;
      link.walls_crossed = (i / 2) % 2 + 1;
      link.materials.assign(link.walls_crossed, "reference");
    }
    const auto obs = model.Sample(link, rng);
    if (!obs) continue;
    UwbRange r;
    r.t_ns = i * 1000;
    r.agent = "a";
    r.anchor = "A1";
    r.range_m = obs->range_m;
    r.cir_power = obs->cir_power;
    r.preamble_count = obs->preamble_count;
    r.rx_power_dbm = obs->rx_power_dbm;
    r.fp_power_dbm = obs->fp_power_dbm;
    rec.uwb.push_back(r);
    rec.uwb_truth.push_back(
        {r.t_ns, r.agent, r.anchor, link.nlos, link.walls_crossed, link.distance_m});
  }
  return rec;
}

TEST(CalibrationTest, SimulatedStatsRecoverTheModel) {
  const UwbModelParams p = KnownModel();
  Recording rec = SimulatedRecording(p, 6000);
  UwbRange orphan = rec.uwb.front();
  orphan.t_ns = -1;  // no truth row
  rec.uwb.push_back(orphan);
  const UwbLinkStats s = SimulatedStats(rec);
  EXPECT_EQ(s.n_los, 6000);
  EXPECT_EQ(s.n_nlos, 6000);
  EXPECT_EQ(s.n_rows_skipped, 1);
  EXPECT_NEAR(s.los_err_median_m, p.los_bias_m, 0.005);
  EXPECT_NEAR(s.los_err_iqr_m / 1.349, p.los_sigma_m, 0.005);
  EXPECT_GT(s.nlos_err_median_m, s.los_err_median_m + p.nlos_bias_per_wall_m);
  EXPECT_NEAR(s.los_rx_minus_fp_median_db, p.los_rx_minus_fp_db, 0.1);
  EXPECT_NEAR(s.nlos_rx_minus_fp_median_db,
              p.los_rx_minus_fp_db + 1.5 * p.nlos_rx_minus_fp_per_wall_db, 0.3);
  EXPECT_NEAR(s.p0_dbm, p.p0_dbm, 0.1);
  EXPECT_NEAR(s.path_loss_exponent, p.path_loss_exponent, 0.01);
  EXPECT_NEAR(s.path_loss_rms_db, p.power_sigma_db, 0.05);
  EXPECT_LT(s.rx_formula_residual_p90_db, 1e-9);
  EXPECT_NEAR(s.max_los_range_m, 25.0, 1e-9);
  EXPECT_THROW(SimulatedStats(Recording{}), DataError);
}

TEST(CalibrationTest, FitRecoversAKnownModelFromItsStatistics) {
  const UwbModelParams truth = KnownModel();
  UwbLinkStats s = SimulatedStats(SimulatedRecording(truth, 8000));
  s.rx_within_link_sigma_db = truth.power_sigma_db;  // a recording has no static links
  UwbModelParams base = truth;
  base.materials["extra"] = {5.0, 2.0};
  const UwbModelParams fit = FitUwbModel({s}, base);
  EXPECT_TRUE(SameMaterials(fit, base));
  EXPECT_NEAR(fit.los_bias_m, truth.los_bias_m, 0.005);
  EXPECT_NEAR(fit.los_sigma_m, truth.los_sigma_m, 0.005);
  EXPECT_NEAR(fit.nlos_bias_per_wall_m, truth.nlos_bias_per_wall_m, 0.02);
  EXPECT_NEAR(fit.nlos_bias_log_sigma, truth.nlos_bias_log_sigma, 0.25);
  EXPECT_NEAR(fit.nlos_sigma_per_wall_m, truth.nlos_sigma_per_wall_m, 0.04);
  EXPECT_NEAR(fit.los_rx_minus_fp_db, truth.los_rx_minus_fp_db, 0.1);
  EXPECT_NEAR(fit.nlos_rx_minus_fp_per_wall_db, truth.nlos_rx_minus_fp_per_wall_db, 0.25);
  EXPECT_NEAR(fit.nlos_rx_minus_fp_sigma_db, truth.nlos_rx_minus_fp_sigma_db, 0.4);
  EXPECT_NEAR(fit.p0_dbm, truth.p0_dbm, 0.1);
  EXPECT_NEAR(fit.path_loss_exponent, truth.path_loss_exponent, 0.01);
  EXPECT_NEAR(fit.preamble_count_mean, truth.preamble_count_mean, 10.0);
  EXPECT_NEAR(fit.preamble_count_sigma, truth.preamble_count_sigma, 15.0);
  EXPECT_NEAR(fit.sensitivity_dbm,
              fit.p0_dbm - 10.0 * fit.link_path_loss_exponent * std::log10(38.0),
              0.01);  // the fit rounds to 4 significant digits
  // The reference-mix quantiles of the fit match the statistics it was fitted to.
  const NlosErrorQuantiles q = ReferenceNlosErrorQuantiles(fit);
  EXPECT_NEAR(q.median_m, s.nlos_err_median_m, 0.003);
  EXPECT_NEAR(q.p75_m - q.p25_m, s.nlos_err_iqr_m, 0.005);
  EXPECT_THROW(FitUwbModel({UwbLinkStats{}}, base), DataError);
}

// ---- the real data ------------------------------------------------------------------------

void LogStats(const UwbLinkStats& s) {
  std::printf("[stats] %s: LoS %d NLoS %d skipped %d (trailers %d)\n", s.source.c_str(), s.n_los,
              s.n_nlos, s.n_rows_skipped, s.n_trailer_rows_skipped);
  std::printf("[stats]   LoS err median %.4f IQR %.4f p10 %.4f p90 %.4f m\n", s.los_err_median_m,
              s.los_err_iqr_m, s.los_err_p10_m, s.los_err_p90_m);
  std::printf("[stats]   NLoS err median %.4f IQR %.4f p10 %.4f p90 %.4f m\n", s.nlos_err_median_m,
              s.nlos_err_iqr_m, s.nlos_err_p10_m, s.nlos_err_p90_m);
  std::printf("[stats]   rx-fp median LoS %.3f (IQR %.3f) NLoS %.3f (IQR %.3f) dB\n",
              s.los_rx_minus_fp_median_db, s.los_rx_minus_fp_iqr_db, s.nlos_rx_minus_fp_median_db,
              s.nlos_rx_minus_fp_iqr_db);
  std::printf(
      "[stats]   LoS fit p0 %.3f dBm n %.4f (%d rows, %.1f-%.1f m, rms %.2f dB), NLoS "
      "excess loss %.2f dB, max LoS range %.1f m\n",
      s.p0_dbm, s.path_loss_exponent, s.path_loss_n, s.path_loss_min_m, s.path_loss_max_m,
      s.path_loss_rms_db, s.nlos_excess_loss_median_db, s.max_los_range_m);
  std::printf(
      "[stats]   within-link std rx %.3f dB range %.4f m; preamble N median %.0f IQR %.0f\n",
      s.rx_within_link_sigma_db, s.range_within_link_sigma_m, s.preamble_count_median,
      s.preamble_count_iqr);
  for (const RxFormulaCheck& c : s.rx_formula_checks) {
    std::printf(
        "[stats]   rx formula - reported (%s, PRF %.0f): median %.4f |.| median %.4f "
        "p90 %.4f dB, %d rows, %d unusable\n",
        c.file.c_str(), c.prf_mhz, c.residual_median_db, c.abs_residual_median_db,
        c.abs_residual_p90_db, c.n, c.n_unusable);
  }
}

TEST(CalibrationTest, JaronFontaineRealStatistics) {
  if (!SharedDataAvailable(kJaron)) GTEST_SKIP() << "real data absent: " << SharedDataPath(kJaron);
  const auto start = std::chrono::steady_clock::now();
  const UwbLinkStats s = JaronFontaineStats(SharedDataPath(kJaron));
  const double seconds = Seconds(start);
  std::printf("[stats] JaronFontaineStats read in %.3f s\n", seconds);
  LogStats(s);
  EXPECT_EQ(s.n_los, 5022 + 3925);  // NOTES.md: IIoT_19 5,022 LoS / 12,138 NLoS, IIoT_20 all LoS
  EXPECT_EQ(s.n_nlos, 12138);
  EXPECT_EQ(s.n_rows_skipped, 0);
  EXPECT_GT(s.los_err_median_m, -0.15);
  EXPECT_LT(s.los_err_median_m, 0.1);
  EXPECT_GT(s.nlos_err_median_m, s.los_err_median_m + 0.05);
  EXPECT_GT(s.nlos_err_iqr_m, s.los_err_iqr_m);
  EXPECT_GT(s.nlos_rx_minus_fp_median_db, s.los_rx_minus_fp_median_db + 3.0);
  EXPECT_GT(s.nlos_excess_loss_median_db, 2.0);
  EXPECT_GT(s.path_loss_exponent, 0.5);
  EXPECT_LT(s.path_loss_exponent, 3.0);
  EXPECT_GT(s.p0_dbm, -90.0);
  EXPECT_LT(s.p0_dbm, -60.0);
  EXPECT_GT(s.max_los_range_m, 20.0);
  // IIoT_19 (the primary file, PRF 64 per meta_IIoT_19.csv): the chip's RX_power follows
  // the user manual's formula from CIRpower and RXPACC.
  ASSERT_EQ(s.rx_formula_checks.size(), 2u);
  EXPECT_DOUBLE_EQ(s.rx_formula_checks[0].prf_mhz, 64.0);
  EXPECT_LT(s.rx_formula_residual_median_db, 1.0);
  EXPECT_LT(s.rx_formula_residual_p90_db, 1.5);
  std::printf("[stats] rx formula residual IIoT_19: |.| median %.3f dB, p90 %.3f dB\n",
              s.rx_formula_residual_median_db, s.rx_formula_residual_p90_db);
}

TEST(CalibrationTest, CucudasluvRealStatistics) {
  if (!SharedDataAvailable(kCucu)) GTEST_SKIP() << "real data absent: " << SharedDataPath(kCucu);
  const auto start = std::chrono::steady_clock::now();
  const UwbLinkStats s = CucudasluvStaticStats(SharedDataPath(kCucu));
  const double seconds = Seconds(start);
  std::printf("[stats] CucudasluvStaticStats read in %.3f s\n", seconds);
  LogStats(s);
  EXPECT_EQ(s.n_los + s.n_nlos + s.n_rows_skipped, 71595);  // NOTES.md row total
  EXPECT_GT(s.n_rows_skipped, 4400);
  EXPECT_LT(s.n_rows_skipped, 4600);
  EXPECT_GT(s.n_los, 30000);
  EXPECT_GT(s.n_nlos, 30000);
  EXPECT_GT(s.los_err_median_m, 0.0);
  EXPECT_LT(s.los_err_median_m, 0.5);
  EXPECT_GT(s.nlos_err_median_m, s.los_err_median_m);
  EXPECT_DOUBLE_EQ(s.max_los_range_m, 60.0);
  // The DWM1001's RSSI is the DW1000 formula with A = 121.74 (PRF 64), to its 0.01 dB rounding.
  EXPECT_LT(s.rx_formula_residual_p90_db, 0.01);
}

UwbModelParams FitFromData() {
  std::vector<UwbLinkStats> real = {JaronFontaineStats(SharedDataPath(kJaron))};
  if (SharedDataAvailable(kCucu)) real.push_back(CucudasluvStaticStats(SharedDataPath(kCucu)));
  return FitUwbModel(real, LoadUwbModelParams(SourcePath(kConfig)));
}

TEST(CalibrationTest, FitOnRealDataReproducesTheRealDistributions) {
  if (!SharedDataAvailable(kJaron)) GTEST_SKIP() << "real data absent: " << SharedDataPath(kJaron);
  const UwbLinkStats real = JaronFontaineStats(SharedDataPath(kJaron));
  UwbModelParams p = FitUwbModel({real}, LoadUwbModelParams(SourcePath(kConfig)));
  p.materials["reference"] = {0.0, 1.0};
  const UwbChannelModel model(p);
  std::mt19937_64 rng(99);
  std::vector<double> los, nlos, los_pd, nlos_pd;
  for (int i = 0; i < 20000; ++i) {
    LinkGeometry link;
    link.distance_m = 8.0;
    if (i % 2 == 1) {  // the fit's assumption: NLoS links cross 1 or 2 walls, half each
      link.nlos = true;
      link.walls_crossed = (i / 2) % 2 + 1;
      link.materials.assign(link.walls_crossed, "reference");
    }
    const auto obs = model.Sample(link, rng);
    ASSERT_TRUE(obs.has_value());
    (link.nlos ? nlos : los).push_back(obs->range_m - link.distance_m);
    (link.nlos ? nlos_pd : los_pd).push_back(obs->rx_power_dbm - obs->fp_power_dbm);
  }
  std::printf(
      "[fit] simulated LoS err median %.4f IQR %.4f | NLoS median %.4f IQR %.4f | rx-fp "
      "LoS %.2f NLoS %.2f\n",
      Median(los), Iqr(los), Median(nlos), Iqr(nlos), Median(los_pd), Median(nlos_pd));
  EXPECT_NEAR(Median(los), real.los_err_median_m, 0.005);
  EXPECT_NEAR(Iqr(los), real.los_err_iqr_m, 0.01);
  EXPECT_NEAR(Median(nlos), real.nlos_err_median_m, 0.01);
  EXPECT_NEAR(Iqr(nlos), real.nlos_err_iqr_m, 0.015);
  EXPECT_NEAR(Median(los_pd), real.los_rx_minus_fp_median_db, 0.15);
  EXPECT_NEAR(Median(nlos_pd), real.nlos_rx_minus_fp_median_db, 0.3);
}

// Per-field tolerance between the committed file and the fit re-derived from the data.
bool Close(double committed, double refit) {
  return std::abs(committed - refit) <= 2e-3 + 1e-2 * std::abs(refit);
}

struct FittedField {
  const char* name;
  double UwbModelParams::*member;
};

// Every field FitUwbModel sets (prf_mhz and the materials are kept from its base).
constexpr FittedField kFittedFields[] = {
    {"los_bias_m", &UwbModelParams::los_bias_m},
    {"los_sigma_m", &UwbModelParams::los_sigma_m},
    {"nlos_bias_per_wall_m", &UwbModelParams::nlos_bias_per_wall_m},
    {"nlos_bias_log_sigma", &UwbModelParams::nlos_bias_log_sigma},
    {"nlos_sigma_per_wall_m", &UwbModelParams::nlos_sigma_per_wall_m},
    {"p0_dbm", &UwbModelParams::p0_dbm},
    {"path_loss_exponent", &UwbModelParams::path_loss_exponent},
    {"power_sigma_db", &UwbModelParams::power_sigma_db},
    {"los_rx_minus_fp_db", &UwbModelParams::los_rx_minus_fp_db},
    {"los_rx_minus_fp_sigma_db", &UwbModelParams::los_rx_minus_fp_sigma_db},
    {"nlos_rx_minus_fp_per_wall_db", &UwbModelParams::nlos_rx_minus_fp_per_wall_db},
    {"nlos_rx_minus_fp_sigma_db", &UwbModelParams::nlos_rx_minus_fp_sigma_db},
    {"preamble_count_mean", &UwbModelParams::preamble_count_mean},
    {"preamble_count_sigma", &UwbModelParams::preamble_count_sigma},
    {"link_path_loss_exponent", &UwbModelParams::link_path_loss_exponent},
    {"sensitivity_dbm", &UwbModelParams::sensitivity_dbm},
};

TEST(CalibrationTest, CommittedConfigMatchesData) {
  if (!SharedDataAvailable(kJaron)) GTEST_SKIP() << "real data absent: " << SharedDataPath(kJaron);
  const UwbModelParams committed = LoadUwbModelParams(SourcePath(kConfig));
  const UwbModelParams refit = FitFromData();
  EXPECT_EQ(committed.prf_mhz, refit.prf_mhz);
  for (const FittedField& f : kFittedFields) {
    EXPECT_TRUE(Close(committed.*f.member, refit.*f.member))
        << f.name << ": committed " << committed.*f.member << ", the data gives " << refit.*f.member
        << " (regenerate: rovar calibrate --out " << kConfig << ")";
  }
  EXPECT_TRUE(SameMaterials(committed, refit));
}

TEST(CalibrationTest, WrittenModelFileLoadsBackEqual) {
  if (!SharedDataAvailable(kJaron)) GTEST_SKIP() << "real data absent: " << SharedDataPath(kJaron);
  const std::vector<UwbLinkStats> real = {JaronFontaineStats(SharedDataPath(kJaron))};
  const UwbModelParams fit = FitUwbModel(real, LoadUwbModelParams(SourcePath(kConfig)));
  TempDir dir;
  WriteFittedUwbModel(real, fit, dir.File("fit.yaml"));
  EXPECT_TRUE(LoadUwbModelParams(dir.File("fit.yaml")) == fit);
  EXPECT_NE(ReadFile(dir.File("fit.yaml")).find("rovar calibrate"), std::string::npos);
}

}  // namespace
}  // namespace rovar::sim
