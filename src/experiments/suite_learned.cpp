// The suite's learned-fusion stages: the attention figure (the paper's Fig. 8), the
// ablations (Fig. 14) and the training-data size curve (Fig. 15).
#include <filesystem>

#include "plot.hpp"
#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/sim/training_set.hpp"
#include "rovar/trackers/learned_training.hpp"
#include "rovar/trackers/rf_tracker.hpp"
#include "suite_internal.hpp"

namespace rovar::experiments {

namespace fs = std::filesystem;

AttentionFigure RunAttentionStage(const SuiteContext& context) {
  const SuiteOptions& options = context.options();
  context.Progress("attention", 0, 1, "office-1 practical, open_loop (dim corridor, storage room)");
  sim::SimOptions sim;
  sim.conditions = "practical";
  sim.path = "open_loop";
  sim.seed = options.seed + 300;
  const Recording recording = context.Simulate(context.Environment("office-1"), sim);
  TrackerAnchorSelection selection;
  selection.Load("experiment", {{"selector", options.selector}});
  const LearnedFusion fusion(options.net);
  AttentionFigure figure;
  figure.recording = "office-1-practical-open_loop-" + std::to_string(sim.seed);
  figure.points = AttentionOverTime(recording, fusion, selection.Select());
  context.Progress("attention", 1, 1, figure.recording);
  return figure;
}

namespace {

// A tracker run with changed settings (or another model) on the main recordings.
struct Variant {
  std::string name, tracker;
  std::map<std::string, std::string> settings;  // over the CLI's config
  bool all_anchors = false;                     // no selector (a model trained without)
  double fraction = 1.0;
  bool size_curve = false;  // a training-size point, else an ablation
};

// The recipe of scripts/train_default.sh, so that 100 % is the shipped model.
FusionTrainingSpec Recipe(const SuiteOptions& options, const std::string& kind) {
  FusionTrainingSpec spec;
  spec.config.kind = kind;
  spec.seed = options.training_seed;
  if (kind == "bb") {
    spec.config.anchor_selection = false;
    spec.config.embed = spec.config.lstm_hidden = 128;
  } else {
    spec.selector = options.selector;
  }
  return spec;
}

}  // namespace

void RunLearnedStudies(const SuiteContext& context,
                       const std::vector<SuiteRecording>& recordings,
                       SuiteResult* result) {
  const SuiteOptions& options = context.options();
  const fs::path models = fs::path(options.out_dir) / "models";
  std::vector<Variant> variants = {
      {"+ attention weights (learned_weights)", "rovar", {{"learned_weights", "true"}}},
      {"no learned prior (weights only)",
       "rovar",
       {{"learned_prior", "false"}, {"learned_weights", "true"}}},
      {"no learned inputs (rovar-graph online)", "rovar-graph", {{"mode", "online"}}},
  };

  // The trained variants: the ablation models and the training-size points.
  struct Model {
    std::string file, kind;
    FusionTrainingSpec spec;
  };
  std::vector<Model> to_train;
  if (options.train_models) {
    Model nocross{"no_cross_attention.pt", "rovar", Recipe(options, "rovar")};
    nocross.spec.config.cross_attention = false;
    Model nosel{"no_anchor_selection.pt", "rovar", Recipe(options, "rovar")};
    nosel.spec.config.anchor_selection = false;
    nosel.spec.selector.clear();
    to_train = {nocross, nosel};
    for (const double f : options.fractions) {
      for (const std::string kind : {"rovar", "bb"}) {
        Model m{kind + "_" + Fixed(100.0 * f, 0) + "pct.pt", kind, Recipe(options, kind)};
        m.spec.fraction = f;
        to_train.push_back(m);
      }
    }
    const auto file = [&](const std::string& name) { return (models / name).string(); };
    for (const std::string tracker : {"rovar", "rovar-net"}) {
      variants.push_back(
          {"no cross-attention", tracker, {{"model", file("no_cross_attention.pt")}}});
      variants.push_back(
          {"no anchor selection", tracker, {{"model", file("no_anchor_selection.pt")}}, true});
    }
    for (const double f : options.fractions) {
      const std::string pct = Fixed(100.0 * f, 0);
      for (const std::string tracker : {"rovar", "rovar-net"}) {
        variants.push_back(
            {pct + " %", tracker, {{"model", file("rovar_" + pct + "pct.pt")}}, false, f, true});
      }
      variants.push_back(
          {pct + " %", "bb", {{"model", file("bb_" + pct + "pct.pt")}}, false, f, true});
    }
  } else {
    result->notes.push_back(
        "Ablations of the trained variants (no cross-attention, no anchor selection) and the "
        "training-size curve train 10 models (~25 minutes here): the full suite only.");
  }

  const int total = static_cast<int>(to_train.size() + variants.size());
  int done = 0;
  // The time left: a training costs minutes, a variant's runs seconds, so each kind is
  // estimated by its own mean so far (a kind not yet timed counts as the other kind).
  int models_left = static_cast<int>(to_train.size()),
      variants_left = static_cast<int>(variants.size());
  double train_s = 0.0, variant_s = 0.0;
  int trained_n = 0, variant_n = 0;
  const auto left = [&] {
    const double per_model = trained_n > 0   ? train_s / trained_n
                             : variant_n > 0 ? variant_s / variant_n
                                             : 0.0;
    const double per_variant = variant_n > 0 ? variant_s / variant_n : per_model;
    return models_left * per_model + variants_left * per_variant;
  };
  context.Progress("learned", 0, total, "ablations and training size");
  if (!to_train.empty()) {
    fs::create_directories(models);
    std::vector<Recording> training;
    std::vector<std::string> names;
    bool simulated = false;
    for (const Model& m : to_train) {
      const std::string path = (models / m.file).string();
      const double start = context.Elapsed();
      --models_left;
      if (fs::exists(path)) {
        context.Progress("learned", ++done, total, "reusing " + path, left());
        continue;
      }
      if (!simulated) {
        context.Say("learned: simulating the training set (the trained environments, " +
                    std::to_string(options.training_rounds) + " rounds)");
        sim::TrainingSetOptions set;
        set.seed = options.training_seed;
        set.motions = {"walk", "run"};
        set.rounds = options.training_rounds;
        training = sim::SimulateTrainingSet(options.config_dir, set, &names);
        simulated = true;
      }
      FusionTrainingSpec spec = m.spec;
      if (!spec.selector.empty() && rf::AnchorSelector::Load(spec.selector).uses_los()) {
        spec.map_for = [&](size_t i) {
          return (fs::path(options.config_dir) / "environments" /
                  (training[i].meta.environment + ".yaml"))
              .string();
        };
      }
      const auto epochs = [&](const learned::TrainEpoch& e) {
        if (e.epoch % 10 == 0) {
          context.Say("learned: " + m.file + " epoch " + std::to_string(e.epoch) +
                      ", validation median " + Fixed(e.validation_median_m) + " m");
        }
      };
      const FusionTrainingResult trained = TrainFusionModel(training, names, spec, {}, epochs);
      trained.model.Save(path);
      train_s += context.Elapsed() - start;
      ++trained_n;
      context.Progress("learned", ++done, total,
                       "trained " + path + " (" + std::to_string(trained.report.epochs.size()) +
                           " epochs, validation median " +
                           Fixed(trained.report.best_validation_median_m) + " m)",
                       left());
    }
  }

  for (const Variant& v : variants) {
    const double start = context.Elapsed();
    std::vector<double> trained, unseen;
    for (const SuiteRecording& r : recordings) {
      TrackerConfig config = context.Config(v.tracker, r.recording);
      for (const auto& [key, value] : v.settings) config[key] = value;
      if (v.all_anchors) {
        config.erase("selector");
        config.erase("map");
      }
      const std::vector<double> errors =
          eval::PooledAteErrors(RunTracker(v.tracker, config, r.recording), r.recording);
      std::vector<double>& pooled = r.condition.set == "trained" ? trained : unseen;
      pooled.insert(pooled.end(), errors.begin(), errors.end());
    }
    VariantResult row{v.name, v.tracker, v.fraction, MakeStats(trained), MakeStats(unseen)};
    (v.size_curve ? result->training_size : result->ablations).push_back(std::move(row));
    variant_s += context.Elapsed() - start;
    ++variant_n;
    --variants_left;
    context.Progress("learned", ++done, total, v.tracker + ", " + v.name, left());
  }

  // The shipped models: the ablations' reference and the size curve's 100 % point.
  std::vector<VariantResult> shipped;
  for (const std::string tracker : {"rovar", "rovar-net", "bb"}) {
    std::vector<double> trained, unseen;
    for (const Condition& c : result->conditions) {
      const auto it = result->stats.find(c.Name());
      if (it == result->stats.end() || it->second.count(tracker) == 0) continue;
      const std::vector<double>& e = it->second.at(tracker).errors;
      std::vector<double>& pooled = c.set == "trained" ? trained : unseen;
      pooled.insert(pooled.end(), e.begin(), e.end());
    }
    if (trained.empty() && unseen.empty()) continue;
    VariantResult row{"shipped", tracker, 1.0, MakeStats(trained), MakeStats(unseen)};
    if (options.train_models) result->training_size.push_back(row);
    if (tracker != "bb") shipped.push_back(std::move(row));
  }
  result->ablations.insert(result->ablations.begin(), shipped.begin(), shipped.end());
}

}  // namespace rovar::experiments
