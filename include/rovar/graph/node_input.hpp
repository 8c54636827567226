#pragma once
// What one new node of the factor graph is built from: one agent at one time (a UWB
// epoch, or a fixed-rate node while UWB is silent), with the measurements that arrived
// since the agent's previous node. The factor builders (factor_builder.hpp) turn
// it into factors; the learned fusion fills `weights` and `prior` (the graph sees learned
// outputs only through these plain fields, STYLE.md section 1).
//
// World frame, metres, radians; times int64 ns.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rovar/rf/multilateration.hpp"
#include "rovar/types.hpp"
#include "rovar/vo/vo_features.hpp"

namespace rovar::graph {

// Factor weights of one epoch (the paper's attention masks); 1 = unweighted.
struct EpochWeights {
  double a_rf = 1.0;  // every range factor of the epoch
  double a_vo = 1.0;  // the epoch's VO-motion factor
  // Per anchor, multiplied into a_rf where known.
  std::map<std::string, double> a_rf_anchor;

  double RangeWeight(const std::string& anchor) const {
    const auto it = a_rf_anchor.find(anchor);
    return a_rf * (it == a_rf_anchor.end() ? 1.0 : it->second);
  }
};

// An absolute (x, y) position prior with a full covariance (the LSTM's output).
struct PositionPriorInput {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
};

// A UWB range to another agent's tag, measured at t_ns.
struct PeerRange {
  std::string peer;
  int64_t t_ns = 0;
  double range_m = 0.0;
};

struct NodeInput {
  std::string agent;
  int64_t t_ns = 0;
  // The agent's previous node is more than the dead-reckoning horizon earlier
  // (GraphInputOptions::horizon_s): the smoothers start the agent afresh here, from this
  // node's fix, as at its first node, instead of extrapolating across the gap.
  bool restart = false;
  // The epoch's ranges that passed anchor selection (unselected anchors give no factor),
  // each with its anchor position and the tag's offset between the range time and t_ns
  // (rf::RangeObs::offset_w). Empty for a fixed-rate node.
  std::vector<rf::RangeObs> ranges;
  // The received power of each of `ranges` (same order; dBm, NaN when the reading had
  // none): the paper's P_i, read by the learned fusion, never by a factor.
  std::vector<double> ranges_rx_power_dbm;
  // Ranges heard but not selected (kept for reports; never a factor).
  int ranges_unselected = 0;
  // The epoch's multilateration fix with the selected anchors, when it succeeded: the
  // initial guess of a first node, and the EKF-style fallback when VO is missing.
  std::optional<Eigen::Vector2d> fix_xy;
  std::optional<Eigen::Matrix2d> fix_cov;
  // The fix's height when the multilateration estimated it (anchors at spread heights,
  // no known tag height): the first guess of a node's tag height state.
  std::optional<double> fix_z;
  double fix_residual_rms_m = 0.0;  // the fix's range residual rms (0 without a fix)
  // VO from the agent's previous node to this one (vo::ComputeVoFeatures); unset for the
  // agent's first node or without VO. A reset interval never becomes a factor.
  std::optional<vo::VoFeatures> vo;
  std::vector<PeerRange> peer_ranges;
  // The agent's IMU samples since its previous node, times in (previous node, t_ns] (the
  // first node: up to t_ns), oldest first; empty without an IMU
  // (GraphInputOptions::with_imu).
  std::vector<ImuSample> imu;
  EpochWeights weights;
  std::optional<PositionPriorInput> prior;

  // The interval since the agent's previous node has odometry to integrate: VO features
  // that cover it (valid) without a reset inside.
  bool HasOdometry() const { return vo && vo->valid && !vo->reset; }
};

}  // namespace rovar::graph
