#include "rovar/trackers/learned_training.hpp"

#include <algorithm>
#include <cmath>

#include "rovar/error.hpp"
#include "rovar/trackers/rf_tracker.hpp"

namespace rovar {

FusionTrainingResult TrainFusionModel(
    const std::vector<Recording>& recordings,
    const std::vector<std::string>& names,
    const FusionTrainingSpec& spec,
    const std::function<void(const std::string&)>& progress,
    const std::function<void(const learned::TrainEpoch&)>& epoch_progress) {
  std::string error;
  if (!spec.config.IsValid(&error) || !spec.train.IsValid(&error)) throw DataError(error);
  if (!(spec.fraction > 0.0) || spec.fraction > 1.0) {
    throw DataError("train: the training fraction must be in (0, 1]");
  }
  if (names.size() != recordings.size()) {
    throw DataError("train: one name per recording is needed");
  }
  if (spec.config.anchor_selection == spec.selector.empty()) {
    throw DataError(spec.config.anchor_selection
                        ? "train: the model reads the selected anchors: give the selector"
                        : "train: the model reads every anchor: give no selector");
  }
  const auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };

  learned::DatasetOptions dataset;
  dataset.features = spec.config.Features();
  std::vector<learned::Sequence> sequences;
  for (size_t i = 0; i < recordings.size(); ++i) {
    TrackerAnchorSelection selection;
    TrackerConfig config;
    if (!spec.selector.empty()) {
      config["selector"] = spec.selector;
      const std::string map = spec.map_for ? spec.map_for(i) : "";
      if (!map.empty()) config["map"] = map;
    }
    selection.Load("train", config);
    learned::DatasetOptions options = dataset;
    options.inputs.select = selection.Select();
    options.inputs.wall_map = selection.map();
    for (learned::Sequence& s : learned::BuildSequences(recordings[i], names[i], options)) {
      sequences.push_back(std::move(s));
    }
    say("features [" + std::to_string(i + 1) + "/" + std::to_string(recordings.size()) + "] " +
        names[i]);
  }

  const learned::Split split = learned::SplitByTrajectory(sequences, spec.seed);
  // The fraction: the first part of the training recordings in the split's shuffled
  // order; validation and test unchanged.
  std::vector<std::string> train_recordings;
  for (int i : split.train) {
    if (std::find(train_recordings.begin(), train_recordings.end(), sequences[i].recording) ==
        train_recordings.end()) {
      train_recordings.push_back(sequences[i].recording);
    }
  }
  train_recordings.resize(std::max<size_t>(
      1, static_cast<size_t>(
             std::lround(spec.fraction * static_cast<double>(train_recordings.size())))));
  std::vector<learned::Sequence> train, validation, test;
  for (int i : split.train) {
    if (std::find(train_recordings.begin(), train_recordings.end(), sequences[i].recording) !=
        train_recordings.end()) {
      train.push_back(sequences[i]);
    }
  }
  for (int i : split.validation) validation.push_back(sequences[i]);
  for (int i : split.test) test.push_back(sequences[i]);

  int train_nodes = 0;
  for (const learned::Sequence& s : train) train_nodes += s.size();
  say(std::to_string(train.size()) + " train / " + std::to_string(validation.size()) +
      " validation / " + std::to_string(test.size()) + " test sequences (split by recording), " +
      std::to_string(train_nodes) + " train nodes");

  learned::TrainOptions options = spec.train;
  options.seed = spec.seed;
  learned::TrainReport report;
  learned::FusionModel model =
      learned::TrainFusion(train, validation, spec.config, options, &report, epoch_progress);
  FusionTrainingResult result{std::move(model), report, 0, 0, 0, 0, {}};
  result.train_sequences = static_cast<int>(train.size());
  result.validation_sequences = static_cast<int>(validation.size());
  result.test_sequences = static_cast<int>(test.size());
  result.train_nodes = train_nodes;

  // The held-out test split, streamed as the tracker would.
  std::vector<double> errors;
  for (const learned::Sequence& s : test) {
    const std::vector<learned::FusionOutput> outputs = result.model.Run(s);
    for (int i = 0; i < s.size(); ++i) {
      if (s.has_label[i]) errors.push_back((outputs[i].xy - s.label[i]).norm());
    }
  }
  if (!errors.empty()) result.test = eval::ComputeStats(errors);
  return result;
}

}  // namespace rovar
