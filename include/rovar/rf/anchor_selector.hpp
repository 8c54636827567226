#pragma once
// Anchor selection by a multi-output classifier chain (Read et al. 2015; the paper's
// Sec. 4.2.1): from the ranges and received powers of all anchors heard in an epoch,
// predict the binary vector of the best K anchors (the K-subset whose multilateration
// error against GT is lowest in training data), then always select exactly K of them
// (ranked by the chain's scores) when at least K are heard.
//
// Classifiers are OpenCV cv::ml models (SVM, logistic regression, random trees), each
// grid-searched, the best kept on a validation split. OpenCV types stay in the .cpp.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rovar/rf/multilateration.hpp"

namespace rovar::rf {

// One anchor heard in an epoch, with what the selector may use.
struct AnchorReading {
  RangeObs range;                      // anchor id, position, range
  std::optional<double> rx_power_dbm;  // total received power
  std::optional<double> fp_power_dbm;  // first-path power
  // Context from a preliminary fix with every heard anchor, filled by
  // rf::AnnotateReadings (rf/rf_features.hpp); unset when that fix failed.
  bool annotated = false;                 // AnnotateReadings has run on this epoch
  std::optional<double> fit_residual_m;   // range - |fix - anchor|, m
  std::optional<double> loo_residual_m;   // leave-one-out (PRESS) residual, m
  std::optional<double> leverage;         // the range's weight in the fix, [0, 1]
  std::optional<double> walls_predicted;  // walls on the ray fix -> anchor (map given)
};

// A training example: the readings of one epoch and the best K-subset (indices into
// readings) found by multilateration against GT.
struct SelectorSample {
  std::vector<AnchorReading> readings;
  std::vector<int> best_subset;
  // Bookkeeping filled by BuildSelectorSamples (rf/selector_training.hpp); unused by
  // training: the epoch's fix time, agent, GT position at that time (world, m; z = the
  // tag height used), the tag height given to the fixes (unset: 3-D fixes), and the
  // planar error to GT of the best subset's fix and of the fix with all heard anchors
  // (NaN when that fix failed), m.
  int64_t t_ns = 0;
  std::string agent;
  Eigen::Vector3d p_w_gt = Eigen::Vector3d::Zero();
  std::optional<double> tag_height_m;
  double best_error_m = 0.0;
  double all_error_m = 0.0;
};

struct AnchorSelectorOptions {
  int k = 3;                   // anchors to select
  std::string model = "auto";  // "svm" | "logreg" | "rtrees" | "auto" (best on validation)
  bool use_power = true;       // false: a range-only model
  // Take the readings' context features when the training data carries them: the fit
  // and leave-one-out residuals and leverage of the preliminary fix (use_context), the
  // walls a ray cast through the environment's map predicts (use_los).
  bool use_context = true;
  bool use_los = true;
  double validation_fraction = 0.2;
  uint64_t seed = 42;
  int max_slots = 8;             // anchors the chain sees (the nearest ones), 1..16
  int max_train_samples = 4000;  // training split subsampled to this (seeded)
  bool IsValid(std::string* error) const;
};

struct SelectorTrainReport {
  std::string model;                            // the kept model
  bool uses_power = false;                      // false when the data had no usable power fields
  bool uses_context = false, uses_los = false;  // the context features taken
  // Subset accuracy (exact-set match) on the validation split, per model kind tried (its
  // best grid point); a power model adds "range_only_<kind>" for its fallback chain.
  std::vector<std::pair<std::string, double>> validation_accuracy;
  int train_samples = 0, validation_samples = 0;
  std::string note;  // e.g. why a range-only model was trained
  // Mean per-anchor accuracy on the validation split, per model tried (same order).
  std::vector<std::pair<std::string, double>> validation_per_anchor_accuracy;
  std::string hyperparameters;  // of the kept model, e.g. "C=10 gamma=0.5/dim"
  double train_seconds = 0.0;   // wall time of Train
};

class AnchorSelector {
 public:
  AnchorSelector();
  ~AnchorSelector();
  AnchorSelector(AnchorSelector&&) noexcept;
  AnchorSelector& operator=(AnchorSelector&&) noexcept;

  static AnchorSelector Train(const std::vector<SelectorSample>& samples,
                              const AnchorSelectorOptions& options,
                              SelectorTrainReport* report = nullptr);
  // Saves to / loads from one file (cv::FileStorage YAML; a path ending in .gz is
  // gzip-compressed: SVM chains keep their support vectors and run to megabytes). Save and
  // Load throw DataError naming the file.
  void Save(const std::string& path) const;
  static AnchorSelector Load(const std::string& path);

  // Indices into `readings` of the selected anchors, ascending: exactly min(K, heard) of
  // them, chosen among the max_slots nearest (by range). A model with context features
  // expects readings annotated by rf::AnnotateReadings; a missing context value takes
  // the training mean (readings never annotated are logged once as a warning).
  // Without power fields in `readings` while the model uses power, falls back to its
  // range-only chain (say so once via uses_power_fallback()).
  std::vector<int> Select(const std::vector<AnchorReading>& readings) const;

  int k() const;
  bool trained() const;
  std::string model() const;  // "svm" | "logreg" | "rtrees"; empty when untrained
  bool uses_power() const;    // the main chain takes power features
  bool uses_context() const;  // it takes the preliminary fix's residuals and leverage
  bool uses_los() const;      // it takes the ray-cast wall count
  // True once Select has met an epoch without power on a power model and used the
  // range-only chain (logged once per selector as a warning).
  bool uses_power_fallback() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rovar::rf
