// The 4-DoF frame fits of the ntuviral importer (src/io/import_ntuviral_frames.hpp).

#include "io/import_ntuviral_frames.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "io/csv.hpp"
#include "io/import_common.hpp"

namespace rovar::io::ntuviral {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHuberM = 0.5;

double RobustCost(const std::vector<RangeObs>& obs, const Rigid4& T) {
  double cost = 0.0;
  for (const RangeObs& o : obs) {
    const double e = std::abs(o.r - (T(o.q) - o.a).norm());
    cost += e <= kHuberM ? 0.5 * e * e : kHuberM * (e - 0.5 * kHuberM);
  }
  return cost;
}

// Huber-robust Levenberg-Marquardt over (yaw, t) of r ~ |Rz(yaw) q + t - a|.
Rigid4 RefineRanges(const std::vector<RangeObs>& obs, Rigid4 T, int iterations) {
  double lambda = 1e-3;
  double cost = RobustCost(obs, T);
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    const double c = std::cos(T.yaw), s = std::sin(T.yaw);
    for (const RangeObs& o : obs) {
      const Eigen::Vector3d u = T(o.q) - o.a;
      const double norm = u.norm();
      if (norm < 1e-6) continue;
      const double e = o.r - norm;
      const double w = std::abs(e) <= kHuberM ? 1.0 : kHuberM / std::abs(e);
      const Eigen::Vector3d dq(-s * o.q.x() - c * o.q.y(), c * o.q.x() - s * o.q.y(), 0.0);
      Eigen::Vector4d J;
      J << -u.dot(dq) / norm, -u / norm;
      H += w * J * J.transpose();
      g += w * J * e;
    }
    Eigen::Matrix4d A = H;
    A.diagonal() *= 1.0 + lambda;
    const Eigen::Vector4d dx = A.ldlt().solve(-g);
    if (!dx.allFinite()) break;
    Rigid4 next{T.yaw + dx(0), T.t + dx.tail<3>()};
    const double next_cost = RobustCost(obs, next);
    if (next_cost < cost) {
      T = next;
      cost = next_cost;
      lambda = std::max(lambda / 3.0, 1e-9);
      if (dx.norm() < 1e-7) break;
    } else {
      lambda *= 5.0;
      if (lambda > 1e8) break;
    }
  }
  T.yaw = std::remainder(T.yaw, 2.0 * kPi);
  return T;
}

}  // namespace

std::string Rigid4::Describe() const {
  return "yaw " + FormatFixed(yaw * 180.0 / kPi, 3) + " deg, t (" + FormatFixed(t.x(), 3) + ", " +
         FormatFixed(t.y(), 3) + ", " + FormatFixed(t.z(), 3) + ") m";
}

// Closed-form 4-DoF least squares: dst ~ Rz(yaw) src + t.
Rigid4 FitPoints(const std::vector<Eigen::Vector3d>& src,
                 const std::vector<Eigen::Vector3d>& dst,
                 PointFitStats* stats) {
  const int n = static_cast<int>(src.size());
  Eigen::Vector3d ms = Eigen::Vector3d::Zero(), md = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) ms += src[i], md += dst[i];
  ms /= n;
  md /= n;
  double c = 0.0, s = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d a = src[i] - ms, b = dst[i] - md;
    c += a.x() * b.x() + a.y() * b.y();
    s += a.x() * b.y() - a.y() * b.x();
  }
  Rigid4 T;
  T.yaw = std::atan2(s, c);
  T.t = md - T.R() * ms;
  double sxy = 0.0, sz = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d e = T(src[i]) - dst[i];
    sxy += e.head<2>().squaredNorm();
    sz += e.z() * e.z();
  }
  *stats = {n, std::sqrt(sxy / n), std::sqrt(sz / n)};
  return T;
}

Rigid4 FitRanges(const std::vector<RangeObs>& obs, double* mad) {
  std::vector<RangeObs> sub;
  const size_t step = std::max<size_t>(1, obs.size() / 4000);
  for (size_t i = 0; i < obs.size(); i += step) sub.push_back(obs[i]);
  Eigen::Vector3d mq = Eigen::Vector3d::Zero(), ma = Eigen::Vector3d::Zero();
  for (const RangeObs& o : sub) mq += o.q, ma += o.a;
  mq /= static_cast<double>(sub.size());
  ma /= static_cast<double>(sub.size());
  Rigid4 best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 36; ++k) {
    Rigid4 seed;
    seed.yaw = k * kPi / 18.0;
    seed.t = ma - seed.R() * mq;
    seed.t.z() = 0.0;
    const Rigid4 T = RefineRanges(sub, seed, 60);
    const double cost = RobustCost(sub, T);
    if (cost < best_cost) best_cost = cost, best = T;
  }
  best = RefineRanges(obs, best, 100);
  std::vector<double> residuals;
  for (const RangeObs& o : obs) residuals.push_back(o.r - (best(o.q) - o.a).norm());
  *mad = import::MedianAbsoluteDeviation(std::move(residuals));
  return best;
}

}  // namespace rovar::io::ntuviral
