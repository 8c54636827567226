#include "rovar/sim/imu_model.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "rovar/error.hpp"

namespace rovar::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

bool ImuModelParams::IsValid(std::string* error) const {
  const double positive[] = {rate_hz,       gyro_noise_density, acc_noise_density, gyro_bias_walk,
                             acc_bias_walk, gravity_mps2,       difference_s};
  bool ok = mount_roll_pitch_yaw.allFinite() && std::isfinite(time_offset_s) &&
            std::abs(time_offset_s) <= 1.0 && gyro_turn_on_sigma >= 0.0 &&
            acc_turn_on_sigma >= 0.0 && std::isfinite(gyro_turn_on_sigma) &&
            std::isfinite(acc_turn_on_sigma) && rate_hz <= 2000.0;
  for (double v : positive) ok = ok && std::isfinite(v) && v > 0.0;
  if (!ok && error != nullptr) {
    *error =
        "ImuModelParams: rate_hz in (0, 2000], the densities, walks, gravity_mps2 and "
        "difference_s > 0, the turn-on sigmas >= 0, |time_offset_s| <= 1, all finite";
  }
  return ok;
}

std::vector<ImuSample> SimulateImu(const AgentMotion& motion,
                                   const std::string& agent,
                                   int64_t end_ns,
                                   const ImuModelParams& params,
                                   std::mt19937_64& rng) {
  std::string error;
  if (!params.IsValid(&error)) throw DataError("", 0, 0, "IMU model parameters", error);
  const Eigen::Matrix3d R_b_imu =
      (Eigen::AngleAxisd(params.mount_roll_pitch_yaw.z(), Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(params.mount_roll_pitch_yaw.y(), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(params.mount_roll_pitch_yaw.x(), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto draw = [&](double sigma) {
    return Eigen::Vector3d(sigma * normal(rng), sigma * normal(rng), sigma * normal(rng));
  };
  Eigen::Vector3d b_g = draw(params.gyro_turn_on_sigma);
  Eigen::Vector3d b_a = draw(params.acc_turn_on_sigma);
  const double dt = 1.0 / params.rate_hz;
  const int64_t h = SecondsToNs(params.difference_s);
  const int64_t offset = SecondsToNs(params.time_offset_s);
  const auto position = [&](int64_t t) {
    const MotionState s = motion.At(t);
    return Eigen::Vector2d(s.x, s.y);
  };
  std::vector<ImuSample> out;
  for (int64_t k = 0;; ++k) {
    const int64_t t = motion.start_ns() + static_cast<int64_t>(std::llround(k * 1e9 * dt));
    if (t > end_ns) break;
    const MotionState s = motion.At(t);
    // a_w from the positions (At clamps at the ends: the agent is at rest there).
    const Eigen::Vector2d a_xy =
        (position(t + h) - 2.0 * position(t) + position(t - h)) / std::pow(h * 1e-9, 2);
    const Eigen::Matrix3d R_w_b =
        Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d f_w(a_xy.x(), a_xy.y(), params.gravity_mps2);  // a_w - g_w
    // The yaw rate as the yaw itself changes (the path's curvature rate is its sampled
    // approximation).
    const double yaw_rate =
        std::remainder(motion.At(t + h).yaw - motion.At(t - h).yaw, 2.0 * kPi) / (2e-9 * h);
    const Eigen::Vector3d w_b(0.0, 0.0, yaw_rate);
    ImuSample sample;
    sample.t_ns = t + offset;
    sample.agent = agent;
    sample.acc = R_b_imu.transpose() * (R_w_b.transpose() * f_w) + b_a +
                 draw(params.acc_noise_density / std::sqrt(dt));
    sample.gyro = R_b_imu.transpose() * w_b + b_g + draw(params.gyro_noise_density / std::sqrt(dt));
    out.push_back(sample);
    b_g += draw(params.gyro_bias_walk * std::sqrt(dt));
    b_a += draw(params.acc_bias_walk * std::sqrt(dt));
  }
  return out;
}

}  // namespace rovar::sim
