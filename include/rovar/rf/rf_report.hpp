#pragma once
// The RF module's measurement tables (issue 3, `rovar rf-report`):
//
//  1. Real data, multilateration ATE (planar, no alignment, eval::ComputeAte) per sequence:
//     RCV drone sequences 1-6 (3-D fix), the LIAS trolley runs fast / mid (selection of
//     3, 4, 5 vs all of 8 anchors, nearest-K and oracle best-K), the cucudasluv outdoor
//     LOS / NLOS runs against the authors' LS.csv and ESKF.csv. Constant range biases
//     are estimated (oracle: on the sequence itself; leave-one-sequence-out: on the other
//     sequences of the dataset), reported, and removed in extra rows.
//  2. Simulator, the paper's Fig. 4: per-epoch multilateration error with only LoS ranges,
//     only NLoS ranges, all ranges, and the best 3 of all by GT, on practical recordings.
//  3. Simulator, the paper's Figs. 7-8: anchor-selection accuracy of the classifier chain
//     (trained on the trained environments, tested on the unseen ones) against the number
//     of anchors available, and the ATE of rf with the chain vs all anchors vs the oracle.
//
// A missing dataset gives a note row, never an error. Errors in metres, world frame of
// each recording; accuracies are fractions in [0, 1]. The full report takes ~100 s in
// Release on the 2-core dev machine (40 s of it training the selector with model "auto"),
// the quick one (used by the tests) ~6 s.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "rovar/eval/metrics.hpp"
#include "rovar/recording.hpp"

namespace rovar::rf {

struct RfReportOptions {
  // Real datasets (../shared/data: cjhhalla+RCV_uwb_dataset, LIAS-CUHKSZ+..., cucudasluv+...).
  std::string data_dir = "../shared/data";
  // environments/NAME.yaml and sim/{uwb,vo}_model.yaml for the simulator tables.
  std::string config_dir = "config";
  // Fewer and shorter runs (one RCV sequence pair, the LIAS run fast only, two
  // cucudasluv runs, one environment per simulator role, one seed, rtrees only).
  bool quick = false;
  uint64_t seed = 1;  // first simulator seed; recording k uses seed + k

  bool IsValid(std::string* error) const;
};

// Table names (RfReportRow::table), in report order.
inline constexpr const char* kRfTableRcv = "real: RCV drone";
inline constexpr const char* kRfTableLias = "real: LIAS trolley";
inline constexpr const char* kRfTableCucudasluv = "real: cucudasluv outdoor";
inline constexpr const char* kRfTableSimFig4 = "sim: Fig. 4 (LoS / NLoS / mixed / best 3)";
inline constexpr const char* kRfTableSimSelection = "sim: Figs. 7-8 (selection on unseen envs)";

struct RfReportRow {
  static constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  std::string table;                     // one of kRfTable*
  std::string case_name;                 // sequence / run / environment / "n=5 available"
  std::string method;                    // e.g. "rf all", "rf nearest-3 loso-bias", "LS (authors)"
  int n = 0;                             // errors pooled (poses or epochs) or samples scored
  double median_m = kNan, p90_m = kNan;  // NaN when n == 0 or not an error row
  double bias_m = kNan;                  // range bias subtracted (or estimated), m
  double target_median_m = kNan;         // the paper's median, where it gives one
  double subset_accuracy = kNan;         // selection rows: exact K-subset match
  double per_anchor_accuracy = kNan;     // selection rows: per heard anchor
  std::string note;                      // how it was measured, or why it is missing
};

struct RfReport {
  std::vector<RfReportRow> rows;
  std::vector<std::string> notes;  // methods and assumptions, one line each
  double seconds = 0.0;            // wall time of BuildRfReport
};

// Receives one progress line at a time (no trailing newline).
using RfReportProgress = std::function<void(const std::string&)>;

// Table 1 rows (the three real datasets). Appends method notes to *notes when given.
std::vector<RfReportRow> RealDataRfRows(const RfReportOptions& options,
                                        std::vector<std::string>* notes = nullptr,
                                        const RfReportProgress& progress = {});
// Tables 2 and 3 (simulator). Throws DataError when config_dir lacks the environments or
// models.
std::vector<RfReportRow> SimulatorRfRows(const RfReportOptions& options,
                                         std::vector<std::string>* notes = nullptr,
                                         const RfReportProgress& progress = {});
// Everything. Throws DataError for invalid options or a broken config (never for a
// missing dataset).
RfReport BuildRfReport(const RfReportOptions& options, const RfReportProgress& progress = {});

// Fixed-width text, one block per table (columns present in that table only), then the
// notes. Deterministic.
std::string FormatRfReport(const RfReport& report);
// CSV: table,case,method,n,median_m,p90_m,bias_m,target_median_m,subset_accuracy,
// per_anchor_accuracy,note (NaN as empty fields, 4 decimals).
std::string FormatRfReportCsv(const RfReport& report);

// --- The paper's Fig. 4 on simulated recordings ---------------------------------------
// The paper's medians (Sec. 4.2.1, five anchors in its testbed), m.
inline constexpr double kPaperLosOnlyMedianM = 0.2;
inline constexpr double kPaperNlosOnlyMedianM = 1.0;
inline constexpr double kPaperMixedMedianM = 0.55;
inline constexpr double kPaperBest3MedianM = 0.25;

// Per-epoch planar multilateration error, m. Per agent, the ranges are grouped into
// epochs (rf::GroupEpochs, 0.1 s, no propagation); the tag's motion within an epoch is
// taken from GT (offset = gt(t_range) - gt(t_epoch)) so the error reflects the ranges; the
// tag height is meta.tag_height_m (else GT z); each range is split LoS / NLoS by
// uwb_truth.csv. Per epoch: los_only from the LoS ranges when >= 3, nlos_only from the
// NLoS ranges when >= 3, mixed from all ranges (>= 3), best3 from the 3-subset of all
// ranges whose fix is closest to GT (rf::SelectBestKByGt). Failed fixes are not counted.
struct SimRfFigures {
  eval::ErrorStats los_only, nlos_only, mixed, best3;  // median / p90 NaN when count == 0
  int epochs = 0;                                      // epochs with >= 3 ranges and GT
  int epochs_without_truth = 0;  // epochs skipped: a range without a uwb_truth row
  // Fixes that did not return kOk (e.g. 3 LoS anchors nearly collinear), per case.
  int failed_los_only = 0, failed_nlos_only = 0, failed_mixed = 0, failed_best3 = 0;
};

// Recordings without uwb_truth.csv contribute nothing (epochs_without_truth counts them).
SimRfFigures ComputeSimRfFigures(const std::vector<const Recording*>& recordings);

}  // namespace rovar::rf
