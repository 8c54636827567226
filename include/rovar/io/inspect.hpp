#pragma once
// `rovar inspect`: a summary of a recording (agents, durations, stream rates, anchors,
// NLoS share, range-error statistics against ground truth, VO keypoint statistics).
//
// Definitions (times in seconds, lengths in metres):
// - An agent's duration is from the first to the last time of any of its streams; a
//   stream's rate is samples / duration (0 when the duration is 0). UWB epochs are
//   ranges / (distinct anchors this agent ranged).
// - Range error = range - |p_tag - p_anchor|, with p_tag from GT interpolated linearly
//   in x, y (and z when both bracketing GT samples have z) at the range time. Without
//   GT z the tag height is meta.tag_height_m; without either the statistic is skipped
//   with a note. Ranges outside the agent's GT time span are skipped and counted. The
//   GT position is taken as the tag position (the lever arm p_b_tag is not applied:
//   gt.csv has no heading).
// - NLoS shares and the LoS/NLoS error split use uwb_truth rows matched to ranges by
//   (t, agent, anchor).
// - Percentiles interpolate linearly between order statistics (index p * (n - 1)).
// - A VO tracking-loss stretch is a run of consecutive samples of one agent with
//   keypoints < SummaryOptions::loss_keypoints whose first-to-last time span is at
//   least SummaryOptions::loss_min_s.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "rovar/eval/metrics.hpp"
#include "rovar/recording.hpp"

namespace rovar::io {

struct SummaryOptions {
  // VO samples with fewer matched keypoints than this count as tracking lost.
  int loss_keypoints = 100;
  // Minimum span [s] of a low-keypoint run to count as a tracking-loss stretch.
  double loss_min_s = 0.5;

  bool IsValid(std::string* error) const;
};

// Sample statistics are the evaluation's (median, mean, p90, ...; count == 0: no data).
using eval::ComputeStats;
using eval::ErrorStats;

struct StreamStats {
  int samples = 0;
  double rate_hz = 0.0;  // samples / agent duration
};

struct AgentSummary {
  std::string agent;
  int64_t t_first_ns = 0;
  int64_t t_last_ns = 0;
  double duration_s = 0.0;
  StreamStats uwb;
  int uwb_anchors = 0;             // distinct anchors this agent ranged
  double uwb_epoch_rate_hz = 0.0;  // (ranges / uwb_anchors) / duration
  StreamStats vo;
  StreamStats gt;
  StreamStats imu;
  StreamStats inter_agent;                 // ranges this agent initiated
  std::optional<double> median_keypoints;  // when vo exists
  int tracking_loss_stretches = 0;
};

struct AnchorSummary {
  std::string id;
  Eigen::Vector3d p_w_anchor = Eigen::Vector3d::Zero();
  int ranges = 0;
  std::optional<double> nlos_share;  // when uwb_truth matches any of its ranges
  ErrorStats range_error;            // where GT exists
};

struct RecordingSummary {
  std::vector<AgentSummary> agents;
  std::vector<AnchorSummary> anchors;
  int uwb_ranges = 0;

  bool has_truth = false;            // uwb_truth present
  int truth_matched = 0;             // ranges with a matching uwb_truth row
  std::optional<double> nlos_share;  // of the matched ranges

  bool has_range_error = false;  // GT existed and a tag height was known
  int ranges_outside_gt = 0;     // skipped: outside their agent's GT span (or no GT)
  ErrorStats range_error;        // all ranges with GT
  ErrorStats range_error_los;    // with uwb_truth: LoS ranges
  ErrorStats range_error_nlos;   // with uwb_truth: NLoS ranges

  std::optional<double> median_keypoints;  // all VO samples
  std::vector<std::string> notes;          // why something was skipped
};

RecordingSummary Summarize(const Recording& recording, const SummaryOptions& options = {});

// A readable multi-line report, deterministic (fixed precision, no locale).
std::string FormatSummary(const RecordingSummary& summary);

}  // namespace rovar::io
