#include "rovar/rf/multilateration.hpp"

// Geometry-constrained multilateration (see the header). Steps:
//  1. Keep the usable ranges (finite range >= 0, anchor, offset and sigma); the others
//     get a NaN residual and take no part.
//  2. Choose the mode: a 2-D fix with z fixed at the known tag height; or, when the
//     height is unknown, a 3-D fix with z bounded to [z_min_m, z_max_m] when there are
//     >= 4 ranges and the anchors' heights spread by >= min_anchor_z_spread_m; else a 2-D
//     fix at the middle of the bounds (z_estimated = false).
//  3. Check the planar geometry: the singular values of the centred 2xN matrix of the
//     anchors' (x, y) (less the offsets); a small ratio (collinear anchors) is reported
//     as kDegenerateGeometry rather than solved into a wild fix.
//  4. Start: linear least squares from the differences of the squared range equations
//     against the first usable range (2-D on the horizontal ranges at the fixed z, or
//     3-D); the centroid of the anchors when that system is ill-conditioned. An
//     `initial` given by the caller replaces this start.
//  5. Refine in Ceres (one AutoDiffCostFunction per range, DENSE_QR, silent), with z
//     and optional x/y bounds as box constraints.
//  6. Covariance (J^T W J)^-1 from the analytic Jacobian of the unwhitened residuals,
//     W = diag(1 / sigma_i^2); for 3-D the (x, y) marginal of the 3x3 inverse.
//
// Everything works on the effective anchor q_i = p_w_anchor_i - offset_i, since
// |p + offset_i - a_i| = |p - q_i|.

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace rovar::rf {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// Reciprocal condition number below which the linear start falls back to the centroid.
constexpr double kMinLinearRcond = 1e-8;

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// r = (|p + offset - a| - range) / sigma; p has kDim entries (x, y[, z]); in 2-D the
// tag's z is the constant z_fixed.
template <int kDim>
class RangeResidual {
 public:
  RangeResidual(const Eigen::Vector3d& q, double z_fixed, double range_m, double sigma_m)
      : q_(q), z_fixed_(z_fixed), range_m_(range_m), inv_sigma_(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* p, T* residual) const {
    const T dx = p[0] - q_.x();
    const T dy = p[1] - q_.y();
    T dz;
    if constexpr (kDim == 3) {
      dz = p[2] - q_.z();
    } else {
      dz = T(z_fixed_ - q_.z());
    }
    const T squared = dx * dx + dy * dy + dz * dz;
    if (squared < T(1e-18)) return false;  // |.| has no derivative at 0
    residual[0] = (ceres::sqrt(squared) - range_m_) * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& q,
                                     double z_fixed,
                                     double range_m,
                                     double sigma_m) {
    return new ceres::AutoDiffCostFunction<RangeResidual, 1, kDim>(
        new RangeResidual(q, z_fixed, range_m, sigma_m));
  }

 private:
  const Eigen::Vector3d q_;  // effective anchor: p_w_anchor - offset_w
  const double z_fixed_;
  const double range_m_;
  const double inv_sigma_;
};

struct UsedRange {
  int index;          // into the input
  Eigen::Vector3d q;  // effective anchor
  double range_m;
  double sigma_m;
};

// Linear least squares on the differences of squared range equations against the first
// range. dim 2: unknown (x, y), the tag at height z; dim 3: unknown (x, y, z). False when
// ill-conditioned.
bool LinearStart(const std::vector<UsedRange>& used, int dim, double z, Eigen::Vector3d* p) {
  const int n = static_cast<int>(used.size());
  Eigen::MatrixXd a(n - 1, dim);
  Eigen::VectorXd b(n - 1);
  const UsedRange& ref = used[0];
  auto rhs_term = [&](const UsedRange& u) {
    // |q|^2 - r^2 over the unknown coordinates (2-D: the horizontal range squared).
    if (dim == 3) return u.q.squaredNorm() - u.range_m * u.range_m;
    const double dz = z - u.q.z();
    return u.q.head<2>().squaredNorm() - (u.range_m * u.range_m - dz * dz);
  };
  const double ref_term = rhs_term(ref);
  for (int i = 1; i < n; ++i) {
    a.row(i - 1) = 2.0 * (used[i].q - ref.q).head(dim).transpose();
    b(i - 1) = rhs_term(used[i]) - ref_term;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  if (!(s(0) > 0.0) || s(dim - 1) < kMinLinearRcond * s(0)) return false;
  const Eigen::VectorXd x = svd.solve(b);
  if (!x.allFinite()) return false;
  p->head(dim) = x;
  if (dim == 2) p->z() = z;
  return true;
}

void Clamp(const MultilaterationOptions& options, bool bound_z, Eigen::Vector3d* p) {
  if (options.xy_min) p->head<2>() = p->head<2>().cwiseMax(*options.xy_min);
  if (options.xy_max) p->head<2>() = p->head<2>().cwiseMin(*options.xy_max);
  if (bound_z) p->z() = std::clamp(p->z(), options.z_min_m, options.z_max_m);
}

}  // namespace

const char* ToString(MultilaterationStatus status) {
  switch (status) {
    case MultilaterationStatus::kOk:
      return "ok";
    case MultilaterationStatus::kTooFewRanges:
      return "too_few_ranges";
    case MultilaterationStatus::kDegenerateGeometry:
      return "degenerate_geometry";
    case MultilaterationStatus::kNoConvergence:
      return "no_convergence";
  }
  return "unknown";
}

bool MultilaterationOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  auto finite = [](double v) { return std::isfinite(v); };
  if (tag_height_m && !finite(*tag_height_m)) {
    why << "tag_height_m must be finite when set";
  } else if (!finite(z_min_m) || !finite(z_max_m) || !(z_min_m <= z_max_m)) {
    why << "z_min_m <= z_max_m, both finite, required; got [" << z_min_m << ", " << z_max_m << "]";
  } else if (!finite(min_anchor_z_spread_m) || min_anchor_z_spread_m < 0.0) {
    why << "min_anchor_z_spread_m must be finite and >= 0, got " << min_anchor_z_spread_m;
  } else if (xy_min.has_value() != xy_max.has_value()) {
    why << "xy_min and xy_max must be given together";
  } else if (xy_min && (!xy_min->allFinite() || !xy_max->allFinite() ||
                        (xy_min->array() > xy_max->array()).any())) {
    why << "xy_min <= xy_max, finite, required";
  } else if (!finite(range_sigma_m) || !(range_sigma_m > 0.0)) {
    why << "range_sigma_m must be finite and > 0, got " << range_sigma_m;
  } else if (!finite(min_geometry_ratio) || min_geometry_ratio < 0.0 || min_geometry_ratio >= 1.0) {
    why << "min_geometry_ratio must be in [0, 1), got " << min_geometry_ratio;
  } else if (max_iterations < 1) {
    why << "max_iterations must be >= 1, got " << max_iterations;
  } else {
    return true;
  }
  if (error) *error = "MultilaterationOptions: " + why.str();
  return false;
}

MultilaterationResult Multilaterate(const std::vector<RangeObs>& ranges,
                                    const MultilaterationOptions& options,
                                    const std::optional<Eigen::Vector3d>& initial) {
  std::string error;
  CHECK(options.IsValid(&error)) << error;

  MultilaterationResult result;
  result.residuals_m.assign(ranges.size(), kNan);

  // 1. Usable ranges.
  std::vector<UsedRange> used;
  used.reserve(ranges.size());
  for (size_t i = 0; i < ranges.size(); ++i) {
    const RangeObs& r = ranges[i];
    const double sigma = r.sigma_m > 0.0 ? r.sigma_m : options.range_sigma_m;
    if (!std::isfinite(r.range_m) || r.range_m < 0.0 || !Finite(r.p_w_anchor) ||
        !Finite(r.offset_w) || !std::isfinite(sigma)) {
      continue;
    }
    used.push_back({static_cast<int>(i), r.p_w_anchor - r.offset_w, r.range_m, sigma});
  }
  const int n = static_cast<int>(used.size());
  result.num_ranges = n;

  // 2. Mode.
  const double z_mid = 0.5 * (options.z_min_m + options.z_max_m);
  double z_fixed = options.tag_height_m.value_or(z_mid);
  bool three_d = false;
  if (!options.tag_height_m && n >= 4) {
    double z_lo = used[0].q.z(), z_hi = used[0].q.z();
    for (const UsedRange& u : used) {
      z_lo = std::min(z_lo, u.q.z());
      z_hi = std::max(z_hi, u.q.z());
    }
    three_d = z_hi - z_lo >= options.min_anchor_z_spread_m;
  }

  // Centroid of the anchors: the fallback start, and what a failed fix reports.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const UsedRange& u : used) centroid += u.q;
  if (n > 0) centroid /= n;
  centroid.z() = z_fixed;
  result.p_w_tag = centroid;

  if (n < 3) {
    result.status = MultilaterationStatus::kTooFewRanges;
    return result;
  }

  // 3. Planar geometry: singular values of the centred 2xN matrix (square roots of the
  // eigenvalues of its scatter matrix).
  {
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    for (const UsedRange& u : used) {
      const Eigen::Vector2d d = u.q.head<2>() - centroid.head<2>();
      scatter += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter, Eigen::EigenvaluesOnly);
    const double l_min = std::max(eig.eigenvalues()(0), 0.0);
    const double l_max = eig.eigenvalues()(1);
    if (!(l_max > 0.0) || std::sqrt(l_min / l_max) < options.min_geometry_ratio) {
      result.status = MultilaterationStatus::kDegenerateGeometry;
      return result;
    }
  }

  // 4. Start.
  Eigen::Vector3d p = centroid;
  if (initial && initial->allFinite()) {
    p = *initial;
    if (!three_d) p.z() = z_fixed;
  } else if (!(three_d && LinearStart(used, 3, z_fixed, &p))) {
    if (!LinearStart(used, 2, z_fixed, &p)) p = centroid;
  }
  Clamp(options, three_d, &p);

  // 5. Refine.
  double params[3] = {p.x(), p.y(), p.z()};
  ceres::Problem problem;
  for (const UsedRange& u : used) {
    ceres::CostFunction* cost = three_d
                                    ? RangeResidual<3>::Create(u.q, z_fixed, u.range_m, u.sigma_m)
                                    : RangeResidual<2>::Create(u.q, z_fixed, u.range_m, u.sigma_m);
    problem.AddResidualBlock(cost, nullptr, params);
  }
  if (three_d) {
    problem.SetParameterLowerBound(params, 2, options.z_min_m);
    problem.SetParameterUpperBound(params, 2, options.z_max_m);
  }
  if (options.xy_min) {
    for (int k = 0; k < 2; ++k) {
      problem.SetParameterLowerBound(params, k, (*options.xy_min)(k));
      problem.SetParameterUpperBound(params, k, (*options.xy_max)(k));
    }
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.minimizer_progress_to_stdout = false;
  solver.logging_type = ceres::SILENT;
  solver.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;

  p = Eigen::Vector3d(params[0], params[1], three_d ? params[2] : z_fixed);
  result.p_w_tag = p;
  result.z_estimated = three_d;
  if (summary.termination_type != ceres::CONVERGENCE || !p.allFinite()) {
    result.status = MultilaterationStatus::kNoConvergence;
    return result;
  }

  // 6. Residuals and covariance. e_i = |p - q_i| - r_i, de_i/dp = (p - q_i)^T / |p - q_i|.
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  double sum_sq = 0.0;
  for (const UsedRange& u : used) {
    const Eigen::Vector3d d = p - u.q;
    const double norm = d.norm();
    const double e = norm - u.range_m;
    result.residuals_m[u.index] = -e;  // range - predicted
    sum_sq += e * e;
    if (norm < 1e-9) continue;  // no direction: contributes no information
    const Eigen::Vector3d j = d / norm;
    h.noalias() += j * j.transpose() / (u.sigma_m * u.sigma_m);
  }
  result.residual_rms_m = std::sqrt(sum_sq / n);
  bool invertible = false;
  if (three_d) {
    Eigen::Matrix3d h_inv;
    const double scale = h.trace() / 3.0;
    h.computeInverseWithCheck(h_inv, invertible, 1e-12 * scale * scale * scale);
    if (invertible) result.cov_xy = h_inv.topLeftCorner<2, 2>();
  } else {
    Eigen::Matrix2d h_inv;
    const Eigen::Matrix2d h2 = h.topLeftCorner<2, 2>();
    const double det = h2.determinant();
    invertible = det > 1e-12 * h2.trace() * h2.trace();
    if (invertible) result.cov_xy = h2.inverse();
  }
  if (!invertible || !result.cov_xy.allFinite()) {
    result.cov_xy.setZero();
    result.status = MultilaterationStatus::kDegenerateGeometry;
    return result;
  }
  result.status = MultilaterationStatus::kOk;
  return result;
}

}  // namespace rovar::rf
