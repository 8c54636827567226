#pragma once
// Calibration of the UWB channel model against real DW1000 data in ../shared/data:
// the JaronFontaine IIoT sets (per-range diagnostics with LoS/NLoS labels and GT
// distance) and the cucudasluv static sweeps (LoS/NLoS, 2-60 m). Computes the real
// statistics, fits UwbModelParams to them, and computes the same statistics on a
// simulated recording so `rovar simulate --report` can put them side by side.

#include <string>
#include <vector>

#include "rovar/recording.hpp"
#include "rovar/sim/uwb_model.hpp"

namespace rovar::sim {

// One check of the user manual's P_rx = 10 log10(C 2^17 / N^2) - A against the received
// power the chip (or its firmware) reported, over the rows of one file or set.
struct RxFormulaCheck {
  std::string file;
  double prf_mhz = 64.0;                // selects A (from the set's meta data)
  int n = 0;                            // rows checked (C > 0 and N > 0)
  int n_unusable = 0;                   // rows with C <= 0 or N <= 0 (not checked)
  double residual_median_db = 0.0;      // formula - reported, signed median, dB
  double abs_residual_median_db = 0.0;  // |formula - reported|, median, dB
  double abs_residual_p90_db = 0.0;     // |formula - reported|, 90th percentile, dB
};

// Summary statistics of UWB links, computed the same way for real and simulated data.
// Range error = range - true distance (m); powers in dBm, power differences in dB.
struct UwbLinkStats {
  std::string source;
  int n_los = 0, n_nlos = 0;
  double los_err_median_m = 0.0, los_err_iqr_m = 0.0;  // range - true distance
  double nlos_err_median_m = 0.0, nlos_err_iqr_m = 0.0;
  double los_rx_minus_fp_median_db = 0.0;
  double nlos_rx_minus_fp_median_db = 0.0;
  double path_loss_exponent = 0.0;  // LoS fit of rx power vs log10 distance
  double p0_dbm = 0.0;              // LoS rx power at 1 m from the fit
  double max_los_range_m = 0.0;     // longest LoS range observed
  // Added by the calibration (0 where a source cannot give them):
  int n_rows_skipped = 0;          // malformed rows skipped (counted, never silent)
  int n_trailer_rows_skipped = 0;  // of those, per-file summary lines ("Distance Mean,...")
  double los_err_p10_m = 0.0, los_err_p90_m = 0.0;
  double nlos_err_p10_m = 0.0, nlos_err_p90_m = 0.0;
  double los_rx_minus_fp_iqr_db = 0.0, nlos_rx_minus_fp_iqr_db = 0.0;
  int path_loss_n = 0;                                  // LoS rows in the path-loss fit
  double path_loss_min_m = 0.0, path_loss_max_m = 0.0;  // distance span of the fit
  double path_loss_rms_db = 0.0;            // rms residual of the fit (includes per-link shadowing)
  double nlos_excess_loss_median_db = 0.0;  // median of (LoS fit at d) - rx over NLoS rows
  double rx_within_link_sigma_db = 0.0;     // median over static links of the rx std
  double range_within_link_sigma_m = 0.0;   // median over static links of the range std
  double preamble_count_median = 0.0, preamble_count_iqr = 0.0;  // N (RXPACC)
  // The rx formula against the reported rx power: the first (primary) file's check, and
  // one check per file or set.
  double rx_formula_residual_median_db = 0.0;  // |formula - reported|, median
  double rx_formula_residual_p90_db = 0.0;     // |formula - reported|, 90th percentile
  std::vector<RxFormulaCheck> rx_formula_checks;
};

// Reads ../shared/data/JaronFontaine+... features_IIoT_*.csv (mm units; label 1 = NLoS)
// and, for the PRF, the first row of each matching meta_*.csv. Counts, error and
// rx - fp statistics pool all files; the path-loss fit, the NLoS excess loss and the
// rx_formula_residual_* fields use the first file only (IIoT_20 is another campaign
// with 4 links at 10.7-13.5 m, no leverage on the slope). Throws DataError for a
// missing file or column.
UwbLinkStats JaronFontaineStats(const std::string& dataset_dir,
                                const std::vector<std::string>& files = {"features_IIoT_19.csv",
                                                                         "features_IIoT_20.csv"});
// Reads ../shared/data/cucudasluv+.../Static_measurements/{LOS,NLOS}/height_*/<d>m.csv
// (m units; true distance = the file name). Malformed rows are skipped and counted.
UwbLinkStats CucudasluvStaticStats(const std::string& dataset_dir);
// The same statistics from a simulated recording (needs uwb_truth.csv and gt.csv).
UwbLinkStats SimulatedStats(const Recording& recording);

// Fits the channel model to the real statistics (materials and prf are kept from `base`).
// real[0] is the primary DW1000 source (JaronFontaine); the others are cross-checks only.
// See calibration.cpp for the method and its assumptions. Deterministic.
UwbModelParams FitUwbModel(const std::vector<UwbLinkStats>& real, const UwbModelParams& base);

// Quantiles of the NLoS range error the model gives on the fit's reference link mix
// (half 1-wall, half 2-wall links of bias_scale 1), by a fixed-seed Monte Carlo.
struct NlosErrorQuantiles {
  double p10_m = 0.0, p25_m = 0.0, median_m = 0.0, p75_m = 0.0, p90_m = 0.0;
};
NlosErrorQuantiles ReferenceNlosErrorQuantiles(const UwbModelParams& params);

// "# "-prefixed comment lines: the real statistics, the fitting method and assumptions
// and the material sources; the header of config/sim/uwb_model.yaml.
std::string FitSummary(const std::vector<UwbLinkStats>& real, const UwbModelParams& fitted);

// Writes `fitted` as config/sim/uwb_model.yaml is laid out: a generated-by header, the
// FitSummary of `real`, then the parameters. Throws DataError when it cannot write.
void WriteFittedUwbModel(const std::vector<UwbLinkStats>& real,
                         const UwbModelParams& fitted,
                         const std::string& path);

}  // namespace rovar::sim
