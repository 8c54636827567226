#pragma once
// From a recording to the factor graph's node inputs (node_input.hpp), the same for the
// online window (replayed in time order) and the batch smoother, so that the two see
// exactly the same measurements.
//
// Per agent: the UWB ranges are grouped into epochs (rf/epochs.hpp) with the tag's
// motion inside an epoch propagated from the previous fixes; the anchor selection picks
// the anchors of each epoch (unselected ranges give no factor); each epoch is a node.
// While UWB is silent (an outage) fixed-rate nodes at fill_rate_hz keep the VO going,
// where VO runs (never across a gap in the VO stream) and for at most horizon_s after
// the agent's last epoch: past that the position rests on dead reckoning alone and is no
// longer determined. A node more than horizon_s after the agent's previous node (an
// outage of both streams, a pause) restarts the agent (NodeInput::restart) from its
// ranges, as a first node, instead of extrapolating across the gap.
// Between consecutive nodes the VO features (vo::ComputeVoFeatures) give the relative
// motion; inter-agent ranges and IMU samples go to the node whose interval (previous
// node, node] holds their time (IMU samples before the first node go to it). Inputs of all agents
// are merged in time order.

#include <string>
#include <vector>

#include "rovar/graph/node_input.hpp"
#include "rovar/recording.hpp"
#include "rovar/rf/epochs.hpp"
#include "rovar/rf/multilateration.hpp"
#include "rovar/rf/rf_features.hpp"
#include "rovar/vo/vo_features.hpp"

namespace rovar::sim {
class WallMap;
}

namespace rovar::graph {

struct GraphInputOptions {
  rf::EpochOptions epochs;
  rf::MultilaterationOptions multilateration;  // the per-epoch fix (initial guesses)
  vo::VoFeatureOptions vo;
  // The anchors of each epoch; empty: all heard. With a selection function the readings
  // are annotated first (rf::AnnotateReadings), with wall_map's ray casts when given.
  rf::AnchorSelectionFn select;
  const sim::WallMap* wall_map = nullptr;
  // Fixed-rate nodes while no epoch arrives for longer than 1.5 / fill_rate_hz (and VO
  // covers the time); 0: nodes at epochs only.
  double fill_rate_hz = 5.0;
  // The dead-reckoning horizon, s: fixed-rate nodes stop this long after an agent's last
  // epoch, and a node this long after the agent's previous one restarts it.
  double horizon_s = 30.0;
  // Attach each agent's IMU samples (imu.csv) to its nodes (NodeInput::imu): on where
  // the factors include "imu".
  bool with_imu = false;

  bool IsValid(std::string* error) const;
};

struct GraphInputReport {
  int epochs = 0, fill_nodes = 0;
  int fill_horizon_stops = 0;  // outages whose fixed-rate nodes stopped at horizon_s
  int restarts = 0;            // nodes that restart their agent (NodeInput::restart)
  int ranges_selected = 0, ranges_unselected = 0;
  int vo_intervals = 0, vo_resets = 0;
  int peer_ranges = 0, peer_ranges_unused = 0;  // unused: before an agent's first node
  int imu_samples = 0, imu_samples_unused = 0;  // unused: after an agent's last node
};

// The epochs of the graph's nodes: `epochs` with close_on_repeat, a node a round. Epochs
// that wait for a fix's anchors, as rf's do, merged rounds into fewer nodes (cucudasluv
// NLOS A 2 batch p90 1.288 -> 1.540 m); a node a round that took those epochs' fixes
// gave the motion model's acceleration estimate noisier fixes (NLOS A 1 p90 1.096 ->
// 1.505 m).
rf::EpochOptions NodeEpochs(rf::EpochOptions epochs);

// The node of one epoch (batch and online share it): its readings (motion offsets from
// `propagator`, which receives the fix), the selection, the ranges kept and the fix.
// `anchors` is a recording whose anchors the ranges name. Counts into *report.
NodeInput MakeEpochNode(const Recording& anchors,
                        const rf::RangeEpoch& epoch,
                        const GraphInputOptions& options,
                        const rf::MultilaterationOptions& multilateration,
                        rf::MotionPropagator* propagator,
                        GraphInputReport* report);

// Throws DataError when the recording has no UWB ranges, a range names an unknown
// anchor, or the options are invalid. Agents without VO get nodes without VO.
std::vector<NodeInput> BuildNodeInputs(const Recording& recording,
                                       const GraphInputOptions& options = {},
                                       GraphInputReport* report = nullptr);

}  // namespace rovar::graph
