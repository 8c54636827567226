#include "rovar/vo/vo_deltas.hpp"

#include <algorithm>
#include <cmath>

namespace rovar::vo {

double VoDeltaOptions::MaxGapS() const {
  return stream_rate_hz > 0.0 ? std::max(max_gap_s, gap_intervals / stream_rate_hz) : max_gap_s;
}

bool VoDeltaOptions::IsValid(std::string* error) const {
  if (!(max_speed_mps > 0.0) || !(max_yaw_rate_rps > 0.0) || !(max_gap_s > 0.0) ||
      !(gap_intervals > 0.0) || !std::isfinite(max_gap_s) || !std::isfinite(gap_intervals)) {
    if (error) {
      *error =
          "VoDeltaOptions: max_speed_mps, max_yaw_rate_rps, max_gap_s and gap_intervals must be "
          "finite and > 0";
    }
    return false;
  }
  if (!(stream_rate_hz >= 0.0) || !std::isfinite(stream_rate_hz)) {
    if (error) *error = "VoDeltaOptions: stream_rate_hz must be finite and >= 0";
    return false;
  }
  return true;
}

double WrapAngle(double angle_rad) {
  double wrapped = std::remainder(angle_rad, 2.0 * M_PI);  // in [-pi, pi]
  if (wrapped <= -M_PI) wrapped += 2.0 * M_PI;
  return wrapped;
}

std::vector<VoDelta> BodyDeltas(const std::vector<VoSample>& samples,
                                const VoDeltaOptions& options) {
  std::vector<VoDelta> deltas;
  if (samples.size() < 2) return deltas;
  deltas.reserve(samples.size() - 1);
  const double max_gap_s = options.MaxGapS();
  for (size_t i = 1; i < samples.size(); ++i) {
    const VoSample& a = samples[i - 1];
    const VoSample& b = samples[i];
    VoDelta delta;
    delta.t0_ns = a.t_ns;
    delta.t1_ns = b.t_ns;
    delta.keypoints = b.keypoints;
    const double dt_s = NsToSeconds(b.t_ns - a.t_ns);
    const double c = std::cos(a.yaw), s = std::sin(a.yaw);
    const double wx = b.x - a.x, wy = b.y - a.y;
    const double dx = c * wx + s * wy;
    const double dy = -s * wx + c * wy;
    const double dyaw = WrapAngle(b.yaw - a.yaw);
    const bool jump = dt_s <= 0.0 || dt_s > max_gap_s ||
                      std::hypot(dx, dy) > options.max_speed_mps * dt_s ||
                      std::abs(dyaw) > options.max_yaw_rate_rps * dt_s;
    if (jump) {
      delta.reset = true;
    } else {
      delta.dx = dx;
      delta.dy = dy;
      delta.dyaw = dyaw;
    }
    deltas.push_back(delta);
  }
  return deltas;
}

}  // namespace rovar::vo
