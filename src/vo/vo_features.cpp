#include "rovar/vo/vo_features.hpp"

// Per interval (t0, t1]: the samples i0 = the last at or before t0 and i1 = the first at
// or after t1 bracket it (extended by max_extrapolation_s at the stream's ends). The
// interval is a reset when any step from i0 to i1 is a BodyDeltas reset (jump or gap) or
// any sample from i0 to i1 has M under loss_keypoints. Otherwise the VO pose is
// interpolated at t0 and t1 (linear in x, y; yaw along the shorter arc) and the motion
// between them expressed in the body frame at t0. M statistics are taken over the visual
// samples of i0..i1 (kNotVisual when none is: odometry is never lost).

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "rovar/error.hpp"

namespace rovar::vo {
namespace {

struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
  std::optional<double> z;  // where the odometry gives a height
};

Pose2 PoseOf(const VoSample& s) { return {s.x, s.y, s.yaw, s.z}; }

// The stream's pose at t between samples a (t_a <= t) and b (t <= t_b).
Pose2 Interpolate(const VoSample& a, const VoSample& b, int64_t t_ns) {
  if (a.t_ns == b.t_ns) return PoseOf(a);
  const double w = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const double wc = std::clamp(w, 0.0, 1.0);
  Pose2 p{a.x + wc * (b.x - a.x), a.y + wc * (b.y - a.y),
          WrapAngle(a.yaw + wc * WrapAngle(b.yaw - a.yaw)), std::nullopt};
  if (a.z && b.z) p.z = *a.z + wc * (*b.z - *a.z);
  return p;
}

}  // namespace

bool VoFeatureOptions::IsValid(std::string* error) const {
  std::string why;
  if (!deltas.IsValid(&why)) {
  } else if (loss_keypoints < 0) {
    why = "VoFeatureOptions: loss_keypoints must be >= 0";
  } else if (!std::isfinite(max_extrapolation_s) || max_extrapolation_s < 0.0) {
    why = "VoFeatureOptions: max_extrapolation_s must be >= 0";
  }
  if (error) *error = why;
  return why.empty();
}

std::vector<VoSample> VoOfAgent(const std::vector<VoSample>& vo, const std::string& agent) {
  std::vector<VoSample> out;
  for (const VoSample& s : vo) {
    if (s.agent == agent) out.push_back(s);
  }
  return out;
}

int64_t VoResumeTime(const std::vector<VoSample>& stream, int64_t t_ns, int64_t max_gap_ns) {
  const auto after = std::lower_bound(stream.begin(), stream.end(), t_ns,
                                      [](const VoSample& s, int64_t t) { return s.t_ns < t; });
  if (after == stream.end()) return std::numeric_limits<int64_t>::max();
  if (after->t_ns == t_ns) return t_ns;
  if (after == stream.begin()) return after->t_ns;
  return after->t_ns - std::prev(after)->t_ns <= max_gap_ns ? t_ns : after->t_ns;
}

VoFeatureOptions AtStreamRate(VoFeatureOptions options,
                              double declared_hz,
                              const std::vector<VoSample>& stream) {
  if (options.deltas.stream_rate_hz != 0.0) return options;
  if (declared_hz > 0.0 || stream.size() < 2) {
    options.deltas.stream_rate_hz = std::max(declared_hz, 0.0);
    return options;
  }
  std::vector<int64_t> steps;
  for (size_t i = 1; i < stream.size(); ++i) steps.push_back(stream[i].t_ns - stream[i - 1].t_ns);
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const int64_t median = steps[steps.size() / 2];
  options.deltas.stream_rate_hz = median > 0 ? 1.0 / NsToSeconds(median) : 0.0;
  return options;
}

std::vector<VoFeatures> ComputeVoFeatures(const std::vector<VoSample>& stream,
                                          const std::vector<int64_t>& times,
                                          const VoFeatureOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  for (size_t i = 1; i < times.size(); ++i) {
    if (times[i] <= times[i - 1]) {
      std::ostringstream why;
      why << "ComputeVoFeatures: times must increase; time " << i << " (" << NsToSeconds(times[i])
          << " s) is not after " << NsToSeconds(times[i - 1]) << " s";
      throw DataError(why.str());
    }
  }
  for (size_t i = 1; i < stream.size(); ++i) {
    if (stream[i].t_ns <= stream[i - 1].t_ns) {
      std::ostringstream why;
      why << "ComputeVoFeatures: the VO stream of agent '" << stream[i].agent
          << "' is not in increasing time at sample " << i << " (" << NsToSeconds(stream[i].t_ns)
          << " s)";
      throw DataError(why.str());
    }
  }
  std::vector<VoFeatures> out;
  if (times.size() < 2) return out;
  out.reserve(times.size() - 1);
  const std::vector<VoDelta> steps = BodyDeltas(stream, options.deltas);  // steps[i]: i -> i+1
  const int64_t slack_ns = SecondsToNs(options.max_extrapolation_s);
  auto last_at_or_before = [&stream](int64_t t) {
    auto it = std::upper_bound(stream.begin(), stream.end(), t,
                               [](int64_t v, const VoSample& s) { return v < s.t_ns; });
    return static_cast<long>(it - stream.begin()) - 1;  // -1: none
  };
  for (size_t k = 1; k < times.size(); ++k) {
    VoFeatures f;
    f.t0_ns = times[k - 1];
    f.t1_ns = times[k];
    out.push_back(f);
    if (stream.empty()) continue;
    if (f.t0_ns < stream.front().t_ns - slack_ns || f.t1_ns > stream.back().t_ns + slack_ns) {
      continue;
    }
    const long n = static_cast<long>(stream.size());
    const long i0 = std::max(0L, last_at_or_before(f.t0_ns));
    long i1 = last_at_or_before(f.t1_ns);
    if (i1 < 0) i1 = 0;
    if (stream[i1].t_ns < f.t1_ns && i1 + 1 < n) ++i1;
    VoFeatures& g = out.back();
    g.valid = true;
    int min_m = std::numeric_limits<int>::max();
    double sum_m = 0.0;
    int visual = 0;
    bool reset = false;
    for (long i = i0; i <= i1; ++i) {
      if (stream[i].visual()) {
        min_m = std::min(min_m, stream[i].keypoints);
        sum_m += stream[i].keypoints;
        ++visual;
        if (stream[i].keypoints < options.loss_keypoints) reset = true;
      }
      if (i < i1 && steps[i].reset) reset = true;
      if (stream[i].t_ns > f.t0_ns && stream[i].t_ns <= f.t1_ns) ++g.samples;
    }
    g.keypoints_min = visual > 0 ? min_m : VoSample::kNotVisual;
    g.keypoints_mean = visual > 0 ? sum_m / visual : VoSample::kNotVisual;
    const VoSample& b1 = stream[i1];
    const VoSample& a1 = stream[std::max(0L, i1 - 1)];
    const Pose2 p1 =
        b1.t_ns >= f.t1_ns ? Interpolate(a1, b1, f.t1_ns) : PoseOf(b1);  // extrapolated end
    g.theta_rad = p1.yaw;
    g.reset = reset;
    if (reset) continue;
    const VoSample& a0 = stream[i0];
    const VoSample& b0 = stream[std::min(n - 1, i0 + 1)];
    const Pose2 p0 =
        a0.t_ns <= f.t0_ns ? Interpolate(a0, b0, f.t0_ns) : PoseOf(a0);  // extrapolated start
    const double c = std::cos(p0.yaw), s = std::sin(p0.yaw);
    const double wx = p1.x - p0.x, wy = p1.y - p0.y;
    g.dx = c * wx + s * wy;
    g.dy = -s * wx + c * wy;
    g.dyaw = WrapAngle(p1.yaw - p0.yaw);
    if (p0.z && p1.z) g.dz = *p1.z - *p0.z;
    g.r_m = std::hypot(g.dx, g.dy);
    g.direction_rad = g.r_m > 0.0 ? std::atan2(g.dy, g.dx) : 0.0;
  }
  return out;
}

}  // namespace rovar::vo
