#pragma once
// A MEMS IMU on a simulated agent: body-frame specific force and angular rate along its
// true motion, with white noise, a turn-on bias and a bias random walk per axis,
// gravity, a mounting rotation and a clock offset (imu.csv; factors/imu_preintegration.hpp
// has the same sensor model: w_m = w + b_g + n_g, a_m = R_w_b^T (a_w - g_w) + b_a + n_a).
//
// The motion is planar (sim/motion.hpp: x, y, yaw at the tag height): a_w from central
// differences of the positions (and of the yaw) over `difference_s`, g_w =
// (0, 0, -gravity_mps2). Defaults: Bosch BMI088 datasheet (BST-BMI088-DS001) typical
// figures: gyro rate noise density 0.014 deg/s/sqrt(Hz), accelerometer noise density
// 175 ug/sqrt(Hz) (+-3 g), gyro bias stability 2 deg/h, the turn-on offsets a fraction
// of the datasheet's limits (+-1 deg/s, +-20 mg) as a unit after its own calibration.

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "rovar/sim/motion.hpp"
#include "rovar/types.hpp"

namespace rovar::sim {

struct ImuModelParams {
  double rate_hz = 200.0;
  double gyro_noise_density = 2.44e-4;  // rad/s/sqrt(Hz)  (0.014 deg/s/sqrt(Hz))
  double acc_noise_density = 1.72e-3;   // m/s^2/sqrt(Hz)  (175 ug/sqrt(Hz))
  double gyro_bias_walk = 1e-5;         // rad/s^2/sqrt(Hz)
  double acc_bias_walk = 1e-4;          // m/s^3/sqrt(Hz)
  double gyro_turn_on_sigma = 3e-3;     // rad/s, per axis (~0.2 deg/s)
  double acc_turn_on_sigma = 0.03;      // m/s^2, per axis (~3 mg)
  double gravity_mps2 = 9.81;
  // The IMU's axes in the body frame: R_b_imu = Rz(yaw) Ry(pitch) Rx(roll), rad.
  Eigen::Vector3d mount_roll_pitch_yaw = Eigen::Vector3d::Zero();
  double time_offset_s = 0.0;  // the IMU's stamps run this much ahead of the truth
  double difference_s = 0.02;  // the central differences' half step

  bool IsValid(std::string* error) const;
};

// The IMU samples of `agent` along `motion` from its start to end_ns (inclusive), at
// rate_hz, drawn from `rng` (the same rng state gives the same samples).
std::vector<ImuSample> SimulateImu(const AgentMotion& motion,
                                   const std::string& agent,
                                   int64_t end_ns,
                                   const ImuModelParams& params,
                                   std::mt19937_64& rng);

}  // namespace rovar::sim
