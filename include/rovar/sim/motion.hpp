#pragma once
// Agent motion along an environment path: a smooth 2-D trajectory (rounded corners,
// speed that varies around the gait's mean, slower in turns) sampled at any time.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "rovar/sim/environment.hpp"

namespace rovar::sim {

struct MotionOptions {
  std::string gait = "walk";     // "walk" (~1.4 m/s) | "run" (~3 m/s)
  bool reverse = false;          // traverse the path in the opposite direction
  double start_offset_s = 0.0;   // the agent starts this long after t = 0
  int laps = 1;                  // closed paths: how many laps; open: out and back = 2
  double corner_radius_m = 0.6;  // corner rounding
};

// True kinematic state at one instant.
struct MotionState {
  int64_t t_ns = 0;
  double x = 0.0, y = 0.0, yaw = 0.0;
  double speed_mps = 0.0;
  double yaw_rate_rps = 0.0;
};

// A dense, time-parameterised trajectory built once, then sampled by interpolation.
class AgentMotion {
 public:
  AgentMotion(const Path& path, const MotionOptions& options, std::mt19937_64& rng);

  int64_t start_ns() const;
  int64_t end_ns() const;
  // State at t (clamped to [start, end]).
  MotionState At(int64_t t_ns) const;
  double LengthM() const;

 private:
  std::vector<MotionState> samples_;  // at a fixed fine step
  int64_t step_ns_ = 0;
  double length_m_ = 0.0;
};

}  // namespace rovar::sim
