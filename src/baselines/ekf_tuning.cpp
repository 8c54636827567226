#include "rovar/baselines/ekf_tuning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/sim/training_set.hpp"

namespace rovar::baselines {
namespace {

// The tuned parameters of each update mode, in search order.
struct TunedParameter {
  const char* name;
  double EkfOptions::*member;
};
std::vector<TunedParameter> TunedParameters(EkfUpdate update) {
  std::vector<TunedParameter> out = {{"position_sigma", &EkfOptions::position_sigma},
                                     {"yaw_sigma", &EkfOptions::yaw_sigma},
                                     {"speed_sigma", &EkfOptions::speed_sigma}};
  if (update == EkfUpdate::kRanges) {
    out.push_back({"range_sigma_m", &EkfOptions::range_sigma_m});
  } else {
    out.push_back({"fix_sigma_m", &EkfOptions::fix_sigma_m});
  }
  return out;
}

double RoundSignificant(double value, int digits) {
  if (!(value > 0.0)) return value;
  const double scale = std::pow(10.0, digits - 1 - std::floor(std::log10(value)));
  return std::round(value * scale) / scale;
}

std::string Num(double value, const char* format = "%.4g") {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

}  // namespace

bool EkfTuningOptions::IsValid(std::string* error) const {
  const char* why = nullptr;
  if (!(factor > 1.0) || !std::isfinite(factor)) {
    why = "factor must be finite and > 1";
  } else if (steps < 1) {
    why = "steps must be >= 1";
  } else if (rounds < 1) {
    why = "rounds must be >= 1";
  } else {
    return base.IsValid(error);
  }
  if (error) *error = std::string("EkfTuningOptions: ") + why;
  return false;
}

double EkfObjective(const std::vector<Recording>& recordings,
                    const EkfOptions& options,
                    std::vector<double>* medians) {
  if (medians) medians->clear();
  double sum = 0.0;
  for (size_t i = 0; i < recordings.size(); ++i) {
    if (recordings[i].gt.empty()) {
      throw DataError("tune-ekf: recording " + std::to_string(i + 1) +
                      " has no gt.csv to tune against");
    }
    const Trajectories estimates = Ekf(recordings[i], options);
    const std::vector<double> errors = eval::PooledAteErrors(estimates, recordings[i]);
    const double median =
        errors.empty() ? kEkfNoEstimatePenaltyM : eval::ComputeStats(errors).median;
    if (medians) medians->push_back(median);
    sum += median;
  }
  return sum;
}

namespace {

// The coordinate search in base's update mode.
EkfTuningResult SearchMode(const std::vector<Recording>& recordings,
                           const EkfTuningOptions& options,
                           const EkfOptions& base,
                           const EkfTuningProgress& say) {
  const std::string mode = std::string(ToString(base.update)) + ": ";
  EkfTuningResult result;
  result.update_before = base.update;
  result.best = base;
  result.objective_before = EkfObjective(recordings, base, &result.median_before);
  result.evaluations = 1;
  double best = result.objective_before;
  say(mode + "start: objective " + Num(best) + " m over " + std::to_string(recordings.size()) +
      " recording(s)");
  const std::vector<TunedParameter> parameters = TunedParameters(base.update);
  for (const TunedParameter& p : parameters) result.rows.push_back({p.name, base.*p.member, 0.0});
  for (int round = 0; round < options.rounds; ++round) {
    const double f = std::pow(options.factor, 1.0 / std::pow(2.0, round));
    for (const TunedParameter& p : parameters) {
      const double start = result.best.*p.member;
      double chosen = start;
      int tried = 0;
      for (int k = -options.steps; k <= options.steps; ++k) {
        if (k == 0) continue;
        const double value = RoundSignificant(start * std::pow(f, k), 3);
        if (value == start || !(value > 0.0)) continue;
        EkfOptions candidate = result.best;
        candidate.*p.member = value;
        if (!candidate.IsValid(nullptr)) continue;
        const double objective = EkfObjective(recordings, candidate);
        ++result.evaluations;
        ++tried;
        if (objective < best) {
          best = objective;
          chosen = value;
        }
      }
      result.best.*p.member = chosen;
      say(mode + "round " + std::to_string(round + 1) + "/" + std::to_string(options.rounds) +
          " (x" + Num(f, "%.3g") + "): " + p.name + " " + Num(start) + " -> " + Num(chosen) +
          ", objective " + Num(best) + " m (" + std::to_string(tried) + " tried)");
    }
  }
  result.objective_after = EkfObjective(recordings, result.best, &result.median_after);
  ++result.evaluations;
  for (size_t i = 0; i < parameters.size(); ++i) {
    result.rows[i].after = result.best.*parameters[i].member;
  }
  result.mode_objectives.push_back({base.update, result.objective_after});
  return result;
}

}  // namespace

EkfTuningResult TuneEkf(const std::vector<Recording>& recordings,
                        const EkfTuningOptions& options,
                        const EkfTuningProgress& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  if (recordings.empty()) throw DataError("tune-ekf: no recordings to tune on");
  const EkfTuningProgress say = [&progress](const std::string& line) {
    if (progress) progress(line);
  };
  EkfTuningResult result = SearchMode(recordings, options, options.base, say);
  if (!options.tune_update) return result;
  EkfOptions other = options.base;
  other.update = options.base.update == EkfUpdate::kRanges ? EkfUpdate::kFix : EkfUpdate::kRanges;
  EkfTuningResult alternative = SearchMode(recordings, options, other, say);
  const int evaluations = result.evaluations + alternative.evaluations;
  std::vector<std::pair<EkfUpdate, double>> modes = result.mode_objectives;
  modes.push_back(alternative.mode_objectives.front());
  if (alternative.objective_after < result.objective_after) {
    // The search started from the given base: its objective stays the "before".
    alternative.update_before = result.update_before;
    alternative.objective_before = result.objective_before;
    alternative.median_before = result.median_before;
    for (EkfTuningRow& row : alternative.rows) {
      for (const TunedParameter& p : TunedParameters(other.update)) {
        if (row.parameter == p.name) row.before = options.base.*p.member;
      }
    }
    result = std::move(alternative);
  }
  result.evaluations = evaluations;
  result.mode_objectives = modes;
  say("kept the " + std::string(ToString(result.best.update)) + " update (objective " +
      Num(result.objective_after) + " m)");
  return result;
}

std::vector<Recording> SimulateEkfTrainingRecordings(const std::string& config_dir,
                                                     uint64_t seed,
                                                     bool quick,
                                                     std::vector<std::string>* names,
                                                     const EkfTuningProgress& progress) {
  sim::TrainingSetOptions options;
  options.seed = seed;
  if (quick) {
    options.conditions = {"practical"};
    options.rounds = 1;
    options.max_environments = 1;
    options.max_paths = 1;
  }
  return sim::SimulateTrainingSet(config_dir, options, names, progress);
}

std::string FormatEkfTuning(const EkfTuningResult& result, const std::vector<std::string>& names) {
  std::ostringstream out;
  char line[200];
  std::snprintf(line, sizeof(line), "%-22s %12s %12s\n", "parameter", "before", "after");
  out << line;
  std::snprintf(line, sizeof(line), "%-22s %12s %12s\n", "update", ToString(result.update_before),
                ToString(result.best.update));
  out << line;
  for (const EkfTuningRow& row : result.rows) {
    std::snprintf(line, sizeof(line), "%-22s %12.4g %12.4g\n", row.parameter.c_str(), row.before,
                  row.after);
    out << line;
  }
  std::snprintf(line, sizeof(line), "%-22s %12.4f %12.4f\n", "objective (m)",
                result.objective_before, result.objective_after);
  out << line;
  out << "objective: the sum over " << result.median_before.size()
      << " recording(s) of the median ATE (m, no alignment); " << result.evaluations
      << " EKF evaluations\n";
  if (result.mode_objectives.size() > 1) {
    out << "tuned objective per update mode:";
    for (const auto& [mode, objective] : result.mode_objectives) {
      out << " " << ToString(mode) << " " << Num(objective, "%.4f") << " m";
    }
    out << "\n";
  }
  for (size_t i = 0; i < result.median_before.size(); ++i) {
    const std::string name = i < names.size() ? names[i] : "recording " + std::to_string(i + 1);
    const double after = i < result.median_after.size() ? result.median_after[i] : 0.0;
    std::snprintf(line, sizeof(line), "  %-40s median %.4f -> %.4f m\n", name.c_str(),
                  result.median_before[i], after);
    out << line;
  }
  return out.str();
}

}  // namespace rovar::baselines
