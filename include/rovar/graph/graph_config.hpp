#pragma once
// The `rovar-graph` tracker's settings (config/tracker.yaml): the smoother, the node
// schedule, and the factor types with their parameters, in build order.
//
//   mode: batch                      # batch | online (rovar track --online / --batch override)
//   window: {lag_s: 2, max_nodes: 31, max_iterations: 10, function_tolerance: 1e-5,
//            carry_trust_region: true, max_solve_time_s: 0, newest_covariance: true,
//            max_output_sigma_m: 5}
//   batch: {max_iterations: 50, covariances: false, threads: 1}
//   nodes: {fill_rate_hz: 5, horizon_s: 30, vo_gap_s: 0.5, vo_gap_intervals: 5,
//           first_position_sigma_m: 5, first_yaw_sigma_rad: 3, no_vo_sigma_mps: 1.5,
//           height_walk_sigma_m: 0.5, height_floor_m: 0}
//   factors:                         # NAME: {param: value} (src/graph/factor_registry.cpp)
//     uwb_range: {sigma_m: 0.1, loss: huber}
//     vo_motion: {}
//
// Strict: an unknown, missing-section or ill-typed key is a DataError naming the file,
// line and key; a factor's unknown parameter names the factor.

#include <string>

#include "rovar/graph/smoother.hpp"

namespace rovar::graph {

struct GraphConfig {
  std::string mode = "batch";  // "batch" | "online"
  SmootherOptions smoother;
  double fill_rate_hz = 5.0;
  double horizon_s = 30.0;  // GraphInputOptions::horizon_s
  // The VO / odometry reset rule (vo::VoDeltaOptions max_gap_s, gap_intervals): a step
  // longer than vo_gap_s or vo_gap_intervals of the stream's own intervals is a gap.
  double vo_gap_s = 0.5;
  double vo_gap_intervals = 5.0;
  FactorConfig factors = FactorConfig::Default();

  bool IsValid(std::string* error) const;
};

GraphConfig LoadGraphConfig(const std::string& path);

}  // namespace rovar::graph
