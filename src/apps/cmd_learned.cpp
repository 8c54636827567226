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
#include "rovar/trackers/learned_training.hpp"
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
  FusionTrainingSpec spec;
  spec.config.kind = model_kind;
  spec.config.anchor_slots = flags.GetInt("anchor-slots");
  spec.config.cross_attention = !flags.Has("no-cross-attention");
  spec.config.anchor_selection = selector != "none";
  if (bb) spec.config.embed = spec.config.lstm_hidden = 128;  // the larger black box
  if (selector != "none") {
    spec.selector = ResolvePath(selector);
    if (rf::AnchorSelector::Load(spec.selector).uses_los()) {
      spec.map_for = [&](size_t i) {
        return recordings[i].meta.environment.empty()
                   ? std::string()
                   : EnvironmentMapPath("auto", recordings[i], names[i]);
      };
    }
  }
  spec.fraction = fraction;
  spec.seed = seed;
  spec.train.max_epochs = quick ? 5 : flags.GetInt("epochs");
  spec.train.sequence_length = flags.GetInt("sequence-length");
  spec.train.patience = flags.GetInt("patience");
  spec.train.attention_supervision = flags.GetDouble("attention-supervision");
  const int max_epochs = spec.train.max_epochs;
  const auto show = [&](const learned::TrainEpoch& e) {
    const int width = 20;
    const int done = width * e.epoch / max_epochs;
    const double left = e.seconds / e.epoch * (max_epochs - e.epoch);
    char line[240];
    std::snprintf(line, sizeof(line),
                  "[%s%s] epoch %d/%d  loss %.4f  validation median ATE %.3f m  %s elapsed, "
                  "<= %s left",
                  std::string(done, '=').c_str(), std::string(width - done, ' ').c_str(), e.epoch,
                  max_epochs, e.train_loss, e.validation_median_m,
                  experiments::FormatElapsed(e.seconds).c_str(),
                  experiments::FormatElapsed(left).c_str());
    progress(line);
  };
  // --fraction: the first part of the training recordings (in the split's shuffled
  // order; validation and test unchanged), for the training-data-size curve.
  FLAGS_minloglevel = std::max(FLAGS_minloglevel, static_cast<int>(google::GLOG_WARNING));
  const FusionTrainingResult trained = TrainFusionModel(recordings, names, spec, progress, show);
  trained.model.Save(out);
  const learned::TrainReport& report = trained.report;
  std::printf("%s: %lld parameters; best epoch %d of %zu, validation median ATE %.3f m\n",
              bb ? "BlackBoxNet" : "FusionNet", static_cast<long long>(report.parameters),
              report.best_epoch, report.epochs.size(), report.best_validation_median_m);
  std::printf(
      "covariance calibration: validation NEES %.2f -> scale %.3f; mean attention a_rf %.3f, "
      "a_vo %.3f\n",
      report.raw_validation_nees, report.covariance_scale, trained.model.attention_mean().x(),
      trained.model.attention_mean().y());
  if (trained.test.count > 0) {
    std::printf("test split (%d sequences, %d nodes): median ATE %.3f m, p90 %.3f m\n",
                trained.test_sequences, trained.test.count, trained.test.median, trained.test.p90);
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
  std::printf(
      "attention of %s on %s (means; 1 = full weight; q: the reliability targets "
      "the masks are trained to predict, from the GT)\n",
      flags.Get("net").c_str(), data.c_str());
  std::printf("segment                         nodes   a_rf   a_vo   q_rf   q_vo\n");
  for (const AttentionSegmentMean& m : MeansBySegment(points)) {
    std::printf("%-30s %6d", SegmentName(m.segment), m.nodes);
    if (m.nodes == 0) {
      std::printf("      -      -");
    } else {
      std::printf("  %.3f  %.3f", m.a_rf, m.a_vo);
    }
    if (m.with_gt == 0) {
      std::printf("      -      -\n");
    } else {
      std::printf("  %.3f  %.3f\n", m.q_rf, m.q_vo);
    }
  }
  if (flags.Has("csv")) {
    std::string csv = "t,agent,a_rf,a_vo,dim,nlos_share,q_rf,q_vo\n";
    char line[200];
    for (const AttentionPoint& p : points) {
      std::snprintf(line, sizeof(line), "%.9f,%s,%.6f,%.6f,%d,%.3f,%.6f,%.6f\n", p.t_ns * 1e-9,
                    p.agent.c_str(), p.a_rf, p.a_vo, p.dim ? 1 : 0, p.nlos_share, p.q_rf, p.q_vo);
      csv += line;
    }
    std::ofstream(flags.Get("csv")) << csv;
    std::printf("wrote %s\n", flags.Get("csv").c_str());
  }
  return 0;
}

}  // namespace rovar::app
