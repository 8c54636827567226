// rovar train
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/experiments/suite.hpp"
#include "rovar/learned/dataset.hpp"
#include "rovar/learned/fusion_model.hpp"
#include "rovar/learned/runtime.hpp"
#include "rovar/recording.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/sim/training_set.hpp"
#include "rovar/trackers/learned_trackers.hpp"
#include "rovar/trackers/rf_tracker.hpp"

namespace rovar::app {

int RunTrain(const Flags& flags) {
  const std::string model_kind = flags.Get("model");
  if (model_kind != "rovar" && model_kind != "bb") {
    throw DataError("train: --model must be rovar or bb, got '" + model_kind + "'");
  }
  const bool bb = model_kind == "bb";
  if (!learned::Runtime().available) throw DataError(learned::NotBuiltInMessage("rovar train"));
  const std::string out = flags.Get("out");
  const double fraction = flags.GetDouble("fraction");
  if (!(fraction > 0.0) || fraction > 1.0) {
    throw DataError("train: --fraction must be in (0, 1], got " + flags.Get("fraction"));
  }
  const bool quick = flags.Has("quick");
  const uint64_t seed = flags.GetUint64("seed");
  auto progress = [](const std::string& line) { std::cerr << "train: " << line << "\n"; };

  // The recordings: given, or simulated in the trained environments.
  std::vector<std::string> names;
  const std::vector<Recording> recordings = TrainingRecordings(
      flags,
      [&](std::vector<std::string>* simulated) {
        sim::TrainingSetOptions set;
        set.seed = seed;
        set.motions = {"walk", "run"};
        set.rounds = quick ? 1 : flags.GetInt("rounds");
        if (quick) {
          set.max_paths = 1;
          set.motions = {"walk"};
        }
        return sim::SimulateTrainingSet(ResolvePath("config"), set, simulated, progress);
      },
      progress, &names);

  // Features through the anchor selector (with each recording's environment map when
  // the selector uses wall counts), unless --selector none.
  const std::string selector = bb ? "none" : flags.Get("selector");
  learned::DatasetOptions dataset;
  learned::FusionNetConfig config;
  config.kind = model_kind;
  config.anchor_slots = flags.GetInt("anchor-slots");
  config.cross_attention = !flags.Has("no-cross-attention");
  config.anchor_selection = selector != "none";
  if (bb) config.embed = config.lstm_hidden = 128;  // the larger black box
  dataset.features = config.Features();
  const bool selector_uses_map =
      selector != "none" && rf::AnchorSelector::Load(ResolvePath(selector)).uses_los();
  std::vector<learned::Sequence> sequences;
  FLAGS_minloglevel = std::max(FLAGS_minloglevel, static_cast<int>(google::GLOG_WARNING));
  for (size_t i = 0; i < recordings.size(); ++i) {
    TrackerAnchorSelection selection;
    TrackerConfig config;
    if (selector != "none") {
      config["selector"] = ResolvePath(selector);
      if (selector_uses_map && !recordings[i].meta.environment.empty()) {
        config["map"] = EnvironmentMapPath("auto", recordings[i], names[i]);
      }
    }
    selection.Load("train", config);
    learned::DatasetOptions options = dataset;
    options.inputs.select = selection.Select();
    options.inputs.wall_map = selection.map();
    for (learned::Sequence& s : learned::BuildSequences(recordings[i], names[i], options)) {
      sequences.push_back(std::move(s));
    }
    progress("features [" + std::to_string(i + 1) + "/" + std::to_string(recordings.size()) + "] " +
             names[i]);
  }
  const learned::Split split = learned::SplitByTrajectory(sequences, seed);
  std::vector<learned::Sequence> train, validation, test;
  // --fraction: the first part of the training recordings (in the split's shuffled
  // order; validation and test unchanged), for the training-data-size curve.
  std::vector<std::string> train_recordings;
  for (int i : split.train) {
    if (std::find(train_recordings.begin(), train_recordings.end(), sequences[i].recording) ==
        train_recordings.end()) {
      train_recordings.push_back(sequences[i].recording);
    }
  }
  train_recordings.resize(std::max<size_t>(
      1,
      static_cast<size_t>(std::lround(fraction * static_cast<double>(train_recordings.size())))));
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
  progress(std::to_string(train.size()) + " train / " + std::to_string(validation.size()) +
           " validation / " + std::to_string(test.size()) + " test sequences (split by " +
           "recording), " + std::to_string(train_nodes) + " train nodes");

  learned::TrainOptions options;
  options.seed = seed;
  options.max_epochs = quick ? 5 : flags.GetInt("epochs");
  options.sequence_length = flags.GetInt("sequence-length");
  options.patience = flags.GetInt("patience");
  learned::TrainReport report;
  const auto show = [&](const learned::TrainEpoch& e) {
    const int width = 20;
    const int done = width * e.epoch / options.max_epochs;
    const double left = e.seconds / e.epoch * (options.max_epochs - e.epoch);
    char line[240];
    std::snprintf(line, sizeof(line),
                  "[%s%s] epoch %d/%d  loss %.4f  validation median ATE %.3f m  %s elapsed, "
                  "<= %s left",
                  std::string(done, '=').c_str(), std::string(width - done, ' ').c_str(), e.epoch,
                  options.max_epochs, e.train_loss, e.validation_median_m,
                  experiments::FormatElapsed(e.seconds).c_str(),
                  experiments::FormatElapsed(left).c_str());
    progress(line);
  };
  learned::FusionModel model =
      learned::TrainFusion(train, validation, config, options, &report, show);
  model.Save(out);

  // The held-out test split, streamed as the tracker would.
  std::vector<double> errors;
  for (const learned::Sequence& s : test) {
    const std::vector<learned::FusionOutput> outputs = model.Run(s);
    for (int i = 0; i < s.size(); ++i) {
      if (s.has_label[i]) errors.push_back((outputs[i].xy - s.label[i]).norm());
    }
  }
  std::printf("%s: %lld parameters; best epoch %d of %zu, validation median ATE %.3f m\n",
              bb ? "BlackBoxNet" : "FusionNet", static_cast<long long>(report.parameters),
              report.best_epoch, report.epochs.size(), report.best_validation_median_m);
  std::printf(
      "covariance calibration: validation NEES %.2f -> scale %.3f; mean attention a_rf %.3f, "
      "a_vo %.3f\n",
      report.raw_validation_nees, report.covariance_scale, model.attention_mean().x(),
      model.attention_mean().y());
  if (!errors.empty()) {
    const eval::ErrorStats stats = eval::ComputeStats(errors);
    std::printf("test split (%zu sequences, %d nodes): median ATE %.3f m, p90 %.3f m\n",
                test.size(), stats.count, stats.median, stats.p90);
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int RunAttention(const Flags& flags) {
  const std::string data = flags.Get("data");
  const Recording recording = ReadRecording(data);
  if (recording.uwb_truth.empty() || recording.meta.lighting_zones.empty()) {
    std::cerr << "attention: " << data
              << " has no uwb_truth.csv or no lighting zones: the segments stay unmarked\n";
  }
  const LearnedFusion fusion(ResolvePath(flags.Get("net")));
  TrackerAnchorSelection selection;
  TrackerConfig config;
  const std::string selector = flags.Get("selector");
  if (selector != "none") config["selector"] = ResolvePath(selector);
  selection.Load("attention", config);
  fusion.CheckSelection("attention", selection.has_selector());
  FLAGS_minloglevel = std::max(FLAGS_minloglevel, static_cast<int>(google::GLOG_WARNING));
  const std::vector<AttentionPoint> points =
      AttentionOverTime(recording, fusion, selection.Select());
  // Segments: dim (GT in a dim zone), NLoS (bright, at least 40 % of the recent ranges
  // NLoS: three of seven anchors), and the rest (bright, mostly LoS).
  struct Mean {
    double rf = 0.0, vo = 0.0;
    int n = 0;
  };
  Mean dim, nlos, clear;
  for (const AttentionPoint& p : points) {
    Mean& m = p.dim ? dim : (p.nlos_share >= 0.4 ? nlos : clear);
    m.rf += p.a_rf;
    m.vo += p.a_vo;
    ++m.n;
  }
  std::printf("attention of %s on %s (means; 1 = full weight)\n", flags.Get("net").c_str(),
              data.c_str());
  std::printf("segment                    nodes   a_rf   a_vo\n");
  for (const auto& [name, m] :
       std::vector<std::pair<std::string, Mean>>{{"bright, mostly LoS", clear},
                                                 {"dim (VO weak)", dim},
                                                 {"NLoS >= 40% (RF weak)", nlos}}) {
    if (m.n == 0) {
      std::printf("%-25s %6d      -      -\n", name.c_str(), 0);
    } else {
      std::printf("%-25s %6d  %.3f  %.3f\n", name.c_str(), m.n, m.rf / m.n, m.vo / m.n);
    }
  }
  if (flags.Has("csv")) {
    std::string csv = "t,agent,a_rf,a_vo,dim,nlos_share\n";
    char line[160];
    for (const AttentionPoint& p : points) {
      std::snprintf(line, sizeof(line), "%.9f,%s,%.6f,%.6f,%d,%.3f\n", p.t_ns * 1e-9,
                    p.agent.c_str(), p.a_rf, p.a_vo, p.dim ? 1 : 0, p.nlos_share);
      csv += line;
    }
    std::ofstream(flags.Get("csv")) << csv;
    std::printf("wrote %s\n", flags.Get("csv").c_str());
  }
  return 0;
}

}  // namespace rovar::app
