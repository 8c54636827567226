#pragma once
// The simulator that stands in for the paper's testbeds (DESIGN.md, "Simulator"):
// environment + channel model + VO model + motion -> a Recording with uwb, vo, gt,
// uwb_truth (and inter-agent ranges on request). Deterministic for a given seed.

#include <cstdint>
#include <string>

#include "rovar/recording.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/uwb_model.hpp"
#include "rovar/sim/vo_model.hpp"

namespace rovar::sim {

struct SimOptions {
  std::string conditions = "favorable";  // "favorable" | "practical"
  std::string motion = "walk";           // "walk" | "run"
  int agents = 1;                        // 1..3, same path, alternating directions
  uint64_t seed = 1;
  std::string path;  // path name; empty = the environment's first
  int laps = 1;
  double uwb_rate_hz = 15.0;  // ranging epochs (all anchors in turn)
  double vo_rate_hz = 30.0;
  double gt_rate_hz = 50.0;
  double agent_start_spacing_s = 2.0;  // start-time offset between agents
  bool inter_agent_ranges = false;     // emit inter_agent_uwb.csv

  bool IsValid(std::string* error) const;
};

Recording Simulate(const Environment& environment,
                   const UwbModelParams& uwb_params,
                   const VoModelParams& vo_params,
                   const SimOptions& options);

}  // namespace rovar::sim
