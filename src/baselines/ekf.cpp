#include "rovar/baselines/ekf.hpp"

// The EKF baseline (include/rovar/baselines/ekf.hpp). Per agent, at its epoch times t_k:
//
// State s = (x, y, yaw, v), covariance P. dt = t_k - t_{k-1}; c, s_ = cos, sin of yaw.
// Process noise Q = diag(q_p^2, q_p^2, q_yaw^2, q_v^2) dt (position_sigma, yaw_sigma,
// speed_sigma), times no_vo_noise_scale for a constant-speed prediction; an agent without
// VO has q_v = a and q_yaw = a / max(v, kMinTurnSpeedMps) once its fixes give its
// white-noise acceleration a.
//   VO (body delta d = (dx, dy), dyaw):    x' = x + c dx - s_ dy,  y' = y + s_ dx + c dy,
//                                          yaw' = yaw + dyaw,      v' = |d| / dt
//     F = I except dx'/dyaw = -s_ dx - c dy, dy'/dyaw = c dx - s_ dy, dv'/dv = 0.
//   constant speed:                        x' = x + v dt c,  y' = y + v dt s_
//     F = I except dx'/dyaw = -v dt s_, dx'/dv = dt c, dy'/dyaw = v dt c, dy'/dv = dt s_.
//   P' = F P F^T + Q.
// Tag: p_tag = (x, y) + R(yaw) l (l: the lever arm meta.p_b_tag, x-y part) at world height
// z_tag. A range r_i to anchor a_i taken at t_i (before t_k; the ranges of an epoch are
// taken in turn) refers to p_tag + u (t_i - t_k), u the world velocity of the last
// prediction (R(yaw) d / dt or v (c, s_)), treated as known.
//   ranges: h_i = |(p_tag + u (t_i - t_k) - a_i.xy, z_tag - a_i.z)|, H_i = dh_i / ds,
//           S = H P H^T + sigma_r^2, gate (r_i - h_i - b)^2 / S <= range_gate_chi2;
//           sigma_r = range_sigma_m and b = 0, or both estimated from the innovations
//           r_i - h_i (range_noise_window: their median b, 1.4826 MAD^2 - median H P H^T).
//   fix:    z = the multilateration fix (x_u, y_u) (its ranges corrected by the same
//           motion offsets), R = its covariance at fix_sigma_m, h = p_tag,
//           H = [I, dR(yaw) l, 0], gate nu^T S^-1 nu <= fix_gate_chi2.
//   Scalar / 2-D Kalman update, Joseph form P = (I - K H) P (I - K H)^T + K R K^T.
// Before the yaw is known (see ekf.hpp) yaw has variance pi^2 and no correlation; the
// position is a random walk (Q_xy = (init_speed_sigma dt)^2 + q_p^2 dt) and updates
// ignore the yaw (H's yaw column 0).

#include <glog/logging.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <utility>

#include "rovar/error.hpp"
#include "rovar/graph/acceleration_estimate.hpp"
#include "rovar/graph/mixture_em.hpp"

namespace rovar::baselines {
namespace {

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix4d;
constexpr int kX = 0, kY = 1, kYaw = 2, kV = 3;
constexpr double kPi = 3.14159265358979323846;
constexpr double kMinRangeM = 1e-3;  // |p_tag - anchor| below this: no derivative, skipped
constexpr double kMinPositionVar = 1e-6;
constexpr double kMinRangeSigmaM = 0.01;  // the estimated range sigma's floor (1 cm)
constexpr size_t kMaxInitSamples = 450;   // fixes kept for the yaw initialisation (30 s)
// The slowest speed that turns the heading of an agent without VO (below it the heading
// noise stays that of this speed), m/s.
constexpr double kMinTurnSpeedMps = 0.5;

Eigen::Matrix2d Rot(double yaw) {
  Eigen::Matrix2d r;
  r << std::cos(yaw), -std::sin(yaw), std::sin(yaw), std::cos(yaw);
  return r;
}
Eigen::Matrix2d DRot(double yaw) {  // d Rot / d yaw
  Eigen::Matrix2d r;
  r << -std::sin(yaw), -std::cos(yaw), std::cos(yaw), -std::sin(yaw);
  return r;
}

// A fix kept for the yaw initialisation, with the VO path at that time (in the frame of
// the chain's start) when chain == the current chain.
struct InitSample {
  int64_t t_ns = 0;
  Eigen::Vector2d p_fix = Eigen::Vector2d::Zero();
  Eigen::Vector2d q_vo = Eigen::Vector2d::Zero();
  int chain = -1;
};

enum class Phase { kWaiting, kYawUnknown, kTracking };

class AgentFilter {
 public:
  AgentFilter(const Recording& recording,
              const std::string& agent,
              const EkfOptions& options,
              EkfReport* report)
      : recording_(recording), agent_(agent), options_(options), report_(*report) {
    multilateration_ = options.multilateration;
    multilateration_.range_sigma_m =
        options.update == EkfUpdate::kRanges ? options.range_sigma_m : options.fix_sigma_m;
    if (!multilateration_.tag_height_m) multilateration_.tag_height_m = recording.meta.tag_height_m;
    lever_ = recording.meta.p_b_tag.head<2>();
    range_sigma_m_ = options.range_sigma_m;
  }

  Trajectory Run() {
    Trajectory out;
    out.agent = agent_;
    std::vector<rf::RangeEpoch> epochs = rf::GroupEpochs(recording_, agent_, options_.epochs);
    std::vector<rf::RangeEpoch> kept;
    for (rf::RangeEpoch& epoch : epochs) {
      report_.ranges_superseded += static_cast<int>(epoch.superseded.size());
      if (!kept.empty() && epoch.t_ns <= kept.back().t_ns) {
        ++report_.duplicate_epochs;
        continue;
      }
      kept.push_back(std::move(epoch));
    }
    report_.epochs += static_cast<int>(epochs.size());
    if (kept.empty()) return out;
    ++report_.agents;
    std::vector<int64_t> times;
    for (const rf::RangeEpoch& epoch : kept) times.push_back(epoch.t_ns);
    const std::vector<VoSample> stream = vo::VoOfAgent(recording_.vo, agent_);
    has_vo_ = stream.size() >= 2;
    if (!has_vo_) ++report_.agents_without_vo;
    const std::vector<vo::VoFeatures> features =
        has_vo_
            ? vo::ComputeVoFeatures(
                  stream, times, vo::AtStreamRate(options_.vo, recording_.meta.vo_rate_hz, stream))
            : std::vector<vo::VoFeatures>{};

    for (size_t k = 0; k < kept.size(); ++k) {
      const vo::VoFeatures* delta = nullptr;
      if (k > 0 && has_vo_ && features[k - 1].valid && !features[k - 1].reset) {
        delta = &features[k - 1];
      }
      if (k > 0 && phase_ != Phase::kWaiting) {
        Predict(NsToSeconds(kept[k].t_ns - kept[k - 1].t_ns), delta);
      }
      Step(kept[k], delta);
      if (phase_ == Phase::kWaiting) continue;
      if (!s_.allFinite() || !P_.allFinite()) {  // never expected; restart rather than emit NaN
        LOG(WARNING) << "ekf: agent " << agent_ << ": non-finite state, restarting";
        Restart();
        continue;
      }
      TrajectoryPoint point = MakePlanarPoint(
          kept[k].t_ns, s_(kX), s_(kY), multilateration_.tag_height_m.value_or(0.0), s_(kYaw));
      point.cov_xy = P_.topLeftCorner<2, 2>();
      out.points.push_back(std::move(point));
      ++report_.points;
    }
    if (options_.range_noise_window > 0) {
      const bool estimated = report_.range_noise.count(agent_) != 0;
      LOG(INFO) << "ekf: agent " << agent_ << ": range noise from its innovations: "
                << (estimated ? "bias " + std::to_string(range_bias_m_) + " m, sigma " +
                                    std::to_string(range_sigma_m_) + " m"
                              : std::string("too few, the configured sigma"));
    }
    if (!has_vo_) {
      const std::optional<double> a = acceleration_.q();
      if (a) report_.acceleration_mps2[agent_] = *a;
      LOG(INFO) << "ekf: agent " << agent_ << " (no VO): white-noise acceleration "
                << (a ? std::to_string(*a) + " m/s^2 per sqrt(Hz), from its fixes"
                      : std::string("not estimated (too few fixes): the configured noise"));
    }
    return out;
  }

 private:
  void Predict(double dt, const vo::VoFeatures* delta) {
    if (delta != nullptr) ChainVo(*delta);
    if (phase_ == Phase::kYawUnknown) {
      if (delta == nullptr && has_vo_) BreakChain();
      const double q = std::pow(options_.init_speed_sigma * dt, 2) +
                       options_.position_sigma * options_.position_sigma * dt;
      P_(kX, kX) += q;
      P_(kY, kY) += q;
      u_w_.setZero();
      return;
    }
    const double c = std::cos(s_(kYaw)), sn = std::sin(s_(kYaw));
    Mat4 F = Mat4::Identity();
    Vec4 q(options_.position_sigma, options_.position_sigma, options_.yaw_sigma,
           options_.speed_sigma);
    q = q.cwiseProduct(q) * dt;
    if (delta != nullptr) {
      const double dx = delta->dx, dy = delta->dy;
      F(kX, kYaw) = -sn * dx - c * dy;
      F(kY, kYaw) = c * dx - sn * dy;
      F(kV, kV) = 0.0;
      s_(kX) += c * dx - sn * dy;
      s_(kY) += sn * dx + c * dy;
      u_w_ = Eigen::Vector2d(c * dx - sn * dy, sn * dx + c * dy) / dt;
      s_(kYaw) = vo::WrapAngle(s_(kYaw) + delta->dyaw);
      s_(kV) = std::hypot(dx, dy) / dt;
      ++report_.vo_predictions;
    } else {
      const double v = s_(kV);
      F(kX, kYaw) = -v * dt * sn;
      F(kX, kV) = dt * c;
      F(kY, kYaw) = v * dt * c;
      F(kY, kV) = dt * sn;
      s_(kX) += v * dt * c;
      s_(kY) += v * dt * sn;
      u_w_ = v * Eigen::Vector2d(c, sn);
      q *= options_.no_vo_noise_scale;
      if (const std::optional<double> a = acceleration_.q()) {
        // An agent without VO (only its fixes feed the estimate): its own white-noise
        // acceleration; along the heading it changes the speed, across it the heading.
        q(kV) = *a * *a * dt;
        q(kYaw) = std::pow(*a / std::max(std::abs(v), kMinTurnSpeedMps), 2) * dt;
      }
      ++report_.cv_predictions;
    }
    P_ = F * P_ * F.transpose();
    P_.diagonal() += q;
  }

  // One epoch's measurements (and the start / yaw initialisation around them).
  void Step(const rf::RangeEpoch& epoch, const vo::VoFeatures* delta) {
    std::vector<Eigen::Vector3d> offsets;
    for (const UwbRange& range : epoch.ranges) {
      const double ago_s = NsToSeconds(range.t_ns - epoch.t_ns);
      offsets.emplace_back(u_w_.x() * ago_s, u_w_.y() * ago_s, 0.0);
    }
    std::vector<rf::AnchorReading> readings = rf::BuildAnchorReadings(recording_, epoch, offsets);
    if (options_.select) rf::AnnotateReadings(&readings, multilateration_, options_.wall_map);

    const bool need_fix = phase_ != Phase::kTracking || options_.update == EkfUpdate::kFix;
    std::vector<int> selected;
    rf::RfFeatures fix;
    if (need_fix) {
      fix = rf::ComputeRfFeatures(epoch.t_ns, agent_, readings, options_.select, multilateration_);
      for (const rf::RfAnchorFeature& anchor : fix.anchors) selected.push_back(anchor.reading);
      if (!fix.ok()) ++report_.fixes_failed;
      if (fix.ok() && !multilateration_.tag_height_m) multilateration_.tag_height_m = fix.z_u;
    } else if (options_.select) {
      selected = options_.select(readings);
    } else {
      selected.resize(readings.size());
      std::iota(selected.begin(), selected.end(), 0);
    }

    if (!has_vo_) {  // the constant-speed model's noise: the agent's acceleration
      const rf::RfFeatures own = need_fix
                                     ? fix
                                     : rf::ComputeRfFeatures(epoch.t_ns, agent_, readings,
                                                             options_.select, multilateration_);
      if (own.ok()) acceleration_.Add(epoch.t_ns, Eigen::Vector2d(own.x_u, own.y_u));
    }
    if (phase_ == Phase::kWaiting) {
      if (fix.ok()) Start(epoch.t_ns, fix);
      return;
    }
    int tried = 0, accepted = 0;
    if (options_.update == EkfUpdate::kRanges) {
      for (int i : selected) {
        ++tried;
        if (UpdateRange(readings[i].range)) ++accepted;
      }
    } else if (fix.ok()) {
      ++tried;
      if (UpdateFix(fix)) ++accepted;
    }
    if (phase_ == Phase::kYawUnknown) {
      if (fix.ok()) {
        samples_.push_back({epoch.t_ns, Eigen::Vector2d(fix.x_u, fix.y_u), q_vo_, chain_});
        if (samples_.size() > kMaxInitSamples) samples_.pop_front();  // a long standing start
      }
      TryInitialiseYaw(epoch.t_ns, delta);
      return;
    }
    rejected_run_ = tried > 0 && accepted == 0 ? rejected_run_ + 1 : 0;
    if (rejected_run_ >= options_.max_rejected_epochs) {
      ++report_.restarts;
      Restart();
    }
  }

  void Start(int64_t t_ns, const rf::RfFeatures& fix) {
    s_ << fix.x_u, fix.y_u, 0.0, 0.0;
    P_.setZero();
    P_.topLeftCorner<2, 2>() = fix.cov_xy;
    P_(kX, kX) += kMinPositionVar;
    P_(kY, kY) += kMinPositionVar;
    P_(kYaw, kYaw) = kPi * kPi;
    P_(kV, kV) = options_.init_speed_sigma * options_.init_speed_sigma;
    u_w_.setZero();
    phase_ = Phase::kYawUnknown;
    samples_.clear();
    BreakChain();
    samples_.push_back({t_ns, Eigen::Vector2d(fix.x_u, fix.y_u), q_vo_, chain_});
  }

  void Restart() {
    phase_ = Phase::kWaiting;
    rejected_run_ = 0;
    samples_.clear();
  }

  // The VO path since the chain's start, in the body frame at its start.
  void ChainVo(const vo::VoFeatures& delta) {
    q_vo_ += Rot(theta_vo_) * Eigen::Vector2d(delta.dx, delta.dy);
    theta_vo_ = vo::WrapAngle(theta_vo_ + delta.dyaw);
    last_vo_speed_ = delta.r_m / std::max(1e-9, NsToSeconds(delta.t1_ns - delta.t0_ns));
  }
  void BreakChain() {
    ++chain_;
    q_vo_.setZero();
    theta_vo_ = 0.0;
  }

  void TryInitialiseYaw(int64_t t_ns, const vo::VoFeatures* delta) {
    // Fixes older than the window are only kept while on the current VO chain.
    while (!samples_.empty() && samples_.front().chain != chain_ &&
           NsToSeconds(t_ns - samples_.front().t_ns) > options_.init_window_s) {
      samples_.pop_front();
    }
    std::vector<const InitSample*> chain;
    for (const InitSample& sample : samples_) {
      if (sample.chain == chain_) chain.push_back(&sample);
    }
    const int min_fixes = options_.init_min_fixes;
    double moved = 0.0;  // how far the VO path got from the first kept fix
    for (const InitSample* sample : chain) {
      moved = std::max(moved, (sample->q_vo - chain.front()->q_vo).norm());
    }
    if (delta != nullptr && static_cast<int>(chain.size()) >= min_fixes &&
        moved >= options_.init_min_path_m && chain.back()->t_ns == t_ns) {
      InitialiseFromVo(chain);
      return;
    }
    if (delta != nullptr) return;  // VO is running: wait for its path
    std::vector<const InitSample*> window;
    for (const InitSample& sample : samples_) {
      if (NsToSeconds(t_ns - sample.t_ns) <= options_.init_window_s) window.push_back(&sample);
    }
    if (static_cast<int>(window.size()) < min_fixes || window.back()->t_ns != t_ns) return;
    if ((window.back()->p_fix - window.front()->p_fix).norm() < options_.init_min_path_m) return;
    InitialiseFromMotion(window, t_ns);
  }

  void SetYawState(double yaw, double var_yaw) {
    s_(kYaw) = vo::WrapAngle(yaw);
    P_.row(kYaw).setZero();
    P_.col(kYaw).setZero();
    const double floor = options_.init_min_yaw_sigma * options_.init_min_yaw_sigma;
    P_(kYaw, kYaw) = std::max(var_yaw, floor);
    phase_ = Phase::kTracking;
    rejected_run_ = 0;
    samples_.clear();
    ++report_.yaw_initialised;
  }

  // Rotation fit p_i - p_mean = R(yaw0) (q_i - q_mean) of the VO path onto the fixes.
  void InitialiseFromVo(const std::vector<const InitSample*>& chain) {
    const double n = static_cast<double>(chain.size());
    Eigen::Vector2d p_mean = Eigen::Vector2d::Zero(), q_mean = Eigen::Vector2d::Zero();
    for (const InitSample* sample : chain) {
      p_mean += sample->p_fix / n;
      q_mean += sample->q_vo / n;
    }
    double dot = 0.0, cross = 0.0, spread = 0.0;
    for (const InitSample* sample : chain) {
      const Eigen::Vector2d p = sample->p_fix - p_mean, q = sample->q_vo - q_mean;
      dot += q.dot(p);
      cross += q.x() * p.y() - q.y() * p.x();
      spread += q.squaredNorm();
    }
    if (!(spread > 0.0)) return;
    const double yaw0 = std::atan2(cross, dot);
    double residual = 0.0;
    for (const InitSample* sample : chain) {
      residual += (sample->p_fix - p_mean - Rot(yaw0) * (sample->q_vo - q_mean)).squaredNorm();
    }
    const double sigma2 = residual / std::max(1.0, 2.0 * n - 3.0);
    const double var_yaw =
        std::max(sigma2 / spread, options_.init_min_yaw_sigma * options_.init_min_yaw_sigma);
    const Eigen::Vector2d lever = chain.back()->q_vo - q_mean;
    const Eigen::Vector2d J = DRot(yaw0) * lever;  // d p_now / d yaw0
    s_.head<2>() = p_mean + Rot(yaw0) * lever;
    s_(kV) = last_vo_speed_;
    P_.setZero();
    P_.topLeftCorner<2, 2>() =
        Eigen::Matrix2d::Identity() * (sigma2 / n + kMinPositionVar) + var_yaw * J * J.transpose();
    P_(kV, kV) = options_.speed_sigma * options_.speed_sigma;
    SetYawState(yaw0 + theta_vo_, var_yaw);
    P_.block<2, 1>(0, kYaw) = J * P_(kYaw, kYaw);
    P_.block<1, 2>(kYaw, 0) = P_.block<2, 1>(0, kYaw).transpose();
  }

  // Straight-line fit p(t) = p_mean + w (t - t_mean) over the window's fixes.
  void InitialiseFromMotion(const std::vector<const InitSample*>& window, int64_t t_ns) {
    const double n = static_cast<double>(window.size());
    const int64_t t_ref = window.front()->t_ns;
    double t_mean = 0.0;
    Eigen::Vector2d p_mean = Eigen::Vector2d::Zero();
    for (const InitSample* sample : window) {
      t_mean += NsToSeconds(sample->t_ns - t_ref) / n;
      p_mean += sample->p_fix / n;
    }
    double stt = 0.0;
    Eigen::Vector2d stp = Eigen::Vector2d::Zero();
    for (const InitSample* sample : window) {
      const double dt = NsToSeconds(sample->t_ns - t_ref) - t_mean;
      stt += dt * dt;
      stp += dt * (sample->p_fix - p_mean);
    }
    if (!(stt > 0.0)) return;
    const Eigen::Vector2d w = stp / stt;
    if (!(w.norm() > 0.0)) return;
    double residual = 0.0;
    for (const InitSample* sample : window) {
      const double dt = NsToSeconds(sample->t_ns - t_ref) - t_mean;
      residual += (sample->p_fix - p_mean - w * dt).squaredNorm();
    }
    const double sigma2 = residual / std::max(1.0, 2.0 * n - 4.0);
    const double var_w = sigma2 / stt;
    const double now = NsToSeconds(t_ns - t_ref) - t_mean;
    s_.head<2>() = p_mean + w * now;
    s_(kV) = w.norm();
    P_.setZero();
    P_.topLeftCorner<2, 2>() =
        Eigen::Matrix2d::Identity() * (sigma2 / n + var_w * now * now + kMinPositionVar);
    P_(kV, kV) = var_w + options_.speed_sigma * options_.speed_sigma;
    SetYawState(std::atan2(w.y(), w.x()), var_w / w.squaredNorm());
  }

  Eigen::Vector2d TagXy() const { return s_.head<2>() + Rot(s_(kYaw)) * lever_; }
  bool YawKnown() const { return phase_ == Phase::kTracking; }

  // Kalman update with innovation nu, Jacobian H (m x 4), noise R; false when gated.
  template <int M>
  bool Update(const Eigen::Matrix<double, M, 1>& nu,
              const Eigen::Matrix<double, M, 4>& H,
              const Eigen::Matrix<double, M, M>& R,
              double gate_chi2) {
    const Eigen::Matrix<double, M, M> S = H * P_ * H.transpose() + R;
    const Eigen::LDLT<Eigen::Matrix<double, M, M>> ldlt(S);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0.0)) return false;
    const double nis = nu.dot(ldlt.solve(nu));
    if (!(nis <= gate_chi2)) return false;
    const Eigen::Matrix<double, 4, M> K = ldlt.solve(H * P_).transpose();
    s_ += K * nu;
    s_(kYaw) = vo::WrapAngle(s_(kYaw));
    const Mat4 A = Mat4::Identity() - K * H;
    P_ = A * P_ * A.transpose() + K * R * K.transpose();
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    return true;
  }

  bool UpdateRange(const rf::RangeObs& range) {
    const Eigen::Vector2d tag = TagXy() + range.offset_w.head<2>();
    const Eigen::Vector2d e = tag - range.p_w_anchor.head<2>();
    const double dz =
        multilateration_.tag_height_m.value_or(range.p_w_anchor.z()) - range.p_w_anchor.z();
    const double h = std::sqrt(e.squaredNorm() + dz * dz);
    if (h < kMinRangeM) return false;
    Eigen::Matrix<double, 1, 4> H = Eigen::Matrix<double, 1, 4>::Zero();
    H(0, kX) = e.x() / h;
    H(0, kY) = e.y() / h;
    if (YawKnown()) H(0, kYaw) = e.dot(DRot(s_(kYaw)) * lever_) / h;
    if (options_.range_noise_window > 0) LearnRangeNoise(range.range_m - h, H * P_ * H.transpose());
    const Eigen::Matrix<double, 1, 1> nu(range.range_m - h - range_bias_m_);
    const Eigen::Matrix<double, 1, 1> R(range_sigma_m_ * range_sigma_m_);
    const bool ok = Update<1>(nu, H, R, options_.range_gate_chi2);
    ++(ok ? report_.ranges_used : report_.ranges_gated);
    return ok;
  }

  // range_noise_window: the innovation and its predicted variance of a range update
  // tried, and every kRefitEvery of them the noise from the newest ones (EkfOptions).
  void LearnRangeNoise(double nu, double predicted_var) {
    constexpr int kRefitEvery = 25;
    const size_t window = static_cast<size_t>(options_.range_noise_window);
    innovations_.emplace_back(nu, predicted_var);
    while (innovations_.size() > window) innovations_.pop_front();
    if (++since_refit_ < kRefitEvery || innovations_.size() < window / 2) return;
    since_refit_ = 0;
    std::vector<double> nus, vars;
    for (const auto& [n, v] : innovations_) {
      nus.push_back(n);
      vars.push_back(v);
    }
    const auto [bias, spread] = graph::RobustCentre(nus);
    const double predicted = graph::RobustCentre(vars).first;
    const double most = 10.0 * options_.range_sigma_m;
    range_bias_m_ = std::clamp(bias, -most, most);
    range_sigma_m_ =
        std::clamp(std::sqrt(std::max(spread * spread - predicted, 0.0)), kMinRangeSigmaM, most);
    report_.range_noise[agent_] = {range_bias_m_, range_sigma_m_};
  }

  bool UpdateFix(const rf::RfFeatures& fix) {
    const Eigen::Matrix<double, 2, 1> nu = Eigen::Vector2d(fix.x_u, fix.y_u) - TagXy();
    Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
    H.leftCols<2>().setIdentity();
    if (YawKnown()) H.col(kYaw) = DRot(s_(kYaw)) * lever_;
    const Eigen::Matrix2d R =
        fix.cov_xy + kMinPositionVar * Eigen::Matrix2d::Identity();  // never singular
    const bool ok = Update<2>(nu, H, R, options_.fix_gate_chi2);
    ++(ok ? report_.fixes_used : report_.fixes_gated);
    return ok;
  }

  const Recording& recording_;
  const std::string agent_;
  const EkfOptions& options_;
  EkfReport& report_;
  rf::MultilaterationOptions multilateration_;
  Eigen::Vector2d lever_ = Eigen::Vector2d::Zero();
  bool has_vo_ = false;
  // Without VO: the agent's white-noise acceleration from its fixes, as the graph's
  // constant-velocity prior estimates it (graph/acceleration_estimate.hpp).
  graph::AccelerationEstimator acceleration_;

  Phase phase_ = Phase::kWaiting;
  Vec4 s_ = Vec4::Zero();
  Mat4 P_ = Mat4::Identity();
  Eigen::Vector2d u_w_ = Eigen::Vector2d::Zero();  // world velocity of the last prediction
  // The range noise in use: range_sigma_m and no bias, or estimated (LearnRangeNoise).
  double range_bias_m_ = 0.0;
  double range_sigma_m_ = 0.0;
  std::deque<std::pair<double, double>> innovations_;  // (nu, H P H^T), newest last
  int since_refit_ = 0;
  int rejected_run_ = 0;

  // Yaw initialisation.
  std::deque<InitSample> samples_;
  int chain_ = 0;
  Eigen::Vector2d q_vo_ = Eigen::Vector2d::Zero();
  double theta_vo_ = 0.0, last_vo_speed_ = 0.0;
};

}  // namespace

Trajectories Ekf(const Recording& recording, const EkfOptions& options, EkfReport* report) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  if (recording.uwb.empty()) throw DataError("ekf: the recording has no uwb.csv ranges");
  EkfReport local;
  EkfReport& out_report = report ? *report : local;
  out_report = EkfReport{};
  Trajectories out;
  for (const std::string& agent : recording.Agents()) {
    bool has_uwb = false;
    for (const UwbRange& range : recording.uwb) {
      if (range.agent == agent) {
        has_uwb = true;
        break;
      }
    }
    if (!has_uwb) continue;
    out[agent] = AgentFilter(recording, agent, options, &out_report).Run();
  }
  LOG(INFO) << "ekf (" << ToString(options.update) << "): " << out_report.points << " points, "
            << out_report.ranges_used << " ranges / " << out_report.fixes_used << " fixes used, "
            << out_report.ranges_gated + out_report.fixes_gated << " gated, "
            << out_report.ranges_superseded << " superseded, " << out_report.restarts
            << " restarts; " << out_report.vo_predictions << " VO / " << out_report.cv_predictions
            << " constant-speed predictions, " << out_report.yaw_initialised
            << " yaw initialisations";
  return out;
}

}  // namespace rovar::baselines
