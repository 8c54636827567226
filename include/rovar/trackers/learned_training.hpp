#pragma once
// Training a learned-fusion model from recordings, the way `rovar train` and the
// experiment suite do it: each recording's graph inputs through the anchor selector the
// model will run with (TrackerAnchorSelection), the features and labels
// (learned::BuildSequences), the split by recording (70 / 10 / 20), optionally only a
// share of the training recordings (the training-data-size curve), then
// learned::TrainFusion, and the held-out test split streamed as the tracker would.

#include <functional>
#include <string>
#include <vector>

#include "rovar/eval/metrics.hpp"
#include "rovar/learned/fusion_model.hpp"
#include "rovar/recording.hpp"

namespace rovar {

struct FusionTrainingSpec {
  learned::FusionNetConfig config;  // kind, anchor slots, cross-attention ...
  // The anchor selector's file for FusionNet's F_r (config.anchor_selection must say
  // whether there is one); the black box takes every anchor.
  std::string selector;
  // Optional: the environment map (OctoMap .bt) of recording i, for a selector that
  // ray-casts wall counts; empty or unset: none.
  std::function<std::string(size_t)> map_for;
  double fraction = 1.0;  // share of the split's training recordings, (0, 1]
  uint64_t seed = 1;      // split and training
  learned::TrainOptions train;
};

struct FusionTrainingResult {
  learned::FusionModel model;
  learned::TrainReport report;
  int train_sequences = 0, validation_sequences = 0, test_sequences = 0, train_nodes = 0;
  eval::ErrorStats test;  // the held-out test split (count 0 without one)
};

// `names`: one per recording (the split groups by it). `progress`: stage lines;
// `epoch_progress`: after every training epoch. Throws DataError on invalid settings,
// a selector that cannot be read, or no labelled nodes.
FusionTrainingResult TrainFusionModel(
    const std::vector<Recording>& recordings,
    const std::vector<std::string>& names,
    const FusionTrainingSpec& spec,
    const std::function<void(const std::string&)>& progress = {},
    const std::function<void(const learned::TrainEpoch&)>& epoch_progress = {});

}  // namespace rovar
