#include "rovar/sim/imu_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "factors/imu_factor.hpp"
#include "factors/imu_preintegration.hpp"
#include "rovar/error.hpp"

namespace rovar::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Path CurvyPath() {
  Path p;
  p.name = "test";
  p.waypoints = {{0, 0}, {8, 0}, {8, 6}, {3, 4}, {6, 9}, {12, 9}};
  return p;
}

ImuModelParams NoiseFree() {
  ImuModelParams params;
  params.gyro_noise_density = params.acc_noise_density = 1e-12;
  params.gyro_bias_walk = params.acc_bias_walk = 1e-12;
  params.gyro_turn_on_sigma = params.acc_turn_on_sigma = 0.0;
  return params;
}

// Preintegrates the samples over [t0, t1] (each held until the next) and predicts the
// pose at t1 from the truth at t0 (zero tilt and vertical velocity: planar motion).
void Predict(const AgentMotion& motion,
             const std::vector<ImuSample>& imu,
             int64_t t0,
             int64_t t1,
             Eigen::Vector2d* p1,
             double* yaw1) {
  factors::ImuPreintegration pre(factors::ImuNoise{}, Eigen::Vector3d::Zero(),
                                 Eigen::Vector3d::Zero());
  for (size_t k = 0; k + 1 < imu.size(); ++k) {
    const int64_t from = std::max(imu[k].t_ns, t0), to = std::min(imu[k + 1].t_ns, t1);
    if (to > from) pre.Integrate(imu[k].acc, imu[k].gyro, static_cast<double>(to - from) * 1e-9);
  }
  const MotionState a = motion.At(t0), a_next = motion.At(t0 + 10'000'000);
  const Eigen::Matrix3d R_i = factors::RotationFromYawTilt(a.yaw, 0.0, 0.0);
  const Eigen::Vector3d v_i(100.0 * (a_next.x - a.x), 100.0 * (a_next.y - a.y), 0.0);
  const double T = pre.dt_s();
  const Eigen::Vector3d g(0.0, 0.0, -9.81);
  const Eigen::Vector3d p =
      Eigen::Vector3d(a.x, a.y, 1.0) + v_i * T + 0.5 * g * T * T + R_i * pre.dp();
  *p1 = p.head<2>();
  *yaw1 = factors::YawTiltFromRotation(R_i * pre.dR())[0];
}

TEST(ImuModelTest, NoiseFreeSamplesIntegrateToTheMotion) {
  std::mt19937_64 motion_rng(3), rng(4);
  const AgentMotion motion(CurvyPath(), MotionOptions{}, motion_rng);
  const std::vector<ImuSample> imu = SimulateImu(motion, "a0", motion.end_ns(), NoiseFree(), rng);
  ASSERT_GT(imu.size(), 1000u);
  EXPECT_EQ(imu.front().agent, "a0");
  EXPECT_NEAR(imu[1].t_ns - imu[0].t_ns, 5'000'000, 1);  // 200 Hz
  // Over 1 s windows along the walk, the prediction lands within a few cm.
  for (double start = 2.0; start + 1.0 < 1e-9 * static_cast<double>(motion.end_ns());
       start += 3.0) {
    const int64_t t0 = SecondsToNs(start), t1 = SecondsToNs(start + 1.0);
    Eigen::Vector2d p1;
    double yaw1;
    Predict(motion, imu, t0, t1, &p1, &yaw1);
    const MotionState truth = motion.At(t1);
    EXPECT_LT((p1 - Eigen::Vector2d(truth.x, truth.y)).norm(), 0.05) << "from " << start << " s";
    EXPECT_LT(std::abs(std::remainder(yaw1 - truth.yaw, 2.0 * kPi)), 0.01) << start;
  }
}

TEST(ImuModelTest, NoiseMatchesTheDensitiesAndTheSeedRepeats) {
  std::mt19937_64 motion_rng(3);
  const AgentMotion motion(CurvyPath(), MotionOptions{}, motion_rng);
  ImuModelParams noisy = NoiseFree();
  noisy.gyro_noise_density = 2.44e-4;
  noisy.acc_noise_density = 1.72e-3;
  std::mt19937_64 rng_a(5), rng_b(5), rng_c(5);
  const std::vector<ImuSample> clean =
      SimulateImu(motion, "a0", motion.end_ns(), NoiseFree(), rng_a);
  const std::vector<ImuSample> a = SimulateImu(motion, "a0", motion.end_ns(), noisy, rng_b);
  const std::vector<ImuSample> b = SimulateImu(motion, "a0", motion.end_ns(), noisy, rng_c);
  ASSERT_EQ(a.size(), clean.size());
  double gyro2 = 0.0, acc2 = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].acc, b[k].acc);
    gyro2 += (a[k].gyro - clean[k].gyro).squaredNorm();
    acc2 += (a[k].acc - clean[k].acc).squaredNorm();
  }
  const double n = 3.0 * static_cast<double>(a.size());
  // Per-sample std = density * sqrt(rate).
  EXPECT_NEAR(std::sqrt(gyro2 / n), 2.44e-4 * std::sqrt(200.0), 0.05 * 2.44e-4 * std::sqrt(200.0));
  EXPECT_NEAR(std::sqrt(acc2 / n), 1.72e-3 * std::sqrt(200.0), 0.05 * 1.72e-3 * std::sqrt(200.0));
}

TEST(ImuModelTest, MountingRotationTimeOffsetAndBadParams) {
  std::mt19937_64 motion_rng(3), rng_a(6), rng_b(6);
  const AgentMotion motion(CurvyPath(), MotionOptions{}, motion_rng);
  ImuModelParams turned = NoiseFree();
  turned.mount_roll_pitch_yaw = {kPi, 0.0, 0.0};  // upside down
  turned.time_offset_s = 0.01;
  const std::vector<ImuSample> level =
      SimulateImu(motion, "a0", motion.end_ns(), NoiseFree(), rng_a);
  const std::vector<ImuSample> flipped = SimulateImu(motion, "a0", motion.end_ns(), turned, rng_b);
  ASSERT_EQ(level.size(), flipped.size());
  size_t turn = 0;  // the sample turning fastest
  for (size_t k = 0; k < level.size(); ++k) {
    if (std::abs(level[k].gyro.z()) > std::abs(level[turn].gyro.z())) turn = k;
  }
  ASSERT_GT(std::abs(level[turn].gyro.z()), 0.3);
  EXPECT_EQ(flipped[turn].t_ns - level[turn].t_ns, 10'000'000);
  EXPECT_NEAR(level[turn].acc.z(), 9.81, 1e-6);
  EXPECT_NEAR(flipped[turn].acc.z(), -level[turn].acc.z(), 1e-9);
  EXPECT_NEAR(flipped[turn].acc.y(), -level[turn].acc.y(), 1e-9);  // the centripetal part
  EXPECT_NEAR(flipped[turn].gyro.z(), -level[turn].gyro.z(), 1e-9);
  ImuModelParams bad;
  bad.rate_hz = 0.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("rate_hz"), std::string::npos);
  EXPECT_THROW(SimulateImu(motion, "a0", motion.end_ns(), bad, rng_a), DataError);
}

}  // namespace
}  // namespace rovar::sim
