#include "rovar/trackers/graph_tracker.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <utility>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/smoother.hpp"

namespace rovar {

namespace {

bool BoolSetting(const std::string& tracker,
                 const TrackerConfig& config,
                 const std::string& key,
                 bool fallback) {
  const auto it = config.find(key);
  if (it == config.end()) return fallback;
  if (it->second == "true") return true;
  if (it->second == "false") return false;
  throw DataError("tracker " + tracker + ": " + key + " must be true or false, got '" + it->second +
                  "'");
}

}  // namespace

GraphTracker::GraphTracker(const TrackerConfig& config, bool learned) {
  const std::string name = learned ? "rovar" : "rovar-graph";
  std::vector<std::string> known = {"config", "mode", "selector", "map", "epoch_span_s"};
  if (learned) {
    known.insert(known.end(), {"model", "learned_weights", "learned_prior", "graph_all_anchors",
                               "unselected_weight"});
  }
  CheckTrackerConfig(name, config, known);
  const auto file = config.find("config");
  if (file != config.end() && !file->second.empty()) config_ = graph::LoadGraphConfig(file->second);
  if (learned) config_.mode = "online";
  const auto mode = config.find("mode");
  if (mode != config.end()) {
    if (mode->second != "batch" && mode->second != "online") {
      throw DataError("tracker " + name + ": mode must be batch or online, got '" + mode->second +
                      "'");
    }
    config_.mode = mode->second;
  }
  selection_.Load(name, config);
  ApplyEpochSpan(name, config, &epochs_);
  if (learned) {
    const auto model = config.find("model");
    if (model == config.end() || model->second.empty()) {
      throw DataError("tracker rovar: give the FusionNet model file ('model')");
    }
    fusion_ = std::make_unique<LearnedFusion>(model->second);
    if (fusion_->config().kind != "rovar") {
      throw DataError("tracker rovar: " + model->second + " is not a FusionNet model");
    }
    fusion_->CheckSelection(name, selection_.has_selector());
    learned_.weights = BoolSetting(name, config, "learned_weights", false);
    learned_.prior = BoolSetting(name, config, "learned_prior", true);
    learned_.graph_all_anchors = BoolSetting(name, config, "graph_all_anchors", true);
    const auto weight = config.find("unselected_weight");
    if (weight != config.end()) {
      char* end = nullptr;
      learned_.unselected_weight = std::strtod(weight->second.c_str(), &end);
      if (weight->second.empty() || *end != '\0' || !(learned_.unselected_weight >= 0.0) ||
          learned_.unselected_weight > 1.0) {
        throw DataError("tracker rovar: unselected_weight must be a number in [0, 1], got '" +
                        weight->second + "'");
      }
    }
  }
}

GraphTracker::~GraphTracker() = default;

std::vector<graph::NodeInput> GraphTracker::NodeInputs(const Recording& recording) const {
  graph::GraphInputOptions input_options;
  input_options.epochs = epochs_;
  input_options.select = selection_.Select();
  input_options.wall_map = selection_.map();
  input_options.fill_rate_hz = config_.fill_rate_hz;
  input_options.horizon_s = config_.horizon_s;
  input_options.vo.deltas.max_gap_s = config_.vo_gap_s;
  input_options.vo.deltas.gap_intervals = config_.vo_gap_intervals;
  input_options.with_imu =
      config_.factors.Has("imu") &&
      (config_.mode == "batch" || graph::WindowFusesImu(graph::TagMountOf(recording.meta)));
  graph::GraphInputReport input_report;
  std::vector<graph::NodeInput> inputs =
      graph::BuildNodeInputs(recording, input_options, &input_report);
  if (!fusion_) return inputs;
  std::vector<std::string> anchors;
  for (const Anchor& a : recording.anchors) anchors.push_back(a.id);
  const std::vector<std::optional<learned::FusionOutput>> outputs = fusion_->Run(inputs, anchors);
  if (learned_.graph_all_anchors && input_options.select) {
    // The network reads the selected anchors; the graph takes every range (gated and
    // robust, the unselected ones weighted down): the same nodes, as the epochs do not
    // depend on the selection.
    graph::GraphInputOptions all = input_options;
    all.select = {};
    all.wall_map = nullptr;
    std::vector<graph::NodeInput> every = graph::BuildNodeInputs(recording, all, &input_report);
    WeightUnselected(inputs, learned_.unselected_weight, &every);
    inputs = std::move(every);
  }
  ApplyLearnedOutputs(outputs, fusion_->model().attention_mean(), learned_, &inputs);
  return inputs;
}

Trajectories GraphTracker::Track(const Recording& recording) {
  return Smooth(NodeInputs(recording), graph::TagMounts(recording.meta, recording.Agents()),
                !recording.inter_agent.empty());
}

Trajectories GraphTracker::TrackAndRelease(Recording&& recording) {
  std::vector<graph::NodeInput> inputs = NodeInputs(recording);
  std::map<std::string, factors::TagMount> mounts =
      graph::TagMounts(recording.meta, recording.Agents());
  const bool linked = !recording.inter_agent.empty();
  recording = Recording{};  // the streams are in the inputs now: free for the graph
  return Smooth(std::move(inputs), std::move(mounts), linked);
}

Trajectories GraphTracker::Smooth(std::vector<graph::NodeInput> inputs,
                                  std::map<std::string, factors::TagMount> mounts,
                                  bool linked) {
  report_ = GraphTrackReport{};
  report_.mode = config_.mode;
  const std::vector<graph::NodeEstimate> estimates =
      config_.mode == "online" ? SmoothOnline(inputs, mounts, linked)
                               : SmoothBatch(std::move(inputs), mounts, linked);
  LOG(INFO) << Name() << " (" << config_.mode << "): " << report_.stats.nodes << " nodes";
  return graph::ToTrajectories(estimates);
}

std::vector<graph::NodeEstimate> GraphTracker::SmoothOnline(
    const std::vector<graph::NodeInput>& inputs,
    const std::map<std::string, factors::TagMount>& mounts,
    bool linked) {
  // One window for everyone when agents are linked by inter-agent ranges, else one per
  // agent; either way the inputs go in time order.
  graph::AgentWindows windows(config_.smoother, config_.factors, mounts, linked);
  std::vector<graph::NodeEstimate> estimates;
  report_.update_ms.reserve(inputs.size());
  for (const graph::NodeInput& input : inputs) {
    const auto start = std::chrono::steady_clock::now();
    const std::optional<graph::NodeEstimate> newest = windows.Update(input);
    report_.update_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    if (newest) estimates.push_back(*newest);
  }
  windows.Finish();
  report_.stats = windows.stats();
  return estimates;
}

std::vector<graph::NodeEstimate> GraphTracker::SmoothBatch(
    std::vector<graph::NodeInput> inputs,
    const std::map<std::string, factors::TagMount>& mounts,
    bool linked) {
  // One problem for everyone when agents are linked by inter-agent ranges, else one per
  // agent in parallel threads. Each input is held once, and freed once in the graph.
  std::vector<std::vector<graph::NodeInput>> groups;
  if (linked) {
    groups.push_back(std::move(inputs));
  } else {
    std::map<std::string, size_t> index;
    for (graph::NodeInput& input : inputs) {
      const auto [it, added] = index.emplace(input.agent, groups.size());
      if (added) groups.emplace_back();
      groups[it->second].push_back(std::move(input));
    }
    std::vector<graph::NodeInput>().swap(inputs);
  }
  std::vector<std::vector<graph::NodeEstimate>> results(groups.size());
  std::vector<graph::SmootherStats> group_stats(groups.size());
  std::vector<double> solve_s(groups.size(), 0.0);
  std::vector<std::string> fallbacks(groups.size());
  const auto solve = [&](std::vector<graph::NodeInput>* inputs, size_t g) {
    graph::BatchSmoother batch(config_.smoother, config_.factors, mounts);
    for (graph::NodeInput& input : *inputs) {
      batch.Update(input);
      input = graph::NodeInput{};  // its memory serves the next nodes
    }
    std::vector<graph::NodeInput>().swap(*inputs);
    results[g] = batch.Estimate();
    group_stats[g] = batch.stats();
    solve_s[g] += batch.last_solve_s();
  };
  const auto run = [&](size_t g) {
    // A guard against a wrong minimum of the IMU's problem: its solution is checked
    // against the same problem without the IMU, and kept unless it rejects over twice
    // the ranges (+ 1 %) that one does.
    const bool inertial = std::any_of(groups[g].begin(), groups[g].end(),
                                      [](const graph::NodeInput& in) { return !in.imu.empty(); });
    std::vector<graph::NodeInput> plain;
    if (inertial) {
      plain = groups[g];
      for (graph::NodeInput& input : plain) std::vector<ImuSample>().swap(input.imu);
    }
    solve(&groups[g], g);
    if (!inertial) return;
    const auto rejected = [](const graph::SmootherStats& stats) {
      const auto it = stats.rejected.find("uwb_range");
      return it == stats.rejected.end() ? 0 : it->second;
    };
    const int ranges = rejected(group_stats[g]) + group_stats[g].factors["uwb_range"];
    const int with_imu = rejected(group_stats[g]);
    std::vector<graph::NodeEstimate> kept = std::move(results[g]);
    graph::SmootherStats kept_stats = std::move(group_stats[g]);
    solve(&plain, g);
    const int without = rejected(group_stats[g]);
    if (with_imu <= 2 * without + ranges / 100) {
      results[g] = std::move(kept);
      group_stats[g] = std::move(kept_stats);
      return;
    }
    fallbacks[g] = "the IMU left out (its solution rejected " + std::to_string(with_imu) + " of " +
                   std::to_string(ranges) + " ranges, " + std::to_string(without) + " without it)";
    LOG(WARNING) << Name() << " batch: " << fallbacks[g];
  };
  std::vector<std::thread> threads;
  for (size_t g = 1; g < groups.size(); ++g) threads.emplace_back(run, g);
  if (!groups.empty()) run(0);
  for (std::thread& t : threads) t.join();
  std::vector<graph::NodeEstimate> estimates;
  for (size_t g = 0; g < groups.size(); ++g) {
    estimates.insert(estimates.end(), results[g].begin(), results[g].end());
    graph::Accumulate(group_stats[g], &report_.stats);
    report_.batch_solve_s += solve_s[g];
    if (!fallbacks[g].empty()) report_.fallbacks.push_back(fallbacks[g]);
  }
  return estimates;
}

std::vector<std::string> GraphTracker::ReportLines() const {
  std::vector<std::string> lines;
  std::string factors;
  for (const auto& [type, n] : report_.stats.factors) {
    factors += (factors.empty() ? "" : ", ") + type + " " + std::to_string(n);
  }
  lines.push_back(Name() + " " + report_.mode + ": " + std::to_string(report_.stats.nodes) +
                  " nodes; factors: " + factors);
  if (!report_.stats.rejected.empty() || report_.stats.rejected_inputs > 0) {
    std::string rejected;
    for (const auto& [type, n] : report_.stats.rejected) {
      rejected += (rejected.empty() ? "" : ", ") + type + " " + std::to_string(n);
    }
    lines.push_back("rejected: " + std::to_string(report_.stats.rejected_inputs) +
                    " late/duplicate inputs" + (rejected.empty() ? "" : "; gated: " + rejected));
  }
  if (!report_.stats.tuned.empty()) {
    std::string tuned;
    for (const auto& [name, value] : report_.stats.tuned) {
      char number[32];
      std::snprintf(number, sizeof(number), "%.3g", value);
      tuned += (tuned.empty() ? "" : "; ") + name + " " + number;
    }
    lines.push_back("estimated from the data (newest): " + tuned);
  }
  for (const std::string& fallback : report_.fallbacks) lines.push_back("batch: " + fallback);
  if (report_.stats.restarts > 0 || report_.stats.withheld > 0) {
    lines.push_back(std::to_string(report_.stats.restarts) +
                    " restart(s) after a gap past the dead-reckoning horizon; " +
                    std::to_string(report_.stats.withheld) +
                    " estimate(s) withheld as undetermined (window max_output_sigma_m)");
  }
  char buffer[160];
  if (!report_.update_ms.empty()) {
    std::vector<double> sorted = report_.update_ms;
    std::sort(sorted.begin(), sorted.end());
    std::snprintf(
        buffer, sizeof(buffer), "per-update latency: median %.3f ms, p99 %.3f ms over %zu updates",
        eval::Percentile(sorted, 50), eval::Percentile(sorted, 99), report_.update_ms.size());
    lines.push_back(buffer);
  } else if (report_.mode == "batch") {
    std::snprintf(buffer, sizeof(buffer), "batch solve: %.3f s", report_.batch_solve_s);
    lines.push_back(buffer);
  }
  return lines;
}

}  // namespace rovar
