#pragma once
// The learned fusion's inputs, torch-free: per node of the factor graph (a UWB epoch, or
// a fixed-rate node while UWB is silent; graph::BuildNodeInputs, so the network and the
// graph see the same measurements), the RF feature vector F_r and the VO feature vector
// F_v (the paper's Sec. 4.3), and the ground truth as the label. FusionNet reads these;
// the same encoding runs online on graph::OnlineInputs' nodes.
//
//   F_r (EncodeRf, RfFeatureSize(K) = 4 + 3 K values):
//     fix_valid, x_u, y_u, residual_rms_m                  the multilateration fix
//     per selected anchor k < K, nearest first:            (zeros when fewer)
//       present, R_k [m], P_k [dBm / 100; 0 when absent]   the range and received power
//   F_v (EncodeVo, kVoFeatureSize = 7 values), frame-invariant (no VO-frame heading or
//   position, which would not carry over to a new start pose):
//     valid, reset, r [m], cos(direction), sin(direction), dyaw [rad], M / 1000
// Coordinates are the recording's anchor (world) frame, metres. Labels are the GT (x, y)
// at the node time, interpolated; nodes without GT within max_gt_gap_s carry no label.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/node_input.hpp"
#include "rovar/recording.hpp"

namespace rovar::learned {

inline constexpr int kVoFeatureSize = 7;
inline int RfFeatureSize(int anchor_slots) { return 4 + 3 * anchor_slots; }

struct FeatureOptions {
  int anchor_slots = 4;  // K: selected anchors per epoch in F_r (the nearest K)
  bool IsValid(std::string* error) const;
};

std::vector<float> EncodeRf(const graph::NodeInput& node, const FeatureOptions& options);
std::vector<float> EncodeVo(const graph::NodeInput& node);

// One agent's run through a recording: its nodes in time order with their features.
struct Sequence {
  std::string recording;  // source folder or name (for the split and reports)
  std::string agent;
  std::vector<int64_t> t_ns;
  std::vector<std::vector<float>> rf;  // F_r per node
  std::vector<std::vector<float>> vo;  // F_v per node
  std::vector<Eigen::Vector2d> label;  // GT (x, y) per node (valid where has_label)
  std::vector<bool> has_label;
  std::vector<graph::NodeInput> nodes;  // the graph's inputs, for the learned factors
  int size() const { return static_cast<int>(t_ns.size()); }
};

struct DatasetOptions {
  FeatureOptions features;
  graph::GraphInputOptions inputs;  // epochs, anchor selection, VO features, fill nodes
  double max_gt_gap_s = 0.1;        // label only within this of a GT sample
  bool IsValid(std::string* error) const;
};

// Every agent of `recording` with graph nodes as one sequence (a recording without
// gt.csv gives unlabelled sequences). `name` tags the sequences (the split groups by it).
std::vector<Sequence> BuildSequences(const Recording& recording,
                                     const std::string& name,
                                     const DatasetOptions& options = {});

// Per-feature mean and std over the labelled nodes of `sequences` (the normalisation
// saved with a model; a constant feature gets std 1), and of the labels.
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
