#include "rovar/graph/graph_inputs.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "rovar/error.hpp"

namespace rovar::graph {

bool GraphInputOptions::IsValid(std::string* error) const {
  if (!epochs.IsValid(error) || !multilateration.IsValid(error) || !vo.IsValid(error)) {
    return false;
  }
  if (!(fill_rate_hz >= 0.0) || fill_rate_hz > 1000.0) {
    if (error) *error = "GraphInputOptions: fill_rate_hz must be in [0, 1000]";
    return false;
  }
  if (!(horizon_s > 0.0) || horizon_s > 86400.0) {
    if (error) *error = "GraphInputOptions: horizon_s must be in (0, 86400]";
    return false;
  }
  return true;
}

rf::EpochOptions NodeEpochs(rf::EpochOptions epochs) {
  epochs.close_on_repeat = true;
  return epochs;
}

NodeInput MakeEpochNode(const Recording& anchors,
                        const rf::RangeEpoch& epoch,
                        const GraphInputOptions& options,
                        const rf::MultilaterationOptions& multilateration,
                        rf::MotionPropagator* propagator,
                        GraphInputReport* report) {
  CHECK(epoch.superseded.empty()) << "a graph epoch closes on every repeat (NodeEpochs)";
  std::vector<rf::AnchorReading> readings =
      rf::BuildAnchorReadings(anchors, epoch, propagator->Offsets(epoch));
  if (options.select) rf::AnnotateReadings(&readings, multilateration, options.wall_map);
  rf::MultilaterationResult fix;
  const rf::RfFeatures features = rf::ComputeRfFeatures(
      epoch.t_ns, epoch.agent, readings, options.select, multilateration, std::nullopt, &fix);
  NodeInput node;
  node.agent = epoch.agent;
  node.t_ns = epoch.t_ns;
  std::vector<bool> selected(readings.size(), !options.select);
  if (options.select) {
    for (int i : options.select(readings)) selected.at(i) = true;
  }
  for (size_t i = 0; i < readings.size(); ++i) {
    if (selected[i]) {
      node.ranges.push_back(readings[i].range);
      node.ranges_rx_power_dbm.push_back(
          readings[i].rx_power_dbm.value_or(std::numeric_limits<double>::quiet_NaN()));
    } else {
      ++node.ranges_unselected;
    }
  }
  if (features.ok()) {
    node.fix_xy = Eigen::Vector2d(features.x_u, features.y_u);
    node.fix_cov = features.cov_xy;
    if (features.z_estimated) node.fix_z = features.z_u;
    node.fix_residual_rms_m = features.residual_rms_m;
    propagator->AddFix(epoch.t_ns, Eigen::Vector3d(features.x_u, features.y_u, features.z_u));
  }
  report->ranges_selected += static_cast<int>(node.ranges.size());
  report->ranges_unselected += node.ranges_unselected;
  ++report->epochs;
  return node;
}

namespace {

// One agent's nodes before the VO and peer ranges are attached.
std::vector<NodeInput> EpochNodes(const Recording& recording,
                                  const std::string& agent,
                                  const GraphInputOptions& options,
                                  const rf::MultilaterationOptions& multilateration,
                                  GraphInputReport* report) {
  std::vector<NodeInput> nodes;
  rf::MotionPropagator propagator(options.epochs);
  for (const rf::RangeEpoch& epoch :
       rf::GroupEpochs(recording, agent, NodeEpochs(options.epochs))) {
    if (!nodes.empty() && epoch.t_ns <= nodes.back().t_ns) continue;  // repeated time
    nodes.push_back(MakeEpochNode(recording, epoch, options, multilateration, &propagator, report));
  }
  return nodes;
}

// Fixed-rate nodes in the gaps between epochs that VO covers: inside the VO stream,
// never in a step of it longer than the VO gap (no motion there: the slots up to the
// sample after the gap are skipped), and at most horizon_s after the epoch before.
std::vector<NodeInput> WithFillNodes(std::vector<NodeInput> nodes,
                                     const std::vector<VoSample>& vo,
                                     const std::string& agent,
                                     const GraphInputOptions& options,
                                     GraphInputReport* report) {
  if (options.fill_rate_hz <= 0.0 || vo.empty()) return nodes;
  const int64_t step = static_cast<int64_t>(std::llround(1e9 / options.fill_rate_hz));
  const int64_t max_gap = step + step / 2;
  const int64_t horizon = SecondsToNs(options.horizon_s);
  const int64_t vo_gap = SecondsToNs(options.vo.deltas.MaxGapS());
  std::vector<NodeInput> out;
  out.reserve(nodes.size());
  const auto fill = [&](int64_t from, int64_t to) {  // nodes in (from, to), to exclusive
    for (int64_t t = from + step; to - t > step / 2; t += step) {
      if (t - from > horizon) {
        ++report->fill_horizon_stops;
        return;
      }
      if (t > vo.back().t_ns) return;
      const int64_t resume = vo::VoResumeTime(vo, t, vo_gap);
      if (resume > t) {  // to the last slot before the sample that ends the gap
        t = from + ((resume - from - 1) / step) * step;
        continue;
      }
      NodeInput node;
      node.agent = agent;
      node.t_ns = t;
      out.push_back(std::move(node));
      ++report->fill_nodes;
    }
  };
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (i > 0 && nodes[i].t_ns - nodes[i - 1].t_ns > max_gap)
      fill(nodes[i - 1].t_ns, nodes[i].t_ns);
    out.push_back(std::move(nodes[i]));
  }
  if (!out.empty() && vo.back().t_ns - out.back().t_ns > max_gap)
    fill(out.back().t_ns, vo.back().t_ns + step);
  return out;
}

// Each of the agent's IMU samples to the node whose interval (previous node, node] holds
// it; the first node also takes the samples before it.
void AttachImu(const std::vector<ImuSample>& imu,
               const std::string& agent,
               std::vector<NodeInput>* nodes,
               GraphInputReport* report) {
  for (const ImuSample& s : imu) {
    if (s.agent != agent) continue;
    ++report->imu_samples;
    const auto it =
        std::lower_bound(nodes->begin(), nodes->end(), s.t_ns,
                         [](const NodeInput& node, int64_t t) { return node.t_ns < t; });
    if (it == nodes->end()) {
      ++report->imu_samples_unused;
      continue;
    }
    it->imu.push_back(s);
  }
}

// Marks the nodes more than horizon_s after the agent's previous one (time order).
void MarkRestarts(double horizon_s, std::vector<NodeInput>* nodes, GraphInputReport* report) {
  const int64_t horizon = SecondsToNs(horizon_s);
  for (size_t i = 1; i < nodes->size(); ++i) {
    NodeInput& node = (*nodes)[i];
    node.restart = node.t_ns - (*nodes)[i - 1].t_ns > horizon;
    report->restarts += node.restart;
  }
}

}  // namespace

std::vector<NodeInput> BuildNodeInputs(const Recording& recording,
                                       const GraphInputOptions& options,
                                       GraphInputReport* report) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  if (recording.uwb.empty()) throw DataError("graph: the recording has no uwb.csv ranges");
  GraphInputReport local;
  GraphInputReport& out_report = report ? *report : local;
  out_report = GraphInputReport{};
  rf::MultilaterationOptions multilateration = options.multilateration;
  if (!multilateration.tag_height_m) multilateration.tag_height_m = recording.meta.tag_height_m;

  std::vector<NodeInput> all;
  for (const std::string& agent : recording.Agents()) {
    std::vector<NodeInput> nodes =
        EpochNodes(recording, agent, options, multilateration, &out_report);
    const std::vector<VoSample> vo = vo::VoOfAgent(recording.vo, agent);
    GraphInputOptions at_rate = options;  // the VO gap rule at this stream's rate
    at_rate.vo = vo::AtStreamRate(options.vo, recording.meta.vo_rate_hz, vo);
    nodes = WithFillNodes(std::move(nodes), vo, agent, at_rate, &out_report);
    if (nodes.empty()) continue;
    MarkRestarts(options.horizon_s, &nodes, &out_report);
    if (vo.size() >= 2) {
      std::vector<int64_t> times;
      times.reserve(nodes.size());
      for (const NodeInput& node : nodes) times.push_back(node.t_ns);
      const std::vector<vo::VoFeatures> features = vo::ComputeVoFeatures(vo, times, at_rate.vo);
      for (size_t i = 0; i < features.size(); ++i) {
        if (!features[i].valid) continue;
        nodes[i + 1].vo = features[i];
        ++out_report.vo_intervals;
        out_report.vo_resets += features[i].reset;
      }
    }
    // Inter-agent ranges to the node whose interval holds them.
    for (const InterAgentRange& r : recording.inter_agent) {
      if (r.agent != agent) continue;
      ++out_report.peer_ranges;
      const auto it =
          std::lower_bound(nodes.begin(), nodes.end(), r.t_ns,
                           [](const NodeInput& node, int64_t t) { return node.t_ns < t; });
      if (it == nodes.end() || (it == nodes.begin() && r.t_ns < it->t_ns)) {
        ++out_report.peer_ranges_unused;
        continue;
      }
      it->peer_ranges.push_back({r.peer, r.t_ns, r.range_m});
    }
    if (options.with_imu) AttachImu(recording.imu, agent, &nodes, &out_report);
    for (NodeInput& node : nodes) all.push_back(std::move(node));
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const NodeInput& a, const NodeInput& b) { return a.t_ns < b.t_ns; });
  LOG(INFO) << "graph inputs: " << all.size() << " nodes (" << out_report.epochs << " epochs, "
            << out_report.fill_nodes << " fixed-rate, stopped at the horizon "
            << out_report.fill_horizon_stops << " times; " << out_report.restarts << " restarts), "
            << out_report.ranges_selected << " ranges selected, " << out_report.ranges_unselected
            << " not, " << out_report.vo_intervals << " VO intervals (" << out_report.vo_resets
            << " resets), " << out_report.peer_ranges << " inter-agent ranges, "
            << out_report.imu_samples << " IMU samples (" << out_report.imu_samples_unused
            << " after the last node)";
  return all;
}

}  // namespace rovar::graph
