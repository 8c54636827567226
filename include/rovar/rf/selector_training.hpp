#pragma once
// Training data for the anchor selector (rf/anchor_selector.hpp) from a recording with
// ground truth, and the selection accuracy figures used in reports.
//
// Labelling (the paper's Sec. 4.2.1): for each agent, its UWB ranges are grouped into
// epochs; in each epoch every K-subset of the heard anchors is multilaterated and the
// subset whose fix has the lowest planar error to GT is the label. Positions in the world
// frame, metres; times int64 ns.

#include <cstdint>
#include <string>
#include <vector>

#include "rovar/recording.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/rf/multilateration.hpp"
#include "rovar/rf/rf_features.hpp"

namespace rovar::rf {

struct SelectorLabelOptions {
  int k = 3;  // subset size (the selector's K)
  // Epoch rule: a new epoch starts when the next range of the agent is more than
  // epoch_window_s after the epoch's first range, or repeats an anchor already in it.
  double epoch_window_s = 0.1;
  // Only the nearest max_anchors (by range) of an epoch are enumerated: C(12, 3) = 220.
  int max_anchors = 12;
  // Propagate the motion within an epoch with GT: RangeObs::offset_w = gt(t_range) -
  // gt(t_fix), so the label reflects range quality, not the tag's motion.
  bool use_gt_motion = true;
  // Options for each subset's fix. tag_height_m is overwritten per recording: from
  // meta.tag_height_m when set, else from GT z when the GT has z, else left unset (a 3-D
  // fix where the anchors allow it).
  MultilaterationOptions lateration;
  std::string agent;  // only this agent; empty = every agent
  // Annotate each epoch's readings (rf::AnnotateReadings with `lateration`) so that the
  // selector can take the context features; wall_map (not owned, may be null) adds the
  // ray-cast wall counts.
  bool annotate = true;
  const sim::WallMap* wall_map = nullptr;

  bool IsValid(std::string* error) const;
};

// One labelled sample per usable epoch, in time order per agent (agents in
// Recording::Agents() order). Epochs with fewer than K anchors heard, outside the GT time
// span, or without a successful K-subset fix are skipped. Throws DataError when a range
// names an anchor missing from recording.anchors, or when the options are invalid.
std::vector<SelectorSample> BuildSelectorSamples(const Recording& recording,
                                                 const SelectorLabelOptions& options);

struct SelectionAccuracyReport {
  // Fraction of samples whose selected set equals best_subset exactly.
  double subset_accuracy = 0.0;
  // Over every heard anchor of every sample: fraction where "selected" equals "in
  // best_subset".
  double per_anchor_accuracy = 0.0;
  int samples = 0;
};

// Accuracy of `selector` on labelled samples (samples without readings are skipped).
SelectionAccuracyReport SelectionAccuracy(const AnchorSelector& selector,
                                          const std::vector<SelectorSample>& samples);

}  // namespace rovar::rf
