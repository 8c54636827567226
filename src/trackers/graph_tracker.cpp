#include "rovar/trackers/graph_tracker.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "rovar/error.hpp"
#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/smoother.hpp"

namespace rovar {
namespace {

std::map<std::string, factors::TagMount> Mounts(const Recording& recording) {
  std::map<std::string, factors::TagMount> mounts;
  for (const std::string& agent : recording.Agents()) {
    factors::TagMount mount;
    mount.tag_height_m = recording.meta.tag_height_m.value_or(0.0);
    mount.p_b_tag = recording.meta.p_b_tag;
    mounts[agent] = mount;
  }
  return mounts;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace

GraphTracker::GraphTracker(const TrackerConfig& config) {
  CheckTrackerConfig("rovar-graph", config, {"config", "mode", "selector", "map"});
  const auto file = config.find("config");
  if (file != config.end() && !file->second.empty()) config_ = graph::LoadGraphConfig(file->second);
  const auto mode = config.find("mode");
  if (mode != config.end()) {
    if (mode->second != "batch" && mode->second != "online") {
      throw DataError("tracker rovar-graph: mode must be batch or online, got '" + mode->second +
                      "'");
    }
    config_.mode = mode->second;
  }
  selection_.Load("rovar-graph", config);
}

Trajectories GraphTracker::Track(const Recording& recording) {
  graph::GraphInputOptions input_options;
  input_options.select = selection_.Select();
  input_options.wall_map = selection_.map();
  input_options.fill_rate_hz = config_.fill_rate_hz;
  graph::GraphInputReport input_report;
  const std::vector<graph::NodeInput> inputs =
      graph::BuildNodeInputs(recording, input_options, &input_report);
  const std::map<std::string, factors::TagMount> mounts = Mounts(recording);

  report_ = GraphTrackReport{};
  report_.mode = config_.mode;
  const auto add_stats = [this](const graph::SmootherStats& stats) {
    report_.nodes += stats.nodes;
    report_.rejected_inputs += stats.rejected_inputs;
    for (const auto& [type, n] : stats.factors) report_.factors[type] += n;
    for (const auto& [type, n] : stats.rejected) report_.rejected[type] += n;
  };

  std::vector<graph::NodeEstimate> estimates;
  if (config_.mode == "online") {
    // One window for everyone when agents are linked by inter-agent ranges, else one
    // per agent (each device runs its own); either way the inputs go in time order.
    const bool joint = !recording.inter_agent.empty();
    std::map<std::string, std::unique_ptr<graph::WindowSmoother>> windows;
    report_.update_ms.reserve(inputs.size());
    for (const graph::NodeInput& input : inputs) {
      std::unique_ptr<graph::WindowSmoother>& window = windows[joint ? "" : input.agent];
      if (!window) {
        window = std::make_unique<graph::WindowSmoother>(config_.smoother, config_.factors, mounts);
      }
      const auto start = std::chrono::steady_clock::now();
      const std::optional<graph::NodeEstimate> newest = window->Update(input);
      report_.update_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
      if (newest) estimates.push_back(*newest);
    }
    for (const auto& [name, window] : windows) add_stats(window->stats());
  } else {
    // One problem for everyone when agents are linked by inter-agent ranges, else one
    // per agent in parallel threads.
    std::vector<std::vector<graph::NodeInput>> groups;
    if (!recording.inter_agent.empty()) {
      groups.push_back(inputs);
    } else {
      std::map<std::string, size_t> index;
      for (const graph::NodeInput& input : inputs) {
        const auto [it, added] = index.emplace(input.agent, groups.size());
        if (added) groups.emplace_back();
        groups[it->second].push_back(input);
      }
    }
    std::vector<std::vector<graph::NodeEstimate>> results(groups.size());
    std::vector<graph::SmootherStats> stats(groups.size());
    std::vector<double> solve_s(groups.size(), 0.0);
    const auto run = [&](size_t g) {
      graph::BatchSmoother batch(config_.smoother, config_.factors, mounts);
      for (const graph::NodeInput& input : groups[g]) batch.Update(input);
      results[g] = batch.Estimate();
      stats[g] = batch.stats();
      solve_s[g] = batch.last_solve_s();
    };
    std::vector<std::thread> threads;
    for (size_t g = 1; g < groups.size(); ++g) threads.emplace_back(run, g);
    if (!groups.empty()) run(0);
    for (std::thread& t : threads) t.join();
    for (size_t g = 0; g < groups.size(); ++g) {
      estimates.insert(estimates.end(), results[g].begin(), results[g].end());
      add_stats(stats[g]);
      report_.batch_solve_s += solve_s[g];
    }
  }
  LOG(INFO) << "rovar-graph (" << config_.mode << "): " << report_.nodes << " nodes";
  return graph::ToTrajectories(estimates, mounts);
}

std::vector<std::string> GraphTracker::ReportLines() const {
  std::vector<std::string> lines;
  std::string factors;
  for (const auto& [type, n] : report_.factors) {
    factors += (factors.empty() ? "" : ", ") + type + " " + std::to_string(n);
  }
  lines.push_back("rovar-graph " + report_.mode + ": " + std::to_string(report_.nodes) +
                  " nodes; factors: " + factors);
  if (!report_.rejected.empty() || report_.rejected_inputs > 0) {
    std::string rejected;
    for (const auto& [type, n] : report_.rejected) {
      rejected += (rejected.empty() ? "" : ", ") + type + " " + std::to_string(n);
    }
    lines.push_back("rejected: " + std::to_string(report_.rejected_inputs) +
                    " late/duplicate inputs" + (rejected.empty() ? "" : "; gated: " + rejected));
  }
  char buffer[160];
  if (!report_.update_ms.empty()) {
    std::snprintf(buffer, sizeof(buffer),
                  "per-update latency: median %.3f ms, p99 %.3f ms over %zu updates",
                  Percentile(report_.update_ms, 0.5), Percentile(report_.update_ms, 0.99),
                  report_.update_ms.size());
    lines.push_back(buffer);
  } else if (report_.mode == "batch") {
    std::snprintf(buffer, sizeof(buffer), "batch solve: %.3f s", report_.batch_solve_s);
    lines.push_back(buffer);
  }
  return lines;
}

}  // namespace rovar
