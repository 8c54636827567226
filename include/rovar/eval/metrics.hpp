#pragma once
// Trajectory evaluation: ATE as the TUM benchmark defines it, optional Umeyama
// alignment (evo's -a), and the multi-agent relative metrics of the paper's Sec. 6.4.
//
// Frames and units: estimates and GT are positions in the world frame (metres), times
// int64 ns. Errors are metres (positions, distances) and degrees (relative angles).
// Everything is planar (x, y) unless AteOptions::use_z asks for z and the GT has it.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rovar/recording.hpp"
#include "rovar/trajectory.hpp"

namespace rovar::eval {

enum class Alignment { kNone, kSe2, kSe3 };
// Parses "none" | "se2" | "se3"; throws DataError listing valid values.
Alignment ParseAlignment(const std::string& text);
// The inverse of ParseAlignment: "none" | "se2" | "se3".
std::string AlignmentName(Alignment alignment);

struct AteOptions {
  // kNone for absolute trackers; kSe2 (rotation about z + translation in x, y) or kSe3
  // (rotation + translation in 3-D) for relative ones. Never scales.
  Alignment alignment = Alignment::kNone;
  // GT is interpolated linearly at each estimate time; estimates further than this from
  // the nearest GT sample (or outside the GT span) are not associated.
  double max_gap_s = 0.1;
  bool use_z = false;  // planar by default (the paper's 2-D ATE)
  // Relative metrics only: epochs where the GT distance between the two agents is
  // below this are skipped (the bearing is undefined) and counted.
  double min_pair_distance_m = 0.3;

  // max_gap_s and min_pair_distance_m finite and >= 0.
  bool IsValid(std::string* error) const;
};

struct ErrorStats {
  int count = 0;
  // median and p90 are interpolated percentiles (numpy's default 'linear' method);
  // rmse = sqrt(mean of squares). All zero when count == 0.
  double median = 0.0, mean = 0.0, rmse = 0.0, p90 = 0.0, max = 0.0;
};
ErrorStats ComputeStats(std::vector<double> errors);
// The q-th percentile (q in [0, 100]) of sorted values, numpy's 'linear' method.
// Requires a non-empty ascending vector.
double Percentile(const std::vector<double>& sorted, double q);

struct AteResult {
  std::string agent;
  int n_estimates = 0;         // estimate poses given
  int n_associated = 0;        // poses matched to GT within max_gap_s
  ErrorStats stats;            // metres
  std::vector<double> errors;  // per associated pose, metres
  std::vector<int64_t> times_ns;
  // The 3-D error |p_est - p_gt| (x, y, z) of the associated poses whose GT has z,
  // whatever use_z says (empty when the GT has no z), and its stats.
  std::vector<double> errors_3d;
  ErrorStats stats_3d;
  // The alignment applied to the estimate (p_gt ~ T_gt_est * p_est); identity for
  // Alignment::kNone or when nothing was associated. Rigid: never scales.
  Eigen::Isometry3d T_gt_est = Eigen::Isometry3d::Identity();
};

// GT of one agent from a recording's gt stream, as time-ordered samples (stable order
// for equal times).
std::vector<GtSample> GtOfAgent(const Recording& recording, const std::string& agent);

// GT position interpolated linearly at t_ns. False when t_ns is outside the GT span or
// further than max_gap_s from the nearest GT sample. z is set only when both bracketing
// samples have one. `gt` must be time-ordered (as GtOfAgent returns it).
bool InterpolateGt(const std::vector<GtSample>& gt,
                   int64_t t_ns,
                   double max_gap_s,
                   Eigen::Vector2d* p_xy,
                   std::optional<double>* z);

// The same for an estimated trajectory (all three coordinates interpolated).
bool InterpolateTrajectory(const Trajectory& trajectory,
                           int64_t t_ns,
                           double max_gap_s,
                           Eigen::Vector3d* p_w_b);

// The Umeyama alignment (no scale) of the estimate onto the GT, estimated on the pairs
// associated as ComputeAte does. kSe2 uses (x, y) only and leaves z alone; kSe3 uses
// (x, y, z), with z taken as 0 on both sides unless every associated GT sample has z.
// Identity for kNone or no pairs; a pure translation for a single pair.
Eigen::Isometry3d EstimateAlignment(const Trajectory& estimate,
                                    const std::vector<GtSample>& gt,
                                    const AteOptions& options);

// The estimate with T_gt_est applied to every pose (positions and orientations).
Trajectory ApplyAlignment(const Trajectory& estimate, const Eigen::Isometry3d& T_gt_est);

// ATE of one agent. `gt` is that agent's GT (GtOfAgent). The alignment (if any) is
// estimated on the associated pairs and applied before the errors are computed; the
// error is |p_est - p_gt| in (x, y), or in (x, y, z) when use_z and the GT has z.
AteResult ComputeAte(const Trajectory& estimate,
                     const std::vector<GtSample>& gt,
                     const AteOptions& options = {});

// The per-pose ATE errors of every agent's estimate against its GT in `recording`,
// pooled (agents with an empty estimate contribute nothing).
std::vector<double> PooledAteErrors(const Trajectories& estimates,
                                    const Recording& recording,
                                    const AteOptions& options = {});

// For every pair of agents (i < j, sorted ids, both with a non-empty estimate), at the
// times of agent i's estimates: agent j's estimate and both GTs are interpolated (each
// refused beyond max_gap_s / outside its span). Relative distance error
// |‖p_j - p_i‖_est - ‖p_j - p_i‖_gt| (metres; (x, y), or 3-D when use_z and both GTs
// have z) and relative angle error |wrap(bearing_est - bearing_gt)| in degrees, in
// [0, 180], with bearing = atan2 of the (x, y) of p_j - p_i. Epochs with a GT distance
// below min_pair_distance_m are skipped and counted. With an alignment, each agent's
// estimate is first aligned to its own GT as ComputeAte does.
struct PairResult {
  std::string agent_a, agent_b;
  int n_epochs = 0;      // agent_a's estimate poses
  int n_associated = 0;  // epochs that gave an error
  int n_too_close = 0;   // epochs skipped: GT distance < min_pair_distance_m
  ErrorStats distance_m;
  ErrorStats angle_deg;
  std::vector<double> distance_errors_m, angle_errors_deg;
  std::vector<int64_t> times_ns;
};
std::vector<PairResult> ComputeRelativeErrors(const Trajectories& estimates,
                                              const Recording& recording,
                                              const AteOptions& options = {});

// Consistency of reported (x, y) covariances: per pose with cov_xy and GT within
// max_gap_s, the NEES e^T P^-1 e of the (x, y) error (no alignment). Mean 2 is
// consistent (chi-square with 2 dof); inside_95 is the fraction with NEES <= 5.991 (the
// 95 % ellipse, "2 sigma"). n = 0 when no pose has a covariance.
struct NeesResult {
  int n = 0;
  double mean = 0.0;
  double inside_95 = 0.0;
};
NeesResult PositionNees(const Trajectories& estimates,
                        const Recording& recording,
                        double max_gap_s = 0.1);

}  // namespace rovar::eval
