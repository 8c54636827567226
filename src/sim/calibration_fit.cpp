// Fit of the UWB channel model to real statistics (calibration.cpp computes them).
//
// FitUwbModel, real[0] = primary DW1000 source:
// - los_bias_m, los_sigma_m = median and IQR / 1.349 of the LoS error (robust Gaussian).
// - NLoS: the real sets have no wall counts. ASSUMPTION: a real NLoS link crosses 1 or 2
//   walls (half each, 1.5 on average) of the reference material (bias_scale 1). A
//   fixed-seed Monte Carlo of the model's NLoS error on that mix then matches the real
//   NLoS median and IQR exactly (nlos_bias_per_wall_m and nlos_sigma_per_wall_m) and the
//   p90 as well as it can (nlos_bias_log_sigma: the heavy right tail), with the p90
//   given up first when all three cannot be met.
// - rx - fp: LoS mean and std = median and IQR / 1.349; per wall = (NLoS median - LoS
//   median) / 1.5; the NLoS std removes the spread of the 1-2 wall mix from IQR / 1.349.
// - p0_dbm, path_loss_exponent from the primary LoS fit; power_sigma_db = the within-link
//   rx std (per-sample noise; the rms about the fit also holds static per-link shadowing,
//   which the model does not have).
// - preamble count mean and std = median and IQR / 1.349 of the real RXPACC.
// - sensitivity_dbm = the mean LoS link budget (physical n_link = 2, not the fitted n) at
//   38 m, so that half the LoS exchanges fail at 38 m and the LoS range ends at ~35-40 m
//   (paper Sec. 4.2.1); each wall then shortens the reach by 10^(att / (10 n_link)).

#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/sim/calibration.hpp"
#include "sim/calibration_stats.hpp"

namespace rovar::sim {
namespace {

using internal::Iqr;
using internal::Quantile;

constexpr double kIqrToSigma = 1.349;  // IQR of a unit Gaussian

double Round4(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.4g", v);
  return std::strtod(buffer, nullptr);
}
constexpr double kFitMeanWalls = 1.5;   // the 1-2 wall assumption (see above)
constexpr double kLosMaxRangeM = 38.0;  // paper: LoS range 35-40 m
constexpr int kFitSamplesPerWallCount = 4000;
constexpr uint64_t kFitSeed = 20240601;

// Fixed-seed standard normals for the NLoS error on the reference mix (half 1-wall, half
// 2-wall links, bias_scale 1), drawn once so every evaluation uses the same numbers
// (common random numbers make the quantiles smooth in the parameters).
class NlosMix {
 public:
  NlosMix() {
    std::mt19937_64 rng(kFitSeed);
    std::normal_distribution<double> normal(0.0, 1.0);
    const int n = 2 * kFitSamplesPerWallCount;
    z_.resize(n);
    for (int i = 0; i < n; ++i) {
      for (double& z : z_[i]) z = normal(rng);
    }
  }
  int Walls(int i) const { return i < kFitSamplesPerWallCount ? 1 : 2; }

  // Sets the per-sample terms for a log-sigma: err = c + b * L.
  void SetLogSigma(double log_sigma) {
    log_sum_.resize(z_.size());
    for (size_t i = 0; i < z_.size(); ++i) {
      log_sum_[i] = std::exp(log_sigma * z_[i][1]);
      if (Walls(static_cast<int>(i)) == 2) log_sum_[i] += std::exp(log_sigma * z_[i][2]);
    }
  }
  const std::vector<double>& Errors(double los_bias, double los_sigma, double b, double sw) {
    err_.resize(z_.size());
    for (size_t i = 0; i < z_.size(); ++i) {
      const double w = Walls(static_cast<int>(i));
      err_[i] = los_bias + los_sigma * z_[i][0] + b * log_sum_[i] + sw * std::sqrt(w) * z_[i][3];
    }
    return err_;
  }

 private:
  std::vector<std::array<double, 4>> z_;
  std::vector<double> log_sum_, err_;
};

// Root of an increasing f on [lo, hi] by regula falsi with the Illinois modification,
// to |f| <= f_tol; an end point when f has no sign change there.
template <typename F>
double SolveIncreasing(F f, double lo, double hi, double f_tol) {
  double f_lo = f(lo), f_hi = f(hi);
  if (f_lo >= 0.0) return lo;
  if (f_hi <= 0.0) return hi;
  int side = 0;
  double x = lo;
  for (int i = 0; i < 60 && hi - lo > 1e-9; ++i) {
    x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    const double fx = f(x);
    if (std::abs(fx) <= f_tol) return x;
    if (fx < 0.0) {
      lo = x;
      f_lo = fx;
      if (side == -1) f_hi *= 0.5;
      side = -1;
    } else {
      hi = x;
      f_hi = fx;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  return x;
}

struct NlosFit {
  double b = 0.0, log_sigma = 0.0, sw = 0.0;
};

NlosFit FitNlos(double los_bias, double los_sigma, double median, double iqr, double p90) {
  NlosMix mix;
  // For a log-sigma and a spread: the bias b that matches the median.
  auto solve_b = [&](double sw) {
    return SolveIncreasing(
        [&](double b) { return Quantile(mix.Errors(los_bias, los_sigma, b, sw), 0.5) - median; },
        0.0, 5.0, 1e-5);
  };
  auto iqr_at = [&](double sw) { return Iqr(mix.Errors(los_bias, los_sigma, solve_b(sw), sw)); };
  // For a log-sigma: the spread that matches the IQR (0 when the tail alone is too wide).
  auto solve_sw = [&](double s) {
    mix.SetLogSigma(s);
    return SolveIncreasing([&](double sw) { return iqr_at(sw) - iqr; }, 0.0, 1.0, 1e-5);
  };
  // The largest log-sigma whose IQR can still be met (with sw = 0).
  const double s_max = SolveIncreasing(
      [&](double s) {
        mix.SetLogSigma(s);
        return iqr_at(0.0) - iqr;
      },
      0.0, 3.0, 1e-5);
  NlosFit fit;
  fit.log_sigma = SolveIncreasing(
      [&](double s) {
        const double sw = solve_sw(s);
        return Quantile(mix.Errors(los_bias, los_sigma, solve_b(sw), sw), 0.9) - p90;
      },
      0.0, s_max, 1e-4);
  fit.sw = solve_sw(fit.log_sigma);
  fit.b = solve_b(fit.sw);
  return fit;
}

std::string Fixed(double value, int decimals) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

}  // namespace

NlosErrorQuantiles ReferenceNlosErrorQuantiles(const UwbModelParams& params) {
  NlosMix mix;
  mix.SetLogSigma(params.nlos_bias_log_sigma);
  const std::vector<double>& err =
      mix.Errors(params.los_bias_m, params.los_sigma_m, params.nlos_bias_per_wall_m,
                 params.nlos_sigma_per_wall_m);
  NlosErrorQuantiles q;
  q.p10_m = Quantile(err, 0.1);
  q.p25_m = Quantile(err, 0.25);
  q.median_m = Quantile(err, 0.5);
  q.p75_m = Quantile(err, 0.75);
  q.p90_m = Quantile(err, 0.9);
  return q;
}

UwbModelParams FitUwbModel(const std::vector<UwbLinkStats>& real, const UwbModelParams& base) {
  CHECK(!real.empty()) << "FitUwbModel needs at least one real source";
  const UwbLinkStats& s = real.front();
  if (s.n_los == 0 || s.n_nlos == 0) {
    throw DataError("", 0, 0, s.source,
                    "FitUwbModel needs LoS and NLoS rows in the primary source");
  }
  if (!(s.path_loss_exponent > 0.0)) {
    throw DataError("", 0, 0, s.source, "the LoS path-loss fit gave no positive exponent");
  }
  UwbModelParams p = base;
  p.los_bias_m = s.los_err_median_m;
  p.los_sigma_m = s.los_err_iqr_m / kIqrToSigma;
  const NlosFit nlos =
      FitNlos(p.los_bias_m, p.los_sigma_m, s.nlos_err_median_m, s.nlos_err_iqr_m, s.nlos_err_p90_m);
  p.nlos_bias_per_wall_m = nlos.b;
  p.nlos_bias_log_sigma = nlos.log_sigma;
  p.nlos_sigma_per_wall_m = nlos.sw;

  p.los_rx_minus_fp_db = std::max(0.0, s.los_rx_minus_fp_median_db);
  p.los_rx_minus_fp_sigma_db = s.los_rx_minus_fp_iqr_db / kIqrToSigma;
  p.nlos_rx_minus_fp_per_wall_db =
      std::max(0.0, (s.nlos_rx_minus_fp_median_db - s.los_rx_minus_fp_median_db) / kFitMeanWalls);
  // A 50/50 mix of 1 and 2 walls spreads the means by per_wall / 2 (std).
  const double nlos_pd_sigma = s.nlos_rx_minus_fp_iqr_db / kIqrToSigma;
  const double mix_sigma = 0.5 * p.nlos_rx_minus_fp_per_wall_db;
  p.nlos_rx_minus_fp_sigma_db =
      std::sqrt(std::max(0.0, nlos_pd_sigma * nlos_pd_sigma - mix_sigma * mix_sigma));

  p.p0_dbm = s.p0_dbm;
  p.path_loss_exponent = s.path_loss_exponent;
  if (s.rx_within_link_sigma_db > 0.0) p.power_sigma_db = s.rx_within_link_sigma_db;
  if (s.preamble_count_median > 0.0) {
    p.preamble_count_mean = std::clamp(s.preamble_count_median, 16.0, 4096.0);
    p.preamble_count_sigma = s.preamble_count_iqr / kIqrToSigma;
  }
  p.sensitivity_dbm = p.p0_dbm - 10.0 * p.link_path_loss_exponent * std::log10(kLosMaxRangeM);
  // Four significant digits: far finer than the data supports, and a readable file.
  for (double* v : {&p.los_bias_m, &p.los_sigma_m, &p.nlos_bias_per_wall_m, &p.nlos_bias_log_sigma,
                    &p.nlos_sigma_per_wall_m, &p.los_rx_minus_fp_db, &p.los_rx_minus_fp_sigma_db,
                    &p.nlos_rx_minus_fp_per_wall_db, &p.nlos_rx_minus_fp_sigma_db, &p.p0_dbm,
                    &p.path_loss_exponent, &p.power_sigma_db, &p.preamble_count_mean,
                    &p.preamble_count_sigma, &p.sensitivity_dbm}) {
    *v = Round4(*v);
  }
  std::string error;
  if (!p.IsValid(&error)) throw DataError("", 0, 0, s.source, "fitted model invalid: " + error);
  return p;
}

std::string FitSummary(const std::vector<UwbLinkStats>& real, const UwbModelParams& fitted) {
  std::ostringstream o;
  o << "# Real statistics (range error = range - true distance, m; median [IQR] p10..p90):\n";
  for (const UwbLinkStats& s : real) {
    o << "# - " << s.source << ":\n#     " << s.n_los << " LoS / " << s.n_nlos << " NLoS rows, "
      << s.n_rows_skipped << " malformed rows skipped";
    if (s.n_trailer_rows_skipped > 0) o << " (" << s.n_trailer_rows_skipped << " summary trailers)";
    o << "\n#     LoS error " << Fixed(s.los_err_median_m, 3) << " [" << Fixed(s.los_err_iqr_m, 3)
      << "] " << Fixed(s.los_err_p10_m, 3) << ".." << Fixed(s.los_err_p90_m, 3) << ", NLoS error "
      << Fixed(s.nlos_err_median_m, 3) << " [" << Fixed(s.nlos_err_iqr_m, 3) << "] "
      << Fixed(s.nlos_err_p10_m, 3) << ".." << Fixed(s.nlos_err_p90_m, 3) << "\n"
      << "#     rx - fp median LoS " << Fixed(s.los_rx_minus_fp_median_db, 2) << " dB, NLoS "
      << Fixed(s.nlos_rx_minus_fp_median_db, 2) << " dB; NLoS rx "
      << Fixed(s.nlos_excess_loss_median_db, 2) << " dB under the LoS fit (median)\n"
      << "#     LoS fit p0 " << Fixed(s.p0_dbm, 2) << " dBm, n " << Fixed(s.path_loss_exponent, 3)
      << " (" << s.path_loss_n << " rows, " << Fixed(s.path_loss_min_m, 1) << "-"
      << Fixed(s.path_loss_max_m, 1) << " m, rms " << Fixed(s.path_loss_rms_db, 2) << " dB)\n"
      << "#     within-link std rx " << Fixed(s.rx_within_link_sigma_db, 2) << " dB, range "
      << Fixed(s.range_within_link_sigma_m, 3) << " m; longest LoS range "
      << Fixed(s.max_los_range_m, 1) << " m\n";
    for (const RxFormulaCheck& c : s.rx_formula_checks) {
      o << "#     rx formula (A at " << c.prf_mhz << " MHz) - reported rx, " << c.file
        << ":\n#       median " << Fixed(c.residual_median_db, 3) << " dB, |.| median "
        << Fixed(c.abs_residual_median_db, 3) << " p90 " << Fixed(c.abs_residual_p90_db, 3)
        << " dB over " << c.n << " rows\n";
    }
  }
  const NlosErrorQuantiles q = ReferenceNlosErrorQuantiles(fitted);
  auto los_at = [&](double d_m) {
    return fitted.p0_dbm - 10.0 * fitted.path_loss_exponent * std::log10(d_m);
  };
  o << "# Fit (FitUwbModel, src/sim/calibration.cpp), primary source = the first above:\n"
    << "# - LoS error ~ N(median, IQR / 1.349).\n"
    << "# - NLoS: the real sets have no wall counts; ASSUMED half 1-wall, half 2-wall links\n"
    << "#   (1.5 walls on average) of bias_scale 1. The model then gives NLoS error\n#   "
    << Fixed(q.median_m, 3) << " [" << Fixed(q.p75_m - q.p25_m, 3) << "] " << Fixed(q.p10_m, 3)
    << ".." << Fixed(q.p90_m, 3) << " (median and IQR matched, p90 as far as it goes).\n"
    << "#   The same assumption puts the real NLoS excess loss at "
    << Fixed(real.front().nlos_excess_loss_median_db / kFitMeanWalls, 1)
    << " dB per reference wall\n#   (compare the material table).\n"
    << "# - rx - fp: LoS N(median, IQR / 1.349); per wall = (NLoS - LoS median) / 1.5.\n"
    << "# - p0, n: the primary LoS fit. n < 2: the reported rx is nearly flat below ~6 m\n"
    << "#   (likely the DW1000 estimate compressing strong signals), so the fit is an\n"
    << "#   effective one for the reported power. power_sigma_db = within-link rx std (the\n"
    << "#   rms about the fit also holds static per-link shadowing, not modelled).\n"
    << "# - sensitivity_dbm = mean LoS link budget (n_link "
    << Fixed(fitted.link_path_loss_exponent, 1) << ", physical) at " << Fixed(kLosMaxRangeM, 0)
    << " m: LoS range ends at ~35-40 m (paper Sec. 4.2.1);\n#   a wall of A dB shortens it by "
       "10^(A / "
    << Fixed(10.0 * fitted.link_path_loss_exponent, 0) << ").\n"
    << "# Paper cross-check (Sec. 4.2.1): mean LoS rx at 30 m = " << Fixed(los_at(30.0), 1)
    << " dBm (paper: above -90);\n#   at 15 m less the real NLoS excess loss: "
    << Fixed(los_at(15.0) - real.front().nlos_excess_loss_median_db, 1)
    << " dBm (paper: below -95).\n"
    << "# Materials are not fitted (kept from the previous file). Through-wall loss at 3-7 GHz,\n"
    << "# normal incidence, rounded: Safaai-Jazi, Riad, Muqaibel, Bayram, \"Through-the-wall\n"
    << "# propagation and material characterization\", Virginia Tech / DARPA NETEX report (2002),\n"
    << "# and Muqaibel et al., IEE Proc. Microw. Antennas Propag. 152(6), 2005; W. C. Stone,\n"
    << "# NISTIR 6055 (1997); ITU-R P.2040. bias_scale scales the fitted per-wall NLoS excess;\n"
    << "# it is our choice, not measured: drywall = 1 (the real NLoS links are taken as 1-2\n"
    << "# interior-wall-like obstructions), denser and lossier materials larger.\n";
  return o.str();
}

void WriteFittedUwbModel(const std::vector<UwbLinkStats>& real,
                         const UwbModelParams& fitted,
                         const std::string& path) {
  const std::string tmp = path + ".tmp";
  SaveUwbModelParams(fitted, tmp);
  std::ifstream in(tmp);
  std::stringstream body;
  body << in.rdbuf();
  in.close();
  std::remove(tmp.c_str());
  std::ofstream out(path, std::ios::binary);
  if (!out) throw DataError(path, 0, 0, "", "cannot write the fitted model");
  out << "# UWB channel model of the simulator, fitted to real DW1000 data. Strict: every key\n"
         "# must be present, no others. GENERATED by\n"
         "#   rovar calibrate --data ../shared/data --out config/sim/uwb_model.yaml\n"
         "# CalibrationTest.CommittedConfigMatchesData re-derives the fit from ../shared/data\n"
         "# and fails when this file drifts from it.\n"
         "# Note: every CIRpower in features_IIoT_20.csv is a multiple of 256 (the register's low\n"
         "# byte is lost), so the rx formula does not hold there; it holds for IIoT_19.\n#\n"
      << FitSummary(real, fitted) << "#\n"
      << body.str();
  if (!out) throw DataError(path, 0, 0, "", "cannot write the fitted model");
}

}  // namespace rovar::sim
