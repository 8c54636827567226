#pragma once
// `rovar-graph`: UWB ranges and VO in the factor graph, no learning (graph/smoother.hpp).
// Batch: the whole recording smoothed at once (every agent in one problem when there
// are inter-agent ranges, otherwise one problem per agent, in parallel threads). Online:
// the node inputs replayed in time order through the WindowSmoother (push a node, get
// the newest estimate; one window for all agents with inter-agent ranges, else one per
// agent), the trajectory being those newest estimates, with the per-update latency
// measured.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rovar/graph/graph_config.hpp"
#include "rovar/graph/smoother.hpp"
#include "rovar/trackers/learned_trackers.hpp"
#include "rovar/trackers/rf_tracker.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar {

struct GraphTrackReport {
  std::string mode;
  graph::SmootherStats stats;     // summed over the windows / batch problems
  std::vector<double> update_ms;  // online: per update (solve + marginalisation)
  double batch_solve_s = 0.0;     // batch: the solves, summed over the problems
  // batch: the problems whose IMU solution was dropped for the one without it (why).
  std::vector<std::string> fallbacks;
};

class GraphTracker : public Tracker {
 public:
  // Config keys: "config" (config/tracker.yaml; absent: GraphConfig{}), "mode" (batch |
  // online: overrides the file's), "selector" and "map" (TrackerAnchorSelection),
  // "epoch_span_s" (ApplyEpochSpan).
  // `rovar` (learned = true) adds "model" (a FusionNet file, required; its outputs go
  // into the graph, learned_trackers.hpp), "learned_weights" (true | false, default false:
  // the attention masks as factor weights measured worse than the graph's own noise
  // models and gates, README), "learned_prior" (true | false, default true),
  // "graph_all_anchors" (true | false) and
  // "unselected_weight" ([0, 1]; LearnedFactorOptions); its mode defaults to online.
  explicit GraphTracker(const TrackerConfig& config = {}, bool learned = false);
  ~GraphTracker() override;
  std::string Name() const override { return fusion_ ? "rovar" : "rovar-graph"; }
  Trajectories Track(const Recording& recording) override;
  // Frees the recording once its node inputs are built, before the graph (batch memory).
  Trajectories TrackAndRelease(Recording&& recording) override;
  std::vector<std::string> ReportLines() const override;
  const GraphTrackReport& report() const { return report_; }

 private:
  // The nodes' inputs (with the learned outputs for `rovar`), in time order.
  std::vector<graph::NodeInput> NodeInputs(const Recording& recording) const;
  // The inputs through the window (online) or the batch; linked: inter-agent ranges
  // join the agents in one problem.
  Trajectories Smooth(std::vector<graph::NodeInput> inputs,
                      std::map<std::string, factors::TagMount> mounts,
                      bool linked);
  std::vector<graph::NodeEstimate> SmoothOnline(
      const std::vector<graph::NodeInput>& inputs,
      const std::map<std::string, factors::TagMount>& mounts,
      bool linked);
  std::vector<graph::NodeEstimate> SmoothBatch(
      std::vector<graph::NodeInput> inputs,
      const std::map<std::string, factors::TagMount>& mounts,
      bool linked);

  graph::GraphConfig config_;
  std::unique_ptr<LearnedFusion> fusion_;  // `rovar`
  LearnedFactorOptions learned_;
  TrackerAnchorSelection selection_;
  rf::EpochOptions epochs_;
  GraphTrackReport report_;
};

}  // namespace rovar
