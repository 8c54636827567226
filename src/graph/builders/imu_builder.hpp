#pragma once
// Builder of the "imu" factors (src/graph/factor_registry.cpp).
// The IMU of every agent whose nodes carry samples (NodeInput::imu): its states
// at each node (tilt, velocity, gyro and accelerometer biases: StateKind, typed
// keys marginalised with the node), the preintegration factor (factors/imu_factor.hpp)
// between consecutive nodes and the random walks of the biases.
//
// Gravity in the world frame is (0, 0, -gravity_mps2): the world's z is up (rovar's
// convention, factors/pose2.hpp; the importers bring a dataset's frame to it).
// An interval (t_i, t_j] is integrated with each sample held until the next one (the
// last sample before t_i opens it), when no sample is held longer than max_gap_s. Else,
// and at an agent's first node or a restart, the IMU states start afresh at the node:
// the tilt from the gravity direction of its samples' mean specific force, the velocity
// 0 and the biases at their last estimate (0 at first), with priors of tilt_sigma_rad,
// velocity_sigma_mps, gyro_bias_sigma and acc_bias_sigma. A new node's initial guess is
// the IMU's prediction from the previous node (its pose too, where it has no VO; a batch
// then starts from the fixes, GraphCore::AlignInitialGuesses).
// Params (factors.imu): the factors::ImuNoise fields (gyro_noise_density, acc_noise_density,
// gyro_bias_walk, acc_bias_walk), gravity_mps2 (9.81), gyro_bias_sigma (0.05 rad/s),
// acc_bias_sigma (0.3 m/s^2), tilt_sigma_rad (0.2), velocity_sigma_mps (2), max_gap_s
// (0.25).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "factors/imu_factor.hpp"
#include "factors/imu_preintegration.hpp"
#include "factors/marginal_prior.hpp"
#include "factors/pose2.hpp"
#include "rovar/graph/factor_builder.hpp"
#include "rovar/graph/node_input.hpp"
#include "rovar/graph/state_key.hpp"
#include "rovar/types.hpp"

namespace rovar::graph {

class ImuBuilder : public FactorBuilder {
 public:
  explicit ImuBuilder(const FactorParams& params) {
    const factors::ImuNoise d;
    noise_.gyro_noise_density = params.Positive("gyro_noise_density", d.gyro_noise_density);
    noise_.acc_noise_density = params.Positive("acc_noise_density", d.acc_noise_density);
    noise_.gyro_bias_walk = params.Positive("gyro_bias_walk", d.gyro_bias_walk);
    noise_.acc_bias_walk = params.Positive("acc_bias_walk", d.acc_bias_walk);
    g_w_ = Eigen::Vector3d(0.0, 0.0, -params.Positive("gravity_mps2", 9.81));
    gyro_bias_sigma_ = params.Positive("gyro_bias_sigma", 0.05);
    acc_bias_sigma_ = params.Positive("acc_bias_sigma", 0.3);
    tilt_sigma_rad_ = params.Positive("tilt_sigma_rad", 0.2);
    velocity_sigma_mps_ = params.Positive("velocity_sigma_mps", 2.0);
    max_gap_s_ = params.Positive("max_gap_s", 0.25);
  }

  void Build(FactorContext& context) override {
    const NodeInput& input = context.input();
    Agent& agent = agents_[input.agent];
    const std::optional<ImuSample> held = agent.last;
    if (!input.imu.empty()) agent.last = input.imu.back();
    if (!held && input.imu.empty()) return;  // no IMU (yet)
    const StateKey node = context.node();
    const std::vector<StateKey> recent = context.RecentNodes(input.agent, 2);
    const bool linked = !input.restart && recent.size() == 2 && held &&
                        context.Has(StateKey::Of(StateKind::kTilt, recent[0]));
    std::optional<factors::ImuPreintegration> pre;
    if (linked) pre = Integrate(context, recent[0], *held, input.imu, input.t_ns);
    if (pre) {
      Link(context, recent[0], node, *pre);
    } else {
      Start(context, node, input.imu, held, &agent);
    }
    agent.bias_g =
        Eigen::Map<const Eigen::Vector3d>(context.Value(StateKey::Of(StateKind::kGyroBias, node)));
    agent.bias_a =
        Eigen::Map<const Eigen::Vector3d>(context.Value(StateKey::Of(StateKind::kAccBias, node)));
  }

 private:
  struct Agent {
    std::optional<ImuSample> last;  // the newest sample seen (held into the next interval)
    Eigen::Vector3d bias_g = Eigen::Vector3d::Zero(), bias_a = Eigen::Vector3d::Zero();
  };

  using Key = StateKey;
  using Kind = StateKind;

  static Eigen::Vector3d Vec(const double* x) { return {x[0], x[1], x[2]}; }

  // The interval from node i to t_j, or nullopt when a sample is held too long.
  std::optional<factors::ImuPreintegration> Integrate(const FactorContext& context,
                                                      const Key& pose_i,
                                                      const ImuSample& held,
                                                      const std::vector<ImuSample>& samples,
                                                      int64_t t_j) const {
    factors::ImuPreintegration pre(noise_, Vec(context.Value(Key::Of(Kind::kGyroBias, pose_i))),
                                   Vec(context.Value(Key::Of(Kind::kAccBias, pose_i))));
    const int64_t max_gap = static_cast<int64_t>(std::llround(max_gap_s_ * 1e9));
    const ImuSample* current = &held;
    int64_t from = pose_i.t_ns;
    for (size_t k = 0; k <= samples.size(); ++k) {
      const int64_t until = k < samples.size() ? samples[k].t_ns : t_j;
      if (until - current->t_ns > max_gap) return std::nullopt;
      if (until > from) {
        pre.Integrate(current->acc, current->gyro, static_cast<double>(until - from) * 1e-9);
        from = until;
      }
      if (k < samples.size()) current = &samples[k];
    }
    if (pre.dt_s() <= 0.0) return std::nullopt;
    return pre;
  }

  // The IMU states of `node` predicted from node i, the factor and the bias walks.
  void Link(FactorContext& context,
            const Key& pose_i,
            const Key& node,
            const factors::ImuPreintegration& pre) const {
    const double* x_i = context.Value(pose_i);
    const double* tilt_i = context.Value(Key::Of(Kind::kTilt, pose_i));
    const Eigen::Vector3d v_i = Vec(context.Value(Key::Of(Kind::kVelocity, pose_i)));
    const std::optional<Key> z_i = context.Height(pose_i), z_j = context.Height(node);
    const factors::TagMount mount = context.Mount(node.name);
    const double height_i = z_i ? context.Value(*z_i)[0] : mount.tag_height_m;
    const Eigen::Matrix3d R_i = factors::RotationFromYawTilt(x_i[2], tilt_i[0], tilt_i[1]);
    const Eigen::Vector3d& g = g_w_;
    const double T = pre.dt_s();
    const Eigen::Vector3d ypr = factors::YawTiltFromRotation(R_i * pre.dR());
    const Eigen::Vector3d v_j = v_i + g * T + R_i * pre.dv();
    const Eigen::Vector3d p_j =
        Eigen::Vector3d(x_i[0], x_i[1], height_i) + v_i * T + 0.5 * g * T * T + R_i * pre.dp();
    const double tilt_j[2] = {ypr[1], ypr[2]};
    AddStates(context, node, tilt_j, v_j, Vec(context.Value(Key::Of(Kind::kGyroBias, pose_i))),
              Vec(context.Value(Key::Of(Kind::kAccBias, pose_i))));
    const NodeInput& input = context.input();
    if (!input.HasOdometry()) {
      const double pose_j[3] = {p_j.x(), p_j.y(), ypr[0]};
      context.SetGuess(node, pose_j);
    }
    std::vector<Key> keys = {pose_i,
                             Key::Of(Kind::kTilt, pose_i),
                             Key::Of(Kind::kVelocity, pose_i),
                             Key::Of(Kind::kGyroBias, pose_i),
                             Key::Of(Kind::kAccBias, pose_i),
                             node,
                             Key::Of(Kind::kTilt, node),
                             Key::Of(Kind::kVelocity, node)};
    std::optional<double> z_fixed = mount.tag_height_m;
    if (z_i && z_j) {
      keys.push_back(*z_i);
      keys.push_back(*z_j);
      z_fixed.reset();
    }
    context.Add("imu", factors::ImuFactor::Create(pre, g, z_fixed), nullptr, keys);
    context.Add("imu_bias_walk", factors::ImuBiasWalkFactor::Create(T, noise_.gyro_bias_walk),
                nullptr, {Key::Of(Kind::kGyroBias, pose_i), Key::Of(Kind::kGyroBias, node)});
    context.Add("imu_bias_walk", factors::ImuBiasWalkFactor::Create(T, noise_.acc_bias_walk),
                nullptr, {Key::Of(Kind::kAccBias, pose_i), Key::Of(Kind::kAccBias, node)});
  }

  // Fresh IMU states at `node` with their priors.
  void Start(FactorContext& context,
             const Key& node,
             const std::vector<ImuSample>& samples,
             const std::optional<ImuSample>& held,
             const Agent* agent) const {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (const ImuSample& s : samples) f += s.acc;
    f = samples.empty() ? held->acc : Eigen::Vector3d(f / static_cast<double>(samples.size()));
    f -= agent->bias_a;
    // At rest the specific force is R^T (-g_w): the tilt that turns it to -g_w.
    const Eigen::Vector3d ypr = factors::YawTiltFromRotation(
        Eigen::Quaterniond::FromTwoVectors(f, -g_w_).toRotationMatrix());
    const double tilt[2] = {ypr[1], ypr[2]};
    AddStates(context, node, tilt, Eigen::Vector3d::Zero(), agent->bias_g, agent->bias_a);
    const auto prior = [&](Kind kind, const double* x0, int n, double sigma) {
      const Key key = Key::Of(kind, node);
      std::vector<bool> is_angle;
      for (int i = 0; i < n; ++i) is_angle.push_back(key.IsAngle(i));
      context.Add("imu_prior",
                  factors::MarginalPrior::Diagonal(Eigen::Map<const Eigen::VectorXd>(x0, n),
                                                   Eigen::VectorXd::Constant(n, sigma), is_angle)
                      .release(),
                  nullptr, {key});
    };
    const double zero[3] = {0.0, 0.0, 0.0};
    prior(Kind::kTilt, tilt, 2, tilt_sigma_rad_);
    prior(Kind::kVelocity, zero, 3, velocity_sigma_mps_);
    prior(Kind::kGyroBias, agent->bias_g.data(), 3, gyro_bias_sigma_);
    prior(Kind::kAccBias, agent->bias_a.data(), 3, acc_bias_sigma_);
  }

  static void AddStates(FactorContext& context,
                        const Key& node,
                        const double* tilt,
                        const Eigen::Vector3d& v,
                        const Eigen::Vector3d& bg,
                        const Eigen::Vector3d& ba) {
    context.AddState(Key::Of(Kind::kTilt, node), tilt);
    context.AddState(Key::Of(Kind::kVelocity, node), v.data());
    context.AddState(Key::Of(Kind::kGyroBias, node), bg.data());
    context.AddState(Key::Of(Kind::kAccBias, node), ba.data());
  }

  factors::ImuNoise noise_;
  Eigen::Vector3d g_w_;  // gravity in the world frame
  double gyro_bias_sigma_, acc_bias_sigma_, tilt_sigma_rad_, velocity_sigma_mps_, max_gap_s_;
  std::map<std::string, Agent> agents_;
};

}  // namespace rovar::graph
