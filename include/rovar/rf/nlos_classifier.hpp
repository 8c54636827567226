#pragma once
// LoS / NLoS identification of single UWB ranges from the DW1000 diagnostics.
//
// Positive class = NLoS. Two kinds of classifier share one interface and one evaluation
// path: the common rule "rx - fp > threshold dB" (default 6 dB; the chip's total received
// power exceeds its first-path power by more when the direct path is blocked), and learned
// OpenCV cv::ml models (SVM, logistic regression, random trees), each grid-searched by
// cross-validation grouped by tag location (no location is in both the fitting and the
// validation part of a fold). Features are normalised by the training mean and std.
// OpenCV types stay in the .cpp files.
//
// Units: range in metres, powers in dBm, power differences in dB; CIR power, preamble
// count, first-path amplitudes and noise std are the DW1000's raw register values.
//
// Also here: a reader for the JaronFontaine IIoT sets, binary metrics, and the benchmark
// behind `rovar nlos-benchmark --data DIR` (RunNlosBenchmark + FormatNlosBenchmark).

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rovar::rf {

// ---- features ------------------------------------------------------------------------

// The diagnostics of one range. The first three are required; the rest are optional
// (present in DW1000 logs with the full register dump, absent in most recordings).
struct NlosFeatures {
  double range_m = 0.0;                                // measured (estimated) range, m
  double rx_power_dbm = 0.0;                           // total received power, dBm
  double fp_power_dbm = 0.0;                           // first-path power, dBm
  std::optional<double> cir_power;                     // CIR_PWR register (C), >= 0
  std::optional<double> preamble_count;                // RXPACC (N), > 0
  std::optional<double> fp_ampl1, fp_ampl2, fp_ampl3;  // first-path amplitudes (raw)
  std::optional<double> std_noise;                     // CIR noise std (raw), > 0

  double RxMinusFpDb() const { return rx_power_dbm - fp_power_dbm; }
};

enum class NlosFeatureSet {
  kRangePower,      // range_m, rx, fp, rx - fp                                 (4)
  kAllDiagnostics,  // those + N, C, std_noise, fp_ampl1..3,
                    //   first-path SNR 20 log10(max fp_ampl / std_noise) dB    (11)
};
const char* ToString(NlosFeatureSet set);
// "range_power" | "all_diagnostics"; false (and *error lists the valid names) otherwise.
bool ParseNlosFeatureSet(const std::string& name, NlosFeatureSet* set, std::string* error);
int FeatureDimension(NlosFeatureSet set);
// True when `features` carries every field `set` needs, finite (C >= 0, N and
// std_noise > 0).
bool HasFeatures(const NlosFeatures& features, NlosFeatureSet set);
// The vector fed to the models (before normalisation). CHECKs HasFeatures.
std::vector<double> FeatureVector(const NlosFeatures& features, NlosFeatureSet set);

// A labelled range. location_id groups the samples for leak-free splits (a static tag
// location: every range from it goes to the same side of any split).
struct NlosSample {
  NlosFeatures features;
  bool nlos = false;
  int location_id = 0;
  int anchor_id = 0;
  // Tag position in the campaign's frame, m (NaN when the data set does not give it).
  double x_tag_m = std::numeric_limits<double>::quiet_NaN();
  double y_tag_m = std::numeric_limits<double>::quiet_NaN();
};

// ---- classifier --------------------------------------------------------------------

struct NlosClassifierOptions {
  // "rule": rx - fp > t with t fitted on the training data (max accuracy, 0.25 dB grid);
  // "svm" | "logreg" | "rtrees": that model, grid-searched; "auto": the three, keeping
  // the best cross-validated accuracy (ties: logreg, then rtrees, then svm).
  std::string model = "auto";
  NlosFeatureSet feature_set = NlosFeatureSet::kRangePower;
  // Grid search by grouped K-fold cross-validation over the training locations (no
  // location on both sides of a fold; stratified over samples for a single location).
  int validation_folds = 3;
  // Random stratified subsamples (0 = all) bound the training time: per fit in the grid
  // search, and for the final fit. The IIoT rows are ~70 near-repeats per static link,
  // so a thousand rows lose little.
  int grid_max_train_samples = 400;
  int grid_max_validation_samples = 1000;  // per held-out fold
  int max_train_samples = 1000;
  int svm_max_train_samples = 1000;  // SVM training is superlinear in the sample count
  uint64_t seed = 42;
  bool IsValid(std::string* error) const;
};

struct NlosGridPoint {
  std::string model;
  std::string params;                // e.g. "C=3 gamma=0.5"
  double validation_accuracy = 0.0;  // pooled over the cross-validation folds
};

struct NlosTrainReport {
  std::string model;                 // the kept model
  std::string params;                // its grid point
  double validation_accuracy = 0.0;  // its cross-validated accuracy
  std::vector<NlosGridPoint> grid;   // every point tried, in order
  int train_samples = 0;
  int train_locations = 0;
  int validation_folds = 0;
  bool validation_grouped = false;  // folds by location (else by samples)
};

struct NlosPrediction {
  bool nlos = false;
  // NLoS score in [0, 1], > 0.5 exactly when nlos: P(NLoS) for logreg, the trees' vote
  // share for rtrees, the logistic of the SVM decision value, and the logistic of
  // (rx - fp - threshold) for the rule. Only logreg's is a fitted probability.
  double score = 0.0;
};

class NlosClassifier {
 public:
  NlosClassifier();  // untrained
  ~NlosClassifier();
  NlosClassifier(NlosClassifier&&) noexcept;
  NlosClassifier& operator=(NlosClassifier&&) noexcept;
  NlosClassifier(const NlosClassifier&) = delete;
  NlosClassifier& operator=(const NlosClassifier&) = delete;

  // The fixed rule rx - fp > threshold_db (no training).
  static NlosClassifier Rule(double threshold_db = 6.0);
  // CHECKs options.IsValid, at least one LoS and one NLoS sample, and that every sample
  // has the feature set's fields. Deterministic for fixed options.seed.
  static NlosClassifier Train(const std::vector<NlosSample>& samples,
                              const NlosClassifierOptions& options,
                              NlosTrainReport* report = nullptr);

  // CHECKs trained() and HasFeatures(features, feature_set()).
  NlosPrediction Predict(const NlosFeatures& features) const;
  std::vector<NlosPrediction> Predict(const std::vector<NlosFeatures>& features) const;

  // One file via cv::FileStorage (format by extension: .yml/.yaml/.xml/.json). Save
  // throws DataError when it cannot write; Load throws DataError naming the file for a
  // missing, unreadable or inconsistent file.
  void Save(const std::string& path) const;
  static NlosClassifier Load(const std::string& path);

  bool trained() const;
  const std::string& model() const;  // "rule" | "svm" | "logreg" | "rtrees"
  const std::string& params() const;
  NlosFeatureSet feature_set() const;
  double threshold_db() const;  // the rule's threshold (rule models only)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- metrics -------------------------------------------------------------------------

// Positive = NLoS.
struct NlosConfusion {
  int tp = 0;  // NLoS predicted NLoS
  int fp = 0;  // LoS predicted NLoS
  int tn = 0;  // LoS predicted LoS
  int fn = 0;  // NLoS predicted LoS
  int total() const { return tp + fp + tn + fn; }
  void Add(bool truth_nlos, bool predicted_nlos);
  NlosConfusion& operator+=(const NlosConfusion& other);
};

// NaN marks an undefined value: precision without predicted positives, recall without
// positives, F1 when 2 tp + fp + fn == 0 or without positives (a LoS-only test set:
// then accuracy is the specificity), accuracy of an empty set.
struct NlosMetrics {
  NlosConfusion confusion;
  double accuracy = 0.0;
  double precision = 0.0;
  double recall = 0.0;
  double f1 = 0.0;
  double specificity = 0.0;  // tn / (tn + fp)
};
NlosMetrics ComputeNlosMetrics(const NlosConfusion& confusion);
NlosMetrics EvaluateNlos(const NlosClassifier& classifier, const std::vector<NlosSample>& samples);

// ---- data ----------------------------------------------------------------------------

struct NlosDataset {
  std::string name;  // e.g. "IIoT_19"
  std::vector<NlosSample> samples;
  int n_los = 0, n_nlos = 0;
};

// Reads DIR/features_<campaign>.csv and DIR/meta_<campaign>.csv (campaign "IIoT_19" or
// "IIoT_20" of ../shared/data/JaronFontaine+...; mm in the files, m here). The two files
// are row-aligned; the reader checks that the row counts, ranges and labels agree.
// location_id and anchor_id come from meta (IIoT_19: location_ID, anchorNumber, x/y_tag;
// IIoT_20: location_ID, anchor_ID, no tag position). Throws DataError with file, line
// and column for a missing file or column, a bad number or a mismatch.
NlosDataset ReadJaronFontaineNlos(const std::string& dataset_dir, const std::string& campaign);

// ---- benchmark -----------------------------------------------------------------------

struct NlosBenchmarkOptions {
  double rule_threshold_db = 6.0;  // the fixed rule (row "rule@6dB")
  std::vector<NlosFeatureSet> feature_sets = {NlosFeatureSet::kRangePower,
                                              NlosFeatureSet::kAllDiagnostics};
  // Each gets a row; then an "auto" row: per fold, the model of best cross-validated
  // accuracy (first in this order on ties), i.e. what Train(model = "auto") keeps.
  std::vector<std::string> models = {"logreg", "rtrees", "svm"};
  bool site_split = true;              // IIoT_19 west <-> east halves by tag x
  bool leave_one_location_out = true;  // IIoT_19, 14 folds, pooled
  // LOLO costs 14 trainings per model: by default only on feature_sets.front().
  bool lolo_all_feature_sets = false;
  bool los_only_site = true;         // train IIoT_19, test IIoT_20 (all LoS)
  NlosClassifierOptions classifier;  // model and feature_set are set per row
  // Called with one line per finished (split, feature set); may be empty.
  std::function<void(const std::string&)> progress;
  bool IsValid(std::string* error) const;
};

struct NlosBenchmarkRow {
  std::string split;        // "west->east", "east->west", "LOLO", "IIoT_19->IIoT_20"
  std::string model;        // "rule@6dB", "rule-fit", "logreg", "rtrees", "svm", "auto"
  std::string feature_set;  // ToString(NlosFeatureSet), "rx-fp" for the rules
  std::string params;       // grid point(s) kept; for auto the chosen model
  // Location ids (IIoT_20's + 100). Disjoint per fold (CHECKed); for LOLO these are the
  // unions over the folds, so they overlap there.
  std::vector<int> train_locations, test_locations;
  int n_train = 0;      // training rows (LOLO: mean per fold); 0 for the fixed rule
  NlosMetrics metrics;  // LOLO: pooled over the folds (every row tested once)
  // LOLO only: mean and worst per-fold accuracy (NaN otherwise).
  double fold_accuracy_mean = std::numeric_limits<double>::quiet_NaN();
  double fold_accuracy_min = std::numeric_limits<double>::quiet_NaN();
  double train_seconds = 0.0;  // wall time of fitting (all folds)
};

// Runs rule@<t>dB, rule-fit, each model and auto, per feature set, on each split of
// DIR (the JaronFontaine folder). Throws DataError when the data cannot be read.
std::vector<NlosBenchmarkRow> RunNlosBenchmark(const std::string& dataset_dir,
                                               const NlosBenchmarkOptions& options = {});
// A fixed-width text table (one line per row) with a header naming the splits.
std::string FormatNlosBenchmark(const std::vector<NlosBenchmarkRow>& rows);

}  // namespace rovar::rf
