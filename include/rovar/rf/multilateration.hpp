#pragma once
// Geometry-constrained least-squares multilateration (the paper's Sec. 4.2.1, after Hua
// et al. 2014): a linear least-squares start (differences of squared ranges), then a
// nonlinear refinement in Ceres of
//   sum_i ((|p + offset_i - p_w_anchor_i| - range_i) / sigma_i)^2
// over p = (x, y) with z fixed at the known tag height, or over p = (x, y, z) with z
// bounded to [z_min_m, z_max_m] when the height is unknown and the anchors' heights
// spread enough to observe it. Optional floor bounds constrain x and y.
//
// offset_i is the tag's displacement from the fix time to the time of range i (ranges
// arrive one anchor at a time; rf/epochs.hpp propagates the motion between them).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rovar::rf {

struct RangeObs {
  std::string anchor;
  Eigen::Vector3d p_w_anchor = Eigen::Vector3d::Zero();
  double range_m = 0.0;
  double sigma_m = 0.0;  // <= 0: MultilaterationOptions::range_sigma_m
  // p_w_tag(at range time) = p_w_tag(at fix time) + offset_w (world frame, metres).
  Eigen::Vector3d offset_w = Eigen::Vector3d::Zero();
  // The range's time minus the fix's (the epoch's) time, ns (<= 0: the epoch time is its
  // last range's); the factor graph places the range at its own time on its motion.
  int64_t dt_ns = 0;
};

enum class MultilaterationStatus {
  kOk,
  kTooFewRanges,        // fewer than 3 usable ranges (4 for a 3-D fix)
  kDegenerateGeometry,  // anchors (nearly) collinear in the plane: no unique fix
  kNoConvergence,       // the solver failed or the fix is not finite
};
const char* ToString(MultilaterationStatus status);

struct MultilaterationOptions {
  // Known tag height (world z): a 2-D fix. Unset: z is estimated within the bounds when
  // the anchors' heights spread by at least min_anchor_z_spread_m, else it is taken as
  // the middle of the bounds and reported as not estimated.
  std::optional<double> tag_height_m;
  double z_min_m = 0.0;
  double z_max_m = 3.0;
  double min_anchor_z_spread_m = 0.5;
  // Optional floor bounds for x and y (e.g. the environment's extent plus a margin).
  std::optional<Eigen::Vector2d> xy_min;
  std::optional<Eigen::Vector2d> xy_max;
  double range_sigma_m = 0.1;  // per-range sigma when RangeObs::sigma_m <= 0
  // The anchors' planar geometry is degenerate when the smaller singular value of the
  // centred anchor positions (x, y) is under this fraction of the larger one.
  double min_geometry_ratio = 0.05;
  // Ceres iterations; 25 left ~35% of the bounded 3-D fixes of RCV sequence 3 unconverged.
  int max_iterations = 100;

  bool IsValid(std::string* error) const;
};

struct MultilaterationResult {
  MultilaterationStatus status = MultilaterationStatus::kTooFewRanges;
  // The fix. Unless kOk: the anchors' centroid at the assumed height (kTooFewRanges,
  // kDegenerateGeometry: never a wild fix) or where the solver stopped (kNoConvergence).
  Eigen::Vector3d p_w_tag = Eigen::Vector3d::Zero();
  bool z_estimated = false;
  // Covariance of (x, y) from the Gauss-Newton normal equations at the solution, scaled
  // by the range sigmas (not by the residuals), m^2.
  Eigen::Matrix2d cov_xy = Eigen::Matrix2d::Zero();
  // The paper's "optimization error": RMS of the range residuals at the solution, m.
  double residual_rms_m = 0.0;
  std::vector<double> residuals_m;  // per range, in input order (range - predicted)
  int num_ranges = 0;
  int iterations = 0;

  bool ok() const { return status == MultilaterationStatus::kOk; }
};

MultilaterationResult Multilaterate(const std::vector<RangeObs>& ranges,
                                    const MultilaterationOptions& options,
                                    const std::optional<Eigen::Vector3d>& initial = std::nullopt);

}  // namespace rovar::rf
