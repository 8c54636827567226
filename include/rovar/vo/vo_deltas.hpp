#pragma once
// Body-frame motion between consecutive VO poses, with VO re-initialisations detected,
// so that no relative motion is ever taken across a reset (the VO's new map has a new,
// unrelated origin). The VO module issue extends this into the full VO features.

#include <string>
#include <vector>

#include "rovar/types.hpp"

namespace rovar::vo {

struct VoDeltaOptions {
  // A step whose implied speed or turn rate exceeds these is a re-initialisation (a jump
  // to a new VO origin), not motion: people do not move at 8 m/s or turn at 2 turns/s.
  double max_speed_mps = 8.0;
  double max_yaw_rate_rps = 12.0;
  // A step longer than the gap (a gap in the stream) is also a reset: max_gap_s, or
  // gap_intervals sample intervals of the stream's own rate when that is longer, so that
  // odometry at 1 Hz is integrated as given while a 30 Hz VO keeps its 0.5 s.
  double max_gap_s = 0.5;
  double gap_intervals = 5.0;
  double stream_rate_hz = 0.0;  // the stream's sample rate (meta.yaml vo_rate_hz); 0: unknown

  double MaxGapS() const;  // max(max_gap_s, gap_intervals / stream_rate_hz)
  bool IsValid(std::string* error) const;
};

// Motion from sample i-1 to sample i, expressed in the body frame of sample i-1.
struct VoDelta {
  int64_t t0_ns = 0, t1_ns = 0;
  double dx = 0.0, dy = 0.0, dyaw = 0.0;  // metres, metres, radians in (-pi, pi]
  int keypoints = 0;                      // M at sample i
  bool reset = false;                     // a re-initialisation: dx, dy, dyaw are zero
};

// `samples` must be one agent's stream in time order (as the reader returns it).
std::vector<VoDelta> BodyDeltas(const std::vector<VoSample>& samples,
                                const VoDeltaOptions& options = {});

// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

}  // namespace rovar::vo
