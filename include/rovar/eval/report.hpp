#pragma once
// Evaluation report: ATE per tracker and agent (plus an "all" row pooling every agent's
// errors) and the pair metrics, rendered as a fixed-width text table and as CSV.
// Output is deterministic: trackers, agents and pairs in sorted id order, numbers in
// fixed notation. Units: metres for ATE and distances, degrees for angles, seconds for
// times in the per-pose CSV.

#include <map>
#include <string>
#include <vector>

#include "rovar/eval/metrics.hpp"
#include "rovar/recording.hpp"
#include "rovar/trajectory.hpp"

namespace rovar::eval {

// Agent name of the pooled row.
inline constexpr const char* kAllAgents = "all";

struct TrackerEvaluation {
  std::string tracker;
  // One entry per agent that has an estimate or GT (sorted ids); an agent without an
  // estimate (or without GT) has n_associated == 0.
  std::vector<AteResult> per_agent;
  AteResult all;                  // agent kAllAgents: errors and times pooled
  std::vector<PairResult> pairs;  // ComputeRelativeErrors of this tracker
};

// Evaluates every tracker (map key: tracker name) against the recording's GT.
std::vector<TrackerEvaluation> EvaluateTrackers(
    const std::map<std::string, Trajectories>& estimates,
    const Recording& recording,
    const AteOptions& options = {});

// Text table, columns tracker, agent, n (associated poses), median, mean, rmse, p90, max
// (metres, 3 decimals; (x, y) unless use_z), and median_3d, p90_3d (x, y, z) when any GT
// has z; padded to fixed column widths; ends with a newline.
std::string FormatAteTable(const std::vector<TrackerEvaluation>& evaluations);

// CSV with header
// tracker,agent,n_estimates,n_associated,median_m,mean_m,rmse_m,p90_m,max_m,n_3d,
// median_3d_m,p90_3d_m (6 decimals; n_3d 0 without GT z), one row per AteTable row.
std::string FormatAteCsv(const std::vector<TrackerEvaluation>& evaluations);

// Text table of the pair metrics: tracker, pair ("a-b"), n, distance median / p90 (m, 3
// decimals), angle median / p90 (deg, 2 decimals).
std::string FormatPairTable(const std::vector<TrackerEvaluation>& evaluations);

// CSV with header tracker,agent_a,agent_b,n_epochs,n_associated,n_too_close,
// dist_median_m,dist_mean_m,dist_p90_m,dist_max_m,angle_median_deg,angle_mean_deg,
// angle_p90_deg,angle_max_deg.
std::string FormatPairCsv(const std::vector<TrackerEvaluation>& evaluations);

// Per-pose errors for CDF plots: header tracker,t,agent,error_m; t in seconds with 9
// decimals (exact from ns), error 6 decimals; per tracker, per agent, in time order.
std::string FormatPoseErrorsCsv(const std::vector<TrackerEvaluation>& evaluations);

// Writes text to path (overwrites). Throws DataError when the file cannot be written.
void WriteTextFile(const std::string& path, const std::string& text);

// Convenience: WriteTextFile(path, FormatPoseErrorsCsv(evaluations)).
void WritePoseErrorsCsv(const std::vector<TrackerEvaluation>& evaluations, const std::string& path);

}  // namespace rovar::eval
