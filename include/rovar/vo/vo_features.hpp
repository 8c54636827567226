#pragma once
// The VO features of one agent between consecutive fusion times (e.g. its UWB epochs):
// the paper's Sec. 4.2.2 relative translation r, heading theta and matched-keypoint count
// M, plus the body-frame delta a relative-motion factor takes, and a reset flag so that
// no relative-motion factor is ever built across a VO re-initialisation or a stretch of
// lost tracking. ComputeVoFeatures is the one function every consumer uses (the vo
// baseline, the factor graph, the learned fusion), so the features are the same
// everywhere.
//
// Frames: the VO frame is the VO's own (unknown origin and yaw); body frame x forward,
// y left (rovar/vo/camera.hpp). Metres, radians in (-pi, pi], times int64 ns.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rovar/types.hpp"
#include "rovar/vo/vo_deltas.hpp"

namespace rovar::vo {

struct VoFeatureOptions {
  // A step between consecutive VO samples is a re-initialisation when it jumps (implied
  // speed or turn rate) or spans a gap, as BodyDeltas decides.
  VoDeltaOptions deltas;
  // A sample with fewer matched keypoints is "tracking lost": its pose is held, not
  // measured, so an interval touching it carries no relative motion either (reset).
  int loss_keypoints = 100;
  // The VO pose at a fusion time is interpolated between the samples around it; a time
  // outside the VO stream by up to this much takes the end sample, beyond it the
  // interval is not covered (valid = false).
  double max_extrapolation_s = 0.05;

  bool IsValid(std::string* error) const;
};

struct VoFeatures {
  int64_t t0_ns = 0, t1_ns = 0;  // the interval (t0, t1]
  // The VO stream covers [t0, t1]. When false every other field is zero.
  bool valid = false;
  // A re-initialisation, a gap or lost tracking within [t0, t1]: the relative motion is
  // unknown (dx = dy = dyaw = r = 0); never build a relative-motion factor on it.
  bool reset = false;
  // Body-frame motion from t0 to t1, in the body frame at t0.
  double dx = 0.0, dy = 0.0, dyaw = 0.0;
  // The height change from t0 to t1, where the odometry gives heights (VoSample::z).
  std::optional<double> dz;
  double r_m = 0.0;            // |(dx, dy)|: the paper's relative translation r
  double direction_rad = 0.0;  // atan2(dy, dx): direction of travel in the body frame
  double theta_rad = 0.0;      // the VO heading at t1, in the VO frame (the paper's theta)
  // M over the VO samples in [t0, t1] (and the two around); VoSample::kNotVisual when
  // none of them is visual (odometry).
  int keypoints_min = 0;
  double keypoints_mean = 0.0;
  int samples = 0;  // VO samples in (t0, t1]
};

// `options` with the stream's rate for the gap rule (VoDeltaOptions::stream_rate_hz)
// when it leaves it unset: the declared rate (meta.yaml rates.vo_hz) when > 0, else the
// median sample rate of `stream` (one agent's samples in time order; none: unknown).
VoFeatureOptions AtStreamRate(VoFeatureOptions options,
                              double declared_hz,
                              const std::vector<VoSample>& stream = {});

// The features of the intervals between consecutive `times` (strictly increasing; N times
// give N - 1 intervals) over one agent's VO stream in time order (as the reader returns
// it). Throws DataError when the options are invalid, `times` are not increasing, or the
// stream is not in strictly increasing time.
std::vector<VoFeatures> ComputeVoFeatures(const std::vector<VoSample>& stream,
                                          const std::vector<int64_t>& times,
                                          const VoFeatureOptions& options = {});

// Where one agent's VO stream (time order) runs at t_ns: t_ns itself when a sample is at
// it or the step around it spans at most max_gap_ns; else the time of the first sample
// after t_ns (t_ns is before the stream or in a gap), INT64_MAX after the stream.
int64_t VoResumeTime(const std::vector<VoSample>& stream, int64_t t_ns, int64_t max_gap_ns);

// One agent's VO samples from a recording's vo stream, in time order.
std::vector<VoSample> VoOfAgent(const std::vector<VoSample>& vo, const std::string& agent);

}  // namespace rovar::vo
