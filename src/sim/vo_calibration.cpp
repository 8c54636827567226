#include "rovar/sim/vo_calibration.hpp"

// Least squares in Ceres over q = (log max_keypoints, gamma, tf, w0, v0) of
//   r_i = log M_i - log curve(q; l_i, tex_i, w_i, v_i)
// with tf in [0, 1], gamma in [0.05, 5], w0 in [0.2, 50] rad/s, v0 in [0.2, 50] m/s
// (bounds keep the curve physical; an unexcited term drifts to a bound, so the options
// fix it instead). Lighting is clamped to [0.01, 1] for the log. Noise split: with r the
// residuals in frame order per sequence, the per-frame part is std(r_t - r_{t-1}) / sqrt 2
// (white noise doubles in a difference, a slow term cancels) and the scene part takes the
// rest of the variance.

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "rovar/error.hpp"

namespace rovar::sim {
namespace {

constexpr int kMinObservations = 20;

struct LogKeypointResidual {
  KeypointObservation o;
  template <typename T>
  bool operator()(const T* const q, T* residual) const {
    using std::log;
    const double l = std::clamp(o.lighting, 0.01, 1.0);
    const double tex = std::clamp(o.texture, 0.0, 1.0);
    const T w = T(std::abs(o.yaw_rate_rps)) / q[3];
    const T v = T(std::abs(o.speed_mps)) / q[4];
    const T log_curve = q[0] + q[1] * std::log(l) + log(q[2] + (T(1.0) - q[2]) * T(tex)) -
                        log(T(1.0) + w * w) - log(T(1.0) + v * v);
    residual[0] = T(std::log(static_cast<double>(o.keypoints))) - log_curve;
    return true;
  }
};

}  // namespace

bool KeypointFitOptions::IsValid(std::string* error) const {
  if (min_keypoints < 1) {
    if (error) *error = "KeypointFitOptions: min_keypoints must be >= 1";
    return false;
  }
  return true;
}

double CurveKeypoints(const VoModelParams& p, const KeypointObservation& o) {
  const double l = std::clamp(o.lighting, 0.0, 1.0);
  const double tex = std::clamp(o.texture, 0.0, 1.0);
  const double w = std::abs(o.yaw_rate_rps) / p.turn_rate_scale;
  const double v = std::abs(o.speed_mps) / p.blur_speed_scale;
  return p.max_keypoints * std::pow(l, p.lighting_gamma) *
         (p.texture_floor + (1.0 - p.texture_floor) * tex) / (1.0 + w * w) / (1.0 + v * v);
}

VoModelParams FitKeypointModel(const std::vector<KeypointObservation>& observations,
                               const VoModelParams& base,
                               const KeypointFitOptions& options,
                               KeypointFitReport* report) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  if (!base.IsValid(&error)) throw DataError("FitKeypointModel: base model: " + error);
  std::vector<KeypointObservation> used;
  for (const KeypointObservation& o : observations) {
    if (o.keypoints >= options.min_keypoints && std::isfinite(o.lighting) &&
        std::isfinite(o.texture) && std::isfinite(o.yaw_rate_rps) && std::isfinite(o.speed_mps)) {
      used.push_back(o);
    }
  }
  if (static_cast<int>(used.size()) < kMinObservations) {
    throw DataError("FitKeypointModel: " + std::to_string(used.size()) +
                    " observations with M >= " + std::to_string(options.min_keypoints) + ", need " +
                    std::to_string(kMinObservations));
  }
  auto spread = [&used](double KeypointObservation::*field) {
    const auto [lo, hi] =
        std::minmax_element(used.begin(), used.end(),
                            [field](const KeypointObservation& a, const KeypointObservation& b) {
                              return a.*field < b.*field;
                            });
    return (*hi).*field - (*lo).*field;
  };
  if (spread(&KeypointObservation::lighting) < 0.1) {
    throw DataError("FitKeypointModel: the lighting hardly varies (< 0.1): gamma is unobservable");
  }
  if (options.fit_texture && spread(&KeypointObservation::texture) < 0.1) {
    throw DataError(
        "FitKeypointModel: the texture hardly varies (< 0.1): texture_floor is unobservable");
  }

  double q[5] = {std::log(base.max_keypoints), base.lighting_gamma, base.texture_floor,
                 base.turn_rate_scale, base.blur_speed_scale};
  ceres::Problem problem;
  for (const KeypointObservation& o : used) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<LogKeypointResidual, 1, 5>(new LogKeypointResidual{o}),
        nullptr, q);
  }
  const double lower[5] = {0.0, 0.05, 0.0, 0.2, 0.2};
  const double upper[5] = {12.0, 5.0, 1.0, 50.0, 50.0};
  for (int i = 0; i < 5; ++i) {
    q[i] = std::clamp(q[i], lower[i], upper[i]);
    problem.SetParameterLowerBound(q, i, lower[i]);
    problem.SetParameterUpperBound(q, i, upper[i]);
  }
  std::vector<int> fixed;
  if (!options.fit_texture) fixed.push_back(2);
  if (!options.fit_turn_rate) fixed.push_back(3);
  if (!options.fit_speed) fixed.push_back(4);
  if (!fixed.empty()) problem.SetManifold(q, new ceres::SubsetManifold(5, fixed));
  ceres::Solver::Options solver;
  solver.max_num_iterations = 200;
  solver.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw DataError("FitKeypointModel: the solver failed: " + summary.BriefReport());
  }

  VoModelParams fitted = base;
  fitted.max_keypoints = std::exp(q[0]);
  fitted.lighting_gamma = q[1];
  fitted.texture_floor = q[2];
  fitted.turn_rate_scale = q[3];
  fitted.blur_speed_scale = q[4];

  // Residuals in the observations' order: the noise split.
  double sum2 = 0.0, diff2 = 0.0;
  int diffs = 0;
  double previous = 0.0;
  for (size_t i = 0; i < used.size(); ++i) {
    const double r = std::log(static_cast<double>(used[i].keypoints)) -
                     std::log(std::max(1e-9, CurveKeypoints(fitted, used[i])));
    sum2 += r * r;
    if (i > 0 && used[i].sequence == used[i - 1].sequence) {
      diff2 += (r - previous) * (r - previous);
      ++diffs;
    }
    previous = r;
  }
  KeypointFitReport out;
  out.observations = static_cast<int>(used.size());
  out.rms_log = std::sqrt(sum2 / used.size());
  out.frame_noise_log = diffs > 0 ? std::sqrt(diff2 / diffs / 2.0) : out.rms_log;
  out.frame_noise_log = std::min(out.frame_noise_log, out.rms_log);
  out.scene_noise_log = std::sqrt(
      std::max(0.0, out.rms_log * out.rms_log - out.frame_noise_log * out.frame_noise_log));
  fitted.keypoint_noise_frac = out.frame_noise_log;
  fitted.keypoint_scene_frac = out.scene_noise_log;
  std::ostringstream text;
  text << std::setprecision(4);
  auto line = [&text](const char* name, double before, double after, bool fit) {
    text << "  " << name << ": " << before << " -> " << after << (fit ? "" : " (fixed)") << "\n";
  };
  line("max_keypoints", base.max_keypoints, fitted.max_keypoints, true);
  line("lighting_gamma", base.lighting_gamma, fitted.lighting_gamma, true);
  line("texture_floor", base.texture_floor, fitted.texture_floor, options.fit_texture);
  line("turn_rate_scale", base.turn_rate_scale, fitted.turn_rate_scale, options.fit_turn_rate);
  line("blur_speed_scale", base.blur_speed_scale, fitted.blur_speed_scale, options.fit_speed);
  line("keypoint_noise_frac", base.keypoint_noise_frac, fitted.keypoint_noise_frac, true);
  line("keypoint_scene_frac", base.keypoint_scene_frac, fitted.keypoint_scene_frac, true);
  out.summary = text.str();
  std::string why;
  if (!fitted.IsValid(&why))
    throw DataError("FitKeypointModel: the fitted model is invalid: " + why);
  if (report != nullptr) *report = std::move(out);
  return fitted;
}

}  // namespace rovar::sim
