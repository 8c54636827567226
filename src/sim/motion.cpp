// Agent motion along a path.
//
// Geometry: the waypoint polyline (closed paths join the last waypoint to the first; a
// reversed path runs through the waypoints backwards, a closed one from the same first
// waypoint) with each corner replaced by a circular arc tangent to both segments. The arc
// radius is corner_radius_m unless its tangent length r tan(|turn| / 2) would exceed half
// the shorter adjacent segment, in which case the radius shrinks to fit. The geometry is
// sampled every kDs metres (position, heading, signed curvature).
//
// Speed: the gait's mean (walk 1.4 m/s, run 3.0 m/s) times 1 + 0.1 n(s), where n is a
// smooth seeded random function of the distance travelled in [-1, 1] (knots every few
// metres, smoothstep in between); capped in turns by the lateral acceleration limit
// (v^2 |kappa| <= a_lat) and the yaw-rate limit (v |kappa| <= w_max); then a forward and a
// backward pass limit the longitudinal acceleration so that the agent starts from and
// stops at rest. Time follows from dt = 2 ds / (v_i + v_i+1).
//
// Laps: a closed path is looped `laps` times without stopping. An open path is walked
// `laps` times back and forth: at each end the agent stops, turns on the spot by pi (yaw
// rate a raised cosine peaking at w_max, direction drawn from the rng) and walks back.
//
// The result is resampled every kStepNs (100 Hz); At() interpolates linearly (yaw along
// the shorter arc). yaw is the direction of travel, yaw_rate = kappa v on the path and the
// turn profile on the spot. LengthM() is the total distance travelled, all laps.

#include "rovar/sim/motion.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>

namespace rovar::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDs = 0.02;              // geometry sampling, metres
constexpr int64_t kStepNs = 10'000'000;   // 100 Hz output
constexpr double kSpeedVariation = 0.10;  // +-10 % around the gait's mean

struct Gait {
  double mean_mps;
  double a_lat_mps2;   // lateral acceleration limit in turns
  double a_long_mps2;  // longitudinal acceleration / deceleration limit
  double w_max_rps;    // yaw-rate limit (turns and turning on the spot)
  double knot_m;       // spacing of the random speed knots
};

Gait GaitFor(const std::string& gait) {
  if (gait == "walk") return {1.4, 1.5, 0.8, 2.5, 4.0};
  CHECK(gait == "run") << "gait must be walk or run, got '" << gait << "'";
  return {3.0, 3.0, 2.0, 3.5, 8.0};
}

double WrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;  // (-pi, pi]
}

double Cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

// One geometric sample of the rounded path.
struct GeoSample {
  Eigen::Vector2d p;
  double heading;    // unwrapped
  double curvature;  // signed, 1/m (left turns positive)
};

// A line or an arc: position and heading at its start, length, curvature (0 = line).
struct Piece {
  Eigen::Vector2d p0;
  double heading0;
  double length;
  double curvature;

  GeoSample At(double s) const {
    const double h = heading0 + curvature * s;
    Eigen::Vector2d p;
    if (std::abs(curvature) < 1e-12) {
      p = p0 + s * Eigen::Vector2d(std::cos(heading0), std::sin(heading0));
    } else {
      p = p0 + Eigen::Vector2d(std::sin(h) - std::sin(heading0), std::cos(heading0) - std::cos(h)) /
                   curvature;
    }
    return {p, h, curvature};
  }
};

// Rounded geometry of the polyline, as pieces in travel order.
std::vector<Piece> BuildPieces(std::vector<Eigen::Vector2d> w, bool closed, double radius) {
  const size_t n = w.size();
  CHECK_GE(n, 2u);
  const size_t n_seg = closed ? n : n - 1;
  auto seg_dir = [&](size_t i) { return (w[(i + 1) % n] - w[i]).normalized(); };
  auto seg_len = [&](size_t i) { return (w[(i + 1) % n] - w[i]).norm(); };
  // Corner at waypoint i (between segment i-1 and i): tangent length and signed turn.
  std::vector<double> tangent(n, 0.0), turn(n, 0.0), corner_r(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    if (!closed && (i == 0 || i == n - 1)) continue;
    const size_t prev = (i + n - 1) % n;
    const Eigen::Vector2d u_in = seg_dir(prev), u_out = seg_dir(i);
    const double phi = std::atan2(Cross(u_in, u_out), u_in.dot(u_out));
    if (std::abs(phi) < 1e-6) continue;
    const double half_tan = std::tan(0.5 * std::abs(phi));
    const double d_max = 0.5 * std::min(seg_len(prev), seg_len(i));
    const double d = std::min(radius * half_tan, d_max);
    tangent[i] = d;
    turn[i] = phi;
    corner_r[i] = d / half_tan;
  }
  std::vector<Piece> pieces;
  for (size_t i = 0; i < n_seg; ++i) {
    const size_t j = (i + 1) % n;
    const Eigen::Vector2d u = seg_dir(i);
    const double heading = std::atan2(u.y(), u.x());
    const double len = seg_len(i) - tangent[i] - tangent[j];
    if (len > 1e-9) pieces.push_back({w[i] + tangent[i] * u, heading, len, 0.0});
    if (tangent[j] > 0.0) {
      const double kappa = (turn[j] > 0 ? 1.0 : -1.0) / corner_r[j];
      pieces.push_back({w[j] - tangent[j] * u, heading, std::abs(turn[j]) * corner_r[j], kappa});
    }
  }
  // Make headings continuous (unwrapped) along the pieces.
  for (size_t k = 1; k < pieces.size(); ++k) {
    const Piece& prev = pieces[k - 1];
    const double end_heading = prev.heading0 + prev.curvature * prev.length;
    pieces[k].heading0 = end_heading + WrapAngle(pieces[k].heading0 - end_heading);
  }
  return pieces;
}

std::vector<GeoSample> SampleGeometry(const std::vector<Piece>& pieces) {
  std::vector<GeoSample> out;
  for (const Piece& piece : pieces) {
    const int steps = std::max(1, static_cast<int>(std::ceil(piece.length / kDs)));
    const int first = out.empty() ? 0 : 1;  // the previous piece's end is this one's start
    for (int k = first; k <= steps; ++k) {
      out.push_back(piece.At(piece.length * k / steps));
    }
  }
  return out;
}

// Timed state along the motion before resampling.
struct Timed {
  double t;
  Eigen::Vector2d p;
  double yaw;  // unwrapped
  double v;
  double yaw_rate;
};

// Appends one traversal along `geo` (which starts where the agent stands), with the
// speed profile described at the top, to `out`; s0 is the distance travelled so far.
void AppendTraversal(const std::vector<GeoSample>& geo,
                     const Gait& gait,
                     const std::vector<double>& knots,
                     double s0,
                     std::vector<Timed>* out) {
  const size_t n = geo.size();
  std::vector<double> s(n, 0.0), v(n, 0.0);
  for (size_t i = 1; i < n; ++i) s[i] = s[i - 1] + (geo[i].p - geo[i - 1].p).norm();
  for (size_t i = 0; i < n; ++i) {
    // Smooth random speed factor from the knots.
    const double u = (s0 + s[i]) / gait.knot_m;
    const size_t k = std::min(static_cast<size_t>(u), knots.size() - 2);
    const double f = std::clamp(u - static_cast<double>(k), 0.0, 1.0);
    const double smooth = f * f * (3.0 - 2.0 * f);
    const double noise = knots[k] + (knots[k + 1] - knots[k]) * smooth;
    double limit = gait.mean_mps * (1.0 + kSpeedVariation * noise);
    const double kappa = std::abs(geo[i].curvature);
    if (kappa > 1e-9) {
      limit = std::min({limit, std::sqrt(gait.a_lat_mps2 / kappa), gait.w_max_rps / kappa});
    }
    v[i] = limit;
  }
  v.front() = 0.0;
  v.back() = 0.0;
  for (size_t i = 1; i < n; ++i) {
    v[i] =
        std::min(v[i], std::sqrt(v[i - 1] * v[i - 1] + 2.0 * gait.a_long_mps2 * (s[i] - s[i - 1])));
  }
  for (size_t i = n - 1; i-- > 0;) {
    v[i] =
        std::min(v[i], std::sqrt(v[i + 1] * v[i + 1] + 2.0 * gait.a_long_mps2 * (s[i + 1] - s[i])));
  }
  double t = out->empty() ? 0.0 : out->back().t;
  const double yaw_offset = out->empty() ? 0.0
                                         : out->back().yaw +
                                               WrapAngle(geo.front().heading - out->back().yaw) -
                                               geo.front().heading;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const double ds = s[i] - s[i - 1];
      const double v_sum = v[i] + v[i - 1];
      if (ds <= 0.0) continue;
      t += v_sum > 1e-9 ? 2.0 * ds / v_sum : 0.0;
    } else if (!out->empty()) {
      continue;  // same instant and place as the previous state
    }
    out->push_back({t, geo[i].p, geo[i].heading + yaw_offset, v[i], geo[i].curvature * v[i]});
  }
}

// Turns on the spot by +-pi (raised-cosine yaw rate peaking at w_max).
void AppendTurnaround(const Gait& gait, double sign, std::vector<Timed>* out) {
  CHECK(!out->empty());
  const Timed start = out->back();
  const double duration = 2.0 * kPi / gait.w_max_rps;
  const int steps = 100;
  for (int k = 1; k <= steps; ++k) {
    const double tau = duration * k / steps;
    const double phase = 2.0 * kPi * tau / duration;
    const double yaw =
        start.yaw + sign * 0.5 * gait.w_max_rps * (tau - std::sin(phase) * duration / (2.0 * kPi));
    const double rate = sign * 0.5 * gait.w_max_rps * (1.0 - std::cos(phase));
    out->push_back({start.t + tau, start.p, yaw, 0.0, rate});
  }
}

}  // namespace

AgentMotion::AgentMotion(const Path& path, const MotionOptions& options, std::mt19937_64& rng) {
  CHECK_GE(path.waypoints.size(), 2u) << "path " << path.name;
  CHECK_GE(options.laps, 1);
  CHECK_GT(options.corner_radius_m, 0.0);
  CHECK_GE(options.start_offset_s, 0.0);
  const Gait gait = GaitFor(options.gait);

  std::vector<Eigen::Vector2d> w = path.waypoints;
  if (options.reverse) {
    if (path.closed) {
      std::reverse(w.begin() + 1, w.end());
    } else {
      std::reverse(w.begin(), w.end());
    }
  }
  const std::vector<GeoSample> once =
      SampleGeometry(BuildPieces(w, path.closed, options.corner_radius_m));
  CHECK_GE(once.size(), 2u);
  double length_once = 0.0;
  for (size_t i = 1; i < once.size(); ++i) length_once += (once[i].p - once[i - 1].p).norm();

  // Random speed knots over the whole distance travelled.
  const double total_length = length_once * options.laps;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> knots(static_cast<size_t>(total_length / gait.knot_m) + 3);
  for (double& k : knots) k = unit(rng);

  std::vector<Timed> timed;
  if (path.closed) {
    // laps loops as one traversal: the geometry repeated, headings kept continuous.
    std::vector<GeoSample> loops = once;
    for (int lap = 1; lap < options.laps; ++lap) {
      const double turn = loops.back().heading - once.front().heading;
      const double lap_offset = 2.0 * kPi * std::round(turn / (2.0 * kPi));
      for (size_t i = 1; i < once.size(); ++i) {
        GeoSample g = once[i];
        g.heading += lap_offset;
        loops.push_back(g);
      }
    }
    AppendTraversal(loops, gait, knots, 0.0, &timed);
  } else {
    std::vector<GeoSample> back(once.rbegin(), once.rend());
    for (GeoSample& g : back) {
      g.heading += kPi;
      g.curvature = -g.curvature;
    }
    std::bernoulli_distribution left(0.5);
    for (int lap = 0; lap < options.laps; ++lap) {
      if (lap > 0) AppendTurnaround(gait, left(rng) ? 1.0 : -1.0, &timed);
      AppendTraversal(lap % 2 == 0 ? once : back, gait, knots, length_once * lap, &timed);
    }
  }
  length_m_ = total_length;

  // Resample at kStepNs.
  step_ns_ = kStepNs;
  const int64_t start_ns = SecondsToNs(options.start_offset_s);
  const double duration_s = timed.back().t;
  const int64_t n_steps = static_cast<int64_t>(std::floor(duration_s * 1e9 / kStepNs));
  samples_.reserve(static_cast<size_t>(n_steps + 1));
  size_t j = 0;
  for (int64_t k = 0; k <= n_steps; ++k) {
    const double t = static_cast<double>(k * kStepNs) * 1e-9;
    while (j + 2 < timed.size() && timed[j + 1].t <= t) ++j;
    const Timed& a = timed[j];
    const Timed& b = timed[j + 1];
    const double f = b.t > a.t ? std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0) : 1.0;
    MotionState state;
    state.t_ns = start_ns + k * kStepNs;
    const Eigen::Vector2d p = a.p + f * (b.p - a.p);
    state.x = p.x();
    state.y = p.y();
    state.yaw = WrapAngle(a.yaw + f * (b.yaw - a.yaw));
    state.speed_mps = a.v + f * (b.v - a.v);
    state.yaw_rate_rps = a.yaw_rate + f * (b.yaw_rate - a.yaw_rate);
    samples_.push_back(state);
  }
}

int64_t AgentMotion::start_ns() const { return samples_.front().t_ns; }

int64_t AgentMotion::end_ns() const { return samples_.back().t_ns; }

double AgentMotion::LengthM() const { return length_m_; }

MotionState AgentMotion::At(int64_t t_ns) const {
  t_ns = std::clamp(t_ns, start_ns(), end_ns());
  const int64_t offset = t_ns - start_ns();
  const size_t i = static_cast<size_t>(offset / step_ns_);
  if (i + 1 >= samples_.size()) return samples_.back();
  const MotionState& a = samples_[i];
  const MotionState& b = samples_[i + 1];
  const double f = static_cast<double>(offset - static_cast<int64_t>(i) * step_ns_) /
                   static_cast<double>(step_ns_);
  MotionState out;
  out.t_ns = t_ns;
  out.x = a.x + f * (b.x - a.x);
  out.y = a.y + f * (b.y - a.y);
  out.yaw = WrapAngle(a.yaw + f * WrapAngle(b.yaw - a.yaw));
  out.speed_mps = a.speed_mps + f * (b.speed_mps - a.speed_mps);
  out.yaw_rate_rps = a.yaw_rate_rps + f * (b.yaw_rate_rps - a.yaw_rate_rps);
  return out;
}

}  // namespace rovar::sim
