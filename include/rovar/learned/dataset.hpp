#pragma once
// The learned fusion's inputs, torch-free: per node of the factor graph (a UWB epoch, or
// a fixed-rate node while UWB is silent; graph::BuildNodeInputs, so the network and the
// graph see the same measurements), the RF feature vector F_r and the VO feature vector
// F_v (the paper's Sec. 4.3), and the ground truth as the label. FusionNet reads these;
// the same encoding runs online on graph::OnlineInputs' nodes (FeatureEncoder).
//
// Frame invariance: every position is taken relative to the node's reference, the
// agent's latest multilateration fix (held while epochs fail). The network predicts the
// agent's position as reference + its output, so it never regresses absolute
// coordinates, and it sees nothing that would not carry over to a new environment or
// start pose (no absolute position, no VO-frame heading).
//
//   F_r (RfFeatureSize(K) = 5 + 5 K values):
//     fix_valid, residual_rms_m, fix_age_s (since the reference fix, at most 5),
//     ref_dx, ref_dy (the reference's move since the previous node, m); fix_age_s, ref_dx
//     and ref_dy are the frame's bookkeeping, not RF evidence: FusionNet's LSTM also
//     reads them past the RF mask (kRfFrameBegin, kRfFrameSize), so a masked-out RF
//     still lets the network follow its reference
//     per selected anchor k < K, nearest first (zeros when fewer):
//       present, R_k [m], P_k [dBm / 100; 0 when absent], anchor - reference (x, y) [m]
//   F_v (kVoFeatureSize = 7 values):
//     valid, reset, r [m], cos(direction), sin(direction), dyaw [rad], M / 1000
//
// The black box's raw inputs (FeatureOptions::raw, BlackBoxNet): no multilateration, no
// selection, no reference (it regresses absolute positions, as the paper's BB does):
//   F_r (kRawRfFeatureSize = 3 x kRawAnchorSlots): per anchor of the recording in
//     anchors.csv order: heard, R [m], P [dBm / 100]
//   F_v (kRawVoFeatureSize = 6): valid, reset, dx, dy [m], dyaw [rad], M / 1000
// Labels are the GT (x, y) at the node time, interpolated (world frame, m); nodes
// without GT within max_gt_gap_s, or before the agent's first fix, carry no label.
//
// Reliability targets (Reliability): how good each modality is at a labelled node,
// measured against the GT; the cross-attention masks are trained to predict them
// (TrainOptions::attention_supervision), so that a_rf and a_vo mean what the factor
// weights need them to mean:
//   q_rf = exp(-|fix - GT|^2 / (2 rf_sigma^2)) with the node's fix, 0 without one
//   q_vo = exp(-e^2 / (2 vo_sigma^2)), e = |r - d| / max(d, vo_min_step_m), d = |GT(t1) -
//          GT(t0)| over the node's VO interval (t0, t1]: the step length's relative error;
//          0 when VO is missing, reset or lacks GT at t0

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/node_input.hpp"
#include "rovar/recording.hpp"

namespace rovar::learned {

inline constexpr int kVoFeatureSize = 7;
inline int RfFeatureSize(int anchor_slots) { return 5 + 5 * anchor_slots; }
inline constexpr int kRfFrameBegin = 2;  // F_r[2..4]: fix_age_s, ref_dx, ref_dy
inline constexpr int kRfFrameSize = 3;
inline constexpr int kRawAnchorSlots = 8;
inline constexpr int kRawRfFeatureSize = 3 * kRawAnchorSlots;
inline constexpr int kRawVoFeatureSize = 6;

struct ReliabilityOptions {
  double rf_sigma_m = 0.5;      // a fix this far off has q_rf = 0.61
  double vo_sigma = 0.1;        // a step length this far off (relative) has q_vo = 0.61
  double vo_min_step_m = 0.05;  // steps shorter than this count as this long
  bool IsValid(std::string* error) const;
};

// (q_rf, q_vo) of `node`, or nullopt when `gt` (the agent's, time-ordered) has no sample
// within max_gap_s of the node.
std::optional<Eigen::Vector2d> Reliability(const graph::NodeInput& node,
                                           const std::vector<GtSample>& gt,
                                           double max_gap_s,
                                           const ReliabilityOptions& options = {});

struct FeatureOptions {
  int anchor_slots = 4;  // K: selected anchors per epoch in F_r (the nearest K)
  bool raw = false;      // the black box's raw inputs
  int RfSize() const { return raw ? kRawRfFeatureSize : RfFeatureSize(anchor_slots); }
  int VoSize() const { return raw ? kRawVoFeatureSize : kVoFeatureSize; }
  bool IsValid(std::string* error) const;
};

// One node's encoding.
struct NodeFeatures {
  std::vector<float> rf, vo;
  Eigen::Vector2d reference = Eigen::Vector2d::Zero();  // world frame, m
  bool has_reference = false;                           // false until the agent's first fix
};

// Encodes one agent's nodes in time order (it holds the reference fix between them).
class FeatureEncoder {
 public:
  // `anchors`: the recording's anchor ids in anchors.csv order (the raw slots; more than
  // kRawAnchorSlots is a DataError for raw features).
  explicit FeatureEncoder(const FeatureOptions& options = {},
                          std::vector<std::string> anchors = {});
  NodeFeatures Encode(const graph::NodeInput& node);

 private:
  NodeFeatures EncodeRaw(const graph::NodeInput& node) const;

  FeatureOptions options_;
  std::vector<std::string> anchors_;
  bool has_reference_ = false;
  Eigen::Vector2d reference_ = Eigen::Vector2d::Zero();
  int64_t reference_t_ns_ = 0;
};

// One agent's run through a recording: its nodes in time order with their features.
struct Sequence {
  std::string recording;  // source folder or name (for the split and reports)
  std::string agent;
  std::vector<int64_t> t_ns;
  std::vector<std::vector<float>> rf;      // F_r per node
  std::vector<std::vector<float>> vo;      // F_v per node
  std::vector<Eigen::Vector2d> reference;  // per node (NodeFeatures::reference)
  std::vector<bool> has_reference;
  std::vector<Eigen::Vector2d> label;  // GT (x, y) per node (valid where has_label)
  std::vector<bool> has_label;
  std::vector<float> q_rf, q_vo;        // reliability targets per node (valid where has_label)
  std::vector<graph::NodeInput> nodes;  // the graph's inputs, for the learned factors
  int size() const { return static_cast<int>(t_ns.size()); }
};

struct DatasetOptions {
  FeatureOptions features;
  graph::GraphInputOptions inputs;  // epochs, anchor selection, VO features, fill nodes
  double max_gt_gap_s = 0.1;        // label only within this of a GT sample
  ReliabilityOptions reliability;
  bool IsValid(std::string* error) const;
};

// Every agent of `recording` with graph nodes as one sequence (a recording without
// gt.csv gives unlabelled sequences). `name` tags the sequences (the split groups by it).
std::vector<Sequence> BuildSequences(const Recording& recording,
                                     const std::string& name,
                                     const DatasetOptions& options = {});

// Per-feature mean and std over the labelled nodes of `sequences` (the normalisation
// saved with a model; a constant feature gets std 1), and of label - reference (what the
// network outputs).
struct Normalization {
  std::vector<float> rf_mean, rf_std, vo_mean, vo_std;
  Eigen::Vector2d label_mean = Eigen::Vector2d::Zero();
  Eigen::Vector2d label_std = Eigen::Vector2d::Ones();
};
Normalization ComputeNormalization(const std::vector<Sequence>& sequences);

// The split by trajectory, never by sample (no leakage between the parts): sequences
// are grouped by recording (its agents move at the same time, on the same path), the
// groups shuffled with `seed` and cut 70 / 10 / 20
// (at least one group each for train and validation when there are two or more).
struct Split {
  std::vector<int> train, validation, test;  // indices into the sequences
};
Split SplitByTrajectory(const std::vector<Sequence>& sequences,
                        uint64_t seed,
                        double train_fraction = 0.7,
                        double validation_fraction = 0.1);

}  // namespace rovar::learned
