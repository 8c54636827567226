#pragma once
// Tuning of the EKF baseline's noise (`rovar tune-ekf`), as the paper tuned its EKF on the
// training data: a coordinate search over log-spaced values of the process noise
// (position_sigma, yaw_sigma, speed_sigma) and the measurement noise of the update mode
// (range_sigma_m for "ranges", fix_sigma_m for "fix"), minimising the sum over the
// training recordings of the median planar ATE (eval metrics, no alignment) of the EKF.
//
// The default training recordings are simulated in memory (sim::Simulate) in the TRAINED
// environments only (config/environments/*.yaml whose set is "trained"): favourable and
// practical conditions, one walking agent, seeded.

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "rovar/baselines/ekf.hpp"
#include "rovar/recording.hpp"

namespace rovar::baselines {

using EkfTuningProgress = std::function<void(const std::string&)>;

struct EkfTuningOptions {
  // The start of the search and every setting not tuned (update mode, gates, ...).
  EkfOptions base;
  // Round r (0-based) tries, for each tuned parameter in turn, value * f^k for
  // k = +-1 .. +-steps with f = factor^(1 / 2^r), each rounded to 3 significant digits,
  // and keeps the best when it lowers the objective.
  double factor = 2.0;
  int steps = 3;
  int rounds = 3;
  // Also search from base in the other update mode ("ranges" / "fix") and keep the mode
  // whose tuned objective is lower.
  bool tune_update = false;

  bool IsValid(std::string* error) const;
};

struct EkfTuningRow {
  std::string parameter;
  double before = 0.0, after = 0.0;
};

struct EkfTuningResult {
  EkfOptions best;                               // base with the tuned values (and the kept mode)
  EkfUpdate update_before = EkfUpdate::kRanges;  // base's mode
  std::vector<EkfTuningRow> rows;                // the tuned parameters, in search order
  double objective_before = 0.0;                 // of base, m
  double objective_after = 0.0;                  // of best, m (<= objective_before)
  std::vector<double> median_before;             // per recording, m
  std::vector<double> median_after;
  int evaluations = 0;  // EKF runs over all recordings
  // The tuned objective of each mode searched, in search order, m.
  std::vector<std::pair<EkfUpdate, double>> mode_objectives;
};

// A recording whose EKF estimate associates with no GT adds this to the objective, m.
constexpr double kEkfNoEstimatePenaltyM = 100.0;

// Sum over `recordings` of the median ATE of Ekf(recording, options) (pooled over the
// agents), m; `medians` (optional) receives each recording's. Throws DataError when a
// recording has no gt.csv or the EKF throws.
double EkfObjective(const std::vector<Recording>& recordings,
                    const EkfOptions& options,
                    std::vector<double>* medians = nullptr);

// The coordinate search (per mode with tune_update). Throws DataError when there are no
// recordings or the options are invalid. A line per parameter and round goes to
// `progress`.
EkfTuningResult TuneEkf(const std::vector<Recording>& recordings,
                        const EkfTuningOptions& options,
                        const EkfTuningProgress& progress = {});

// The default training set, one walking agent, one lap each: two rounds of every trained
// environment under config_dir/environments (sorted by file name) x {favorable,
// practical} x every path of the environment, seeds seed, seed + 1, ... in that order
// (office-1 and office-2: 24 recordings, ~1 km). `quick`: one recording, the first
// trained environment's first path, practical, seed `seed`. `names` (optional) receives
// "ENV/CONDITIONS/PATH/walk/seed S" per recording (sim::SimulateTrainingSet).
std::vector<Recording> SimulateEkfTrainingRecordings(const std::string& config_dir,
                                                     uint64_t seed,
                                                     bool quick,
                                                     std::vector<std::string>* names = nullptr,
                                                     const EkfTuningProgress& progress = {});

// The result table: each tuned parameter before / after, the objective before / after
// and the per-recording medians (names as given; may be empty).
std::string FormatEkfTuning(const EkfTuningResult& result, const std::vector<std::string>& names);

}  // namespace rovar::baselines
