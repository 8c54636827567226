// Formula-based VO model (DESIGN.md "Simulator"; paper Sec. 4.2.2). Per frame k at time
// t_k (dt = t_k - t_{k-1}), from the true body poses T_w_b(k-1), T_w_b(k):
//
// Keypoints (the paper's M):
//   mu  = max_keypoints * l^gamma * (tf + (1 - tf) tex) / (1 + (|w| / w0)^2)
//                                                        / (1 + (v / v0)^2)
//   z_k = a z_{k-1} + sqrt(1 - a^2) s_z n,  a = exp(-dt / tau_z)    (slow scene factor)
//   M   = mu * exp(z_k + s_e n)                                       (n ~ N(0, 1))
// so the median of M is mu. Noise inflation: k(M) = min(k_max, 1 + (ref / M)^p).
//
// Motion, while tracking: the true step in the previous body frame
//   dp_b = R(-yaw_{k-1}) (p_k - p_{k-1}),  dyaw = wrap(yaw_k - yaw_{k-1}),  d = |dp_b|
// is measured as
//   dp_m   = s_k dp_b + k(M) sigma_per_m d n2                      (n2 ~ N(0, I2))
//   dyaw_m = dyaw + k(M) (yaw_sigma_per_rad |dyaw| n + q_h sqrt(dt) n')
//   s_k    = s_{k-1} + q_s sqrt(dt) n                               (scale random walk)
// (the q_h, q_s random walks run only while the body moves) and composed in the VO frame:
//   p_vo += R(yaw_vo) dp_m,  yaw_vo += dyaw_m.
// With every sigma zero the output equals T_vo_w * T_w_b exactly. The per-frame sigmas are
// proportional to the step, so their accumulated effect shrinks as 1/sqrt(rate): they are
// calibrated at 30 Hz. The dominant heading drift (and the scale drift) do not depend on it.
//
// VO frame: at the first frame, and at every re-initialisation, the current true pose
// becomes a pose drawn uniformly in [-r, r]^2 x (-pi, pi] (r = origin_range_m), and the
// scale restarts at 1: a new unknown origin and yaw offset, as ORB-SLAM3 starts a new map.
//
// Tracking: M < loss_keypoints for loss_after_s -> lost. While lost the pose holds and the
// reported M is min(M, loss_keypoints - 1). Once M >= reinit_keypoints for reinit_after_s
// the VO re-initialises (resets() + 1) and tracks again.

#include "rovar/sim/vo_model.hpp"

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "io/yaml_params.hpp"
#include "rovar/error.hpp"

namespace rovar::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Every parameter, in file order (load, save and == go through this table).
const std::vector<io::ParamField<VoModelParams>>& Fields() {
  using P = VoModelParams;
  static const std::vector<io::ParamField<P>> fields = {
      io::RealField("max_keypoints", &P::max_keypoints),
      io::RealField("lighting_gamma", &P::lighting_gamma),
      io::RealField("texture_floor", &P::texture_floor),
      io::RealField("turn_rate_scale", &P::turn_rate_scale),
      io::RealField("blur_speed_scale", &P::blur_speed_scale),
      io::RealField("keypoint_noise_frac", &P::keypoint_noise_frac),
      io::RealField("keypoint_scene_frac", &P::keypoint_scene_frac),
      io::RealField("keypoint_scene_tau_s", &P::keypoint_scene_tau_s),
      io::RealField("ref_keypoints", &P::ref_keypoints),
      io::RealField("keypoint_power", &P::keypoint_power),
      io::RealField("max_inflation", &P::max_inflation),
      io::RealField("sigma_per_m", &P::sigma_per_m),
      io::RealField("yaw_sigma_per_rad", &P::yaw_sigma_per_rad),
      io::RealField("heading_drift_rad_per_sqrt_s", &P::heading_drift_rad_per_sqrt_s),
      io::RealField("scale_drift_per_sqrt_s", &P::scale_drift_per_sqrt_s),
      io::RealField("origin_range_m", &P::origin_range_m),
      io::RealField("loss_keypoints", &P::loss_keypoints),
      io::RealField("loss_after_s", &P::loss_after_s),
      io::RealField("reinit_keypoints", &P::reinit_keypoints),
      io::RealField("reinit_after_s", &P::reinit_after_s),
  };
  return fields;
}

double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// FNV-1a, so that agents with the same seed get different (portable) streams.
uint64_t HashAgent(const std::string& agent) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : agent) h = (h ^ c) * 1099511628211ULL;
  return h;
}

}  // namespace

bool VoModelParams::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  for (const io::ParamField<VoModelParams>& field : Fields()) {
    if (!std::isfinite(this->*field.real)) return fail(std::string(field.name) + " must be finite");
  }
  if (max_keypoints <= 0.0) return fail("max_keypoints must be > 0");
  if (lighting_gamma <= 0.0) return fail("lighting_gamma must be > 0");
  if (texture_floor < 0.0 || texture_floor > 1.0) return fail("texture_floor must be in [0, 1]");
  if (turn_rate_scale <= 0.0) return fail("turn_rate_scale must be > 0");
  if (blur_speed_scale <= 0.0) return fail("blur_speed_scale must be > 0");
  if (keypoint_noise_frac < 0.0) return fail("keypoint_noise_frac must be >= 0");
  if (keypoint_scene_frac < 0.0) return fail("keypoint_scene_frac must be >= 0");
  if (keypoint_scene_tau_s <= 0.0) return fail("keypoint_scene_tau_s must be > 0");
  if (ref_keypoints <= 0.0) return fail("ref_keypoints must be > 0");
  if (keypoint_power < 0.0) return fail("keypoint_power must be >= 0");
  if (max_inflation < 1.0) return fail("max_inflation must be >= 1");
  if (sigma_per_m < 0.0) return fail("sigma_per_m must be >= 0");
  if (yaw_sigma_per_rad < 0.0) return fail("yaw_sigma_per_rad must be >= 0");
  if (heading_drift_rad_per_sqrt_s < 0.0) return fail("heading_drift_rad_per_sqrt_s must be >= 0");
  if (scale_drift_per_sqrt_s < 0.0) return fail("scale_drift_per_sqrt_s must be >= 0");
  if (origin_range_m < 0.0) return fail("origin_range_m must be >= 0");
  if (loss_keypoints < 1.0) return fail("loss_keypoints must be >= 1");
  if (loss_after_s < 0.0) return fail("loss_after_s must be >= 0");
  if (reinit_keypoints < loss_keypoints) return fail("reinit_keypoints must be >= loss_keypoints");
  if (reinit_after_s < 0.0) return fail("reinit_after_s must be >= 0");
  return true;
}

bool VoModelParams::operator==(const VoModelParams& other) const {
  return io::SameParamFields(*this, other, Fields());
}

VoModelParams LoadVoModelParams(const std::string& path) {
  const YAML::Node root = io::LoadYamlMap(path, "VO model parameters");
  VoModelParams params;
  io::ReadParamFields(path, root, Fields(), &params);
  std::string error;
  if (!params.IsValid(&error)) throw DataError(path, 0, 0, "", error);
  return params;
}

void SaveVoModelParams(const VoModelParams& params, const std::string& path) {
  std::ostringstream out;
  out << "# VO model parameters (rovar::sim::VoModelParams, see src/sim/vo_model.cpp).\n";
  io::WriteParamFields(params, Fields(), out);
  io::WriteTextFile(path, out.str());
}

VoSimulator::VoSimulator(VoModelParams params, std::string agent, uint64_t seed)
    : params_(std::move(params)), agent_(std::move(agent)), rng_(seed ^ HashAgent(agent_)) {
  std::string error;
  CHECK(params_.IsValid(&error)) << "VoModelParams: " << error;
}

void VoSimulator::StartNewFrame() {
  std::uniform_real_distribution<double> origin(-params_.origin_range_m, params_.origin_range_m);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  vo_x_ = origin(rng_);
  vo_y_ = origin(rng_);
  vo_yaw_ = WrapAngle(yaw(rng_));
  scale_ = 1.0;
}

double VoSimulator::DrawKeypoints(const VoTruth& truth, double dt_s) {
  const VoModelParams& p = params_;
  std::normal_distribution<double> normal(0.0, 1.0);
  const double lighting = std::clamp(truth.lighting, 0.0, 1.0);
  const double texture = std::clamp(truth.texture, 0.0, 1.0);
  const double w = std::abs(truth.yaw_rate_rps) / p.turn_rate_scale;
  const double v = std::abs(truth.speed_mps) / p.blur_speed_scale;
  const double mu = p.max_keypoints * std::pow(lighting, p.lighting_gamma) *
                    (p.texture_floor + (1.0 - p.texture_floor) * texture) / (1.0 + w * w) /
                    (1.0 + v * v);
  if (!initialised_) {
    scene_z_ = p.keypoint_scene_frac * normal(rng_);
  } else {
    const double a = std::exp(-dt_s / p.keypoint_scene_tau_s);
    scene_z_ = a * scene_z_ + std::sqrt(1.0 - a * a) * p.keypoint_scene_frac * normal(rng_);
  }
  return mu * std::exp(scene_z_ + p.keypoint_noise_frac * normal(rng_));
}

VoSample VoSimulator::Step(const VoTruth& truth) {
  const VoModelParams& p = params_;
  double dt_s = 0.0;
  if (initialised_) {
    CHECK_GT(truth.t_ns, last_truth_.t_ns)
        << "VoSimulator::Step for agent " << agent_ << ": frames must come in increasing time";
    dt_s = NsToSeconds(truth.t_ns - last_truth_.t_ns);
  }
  const double keypoints = DrawKeypoints(truth, dt_s);
  const double t_s = NsToSeconds(truth.t_ns);

  if (!initialised_) {
    StartNewFrame();
    initialised_ = true;
  } else if (tracking_) {
    // Measure the true step (previous body frame) and compose it in the VO frame.
    std::normal_distribution<double> normal(0.0, 1.0);
    const double c = std::cos(last_truth_.yaw), s = std::sin(last_truth_.yaw);
    const double dx_w = truth.x - last_truth_.x, dy_w = truth.y - last_truth_.y;
    const double dx_b = c * dx_w + s * dy_w, dy_b = -s * dx_w + c * dy_w;
    const double dyaw = WrapAngle(truth.yaw - last_truth_.yaw);
    const double d = std::hypot(dx_b, dy_b);
    const bool moving = d > 1e-6 || std::abs(dyaw) > 1e-6;
    const double inflation =
        std::min(p.max_inflation,
                 1.0 + std::pow(p.ref_keypoints / std::max(keypoints, 1e-3), p.keypoint_power));
    const double sigma_step_m = inflation * p.sigma_per_m * d;
    double dyaw_m = dyaw + inflation * p.yaw_sigma_per_rad * std::abs(dyaw) * normal(rng_);
    if (moving) {
      dyaw_m += inflation * p.heading_drift_rad_per_sqrt_s * std::sqrt(dt_s) * normal(rng_);
      scale_ += p.scale_drift_per_sqrt_s * std::sqrt(dt_s) * normal(rng_);
      scale_ = std::clamp(scale_, 0.5, 1.5);
    }
    const double dx_m = scale_ * dx_b + sigma_step_m * normal(rng_);
    const double dy_m = scale_ * dy_b + sigma_step_m * normal(rng_);
    const double cv = std::cos(vo_yaw_), sv = std::sin(vo_yaw_);
    vo_x_ += cv * dx_m - sv * dy_m;
    vo_y_ += sv * dx_m + cv * dy_m;
    vo_yaw_ = WrapAngle(vo_yaw_ + dyaw_m);
  }

  // Tracking state machine (the frame that loses tracking still reports its pose).
  if (tracking_) {
    if (keypoints < p.loss_keypoints) {
      if (low_since_s_ < 0.0) low_since_s_ = t_s;
      if (t_s - low_since_s_ >= p.loss_after_s) {
        tracking_ = false;
        good_since_s_ = -1.0;
      }
    } else {
      low_since_s_ = -1.0;
    }
  } else if (keypoints >= p.reinit_keypoints) {
    if (good_since_s_ < 0.0) good_since_s_ = t_s;
    if (t_s - good_since_s_ >= p.reinit_after_s) {
      StartNewFrame();  // ORB-SLAM3 starts a new map at a new origin
      tracking_ = true;
      ++resets_;
      low_since_s_ = -1.0;
    }
  } else {
    good_since_s_ = -1.0;
  }

  last_truth_ = truth;
  VoSample sample;
  sample.t_ns = truth.t_ns;
  sample.agent = agent_;
  sample.x = vo_x_;
  sample.y = vo_y_;
  sample.yaw = vo_yaw_;
  const double reported =
      tracking_ ? keypoints : std::min(keypoints, std::ceil(p.loss_keypoints) - 1.0);
  sample.keypoints = static_cast<int>(std::lround(std::max(0.0, reported)));
  return sample;
}

}  // namespace rovar::sim
