#include "rovar/rf/rf_features.hpp"

#include <glog/logging.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <numeric>

#include "rovar/error.hpp"
#include "rovar/sim/wall_map.hpp"

namespace rovar::rf {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::vector<int> AllIndices(size_t n) {
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  return all;
}

}  // namespace

AnchorSelectionFn SelectAllAnchors() {
  return [](const std::vector<AnchorReading>& readings) { return AllIndices(readings.size()); };
}

AnchorSelectionFn SelectBestKByGt(const Eigen::Vector2d& p_w_true,
                                  int k,
                                  const MultilaterationOptions& options) {
  CHECK_GE(k, 1) << "SelectBestKByGt: k must be >= 1";
  return [p_w_true, k, options](const std::vector<AnchorReading>& readings) {
    const int n = static_cast<int>(readings.size());
    if (n <= k) return AllIndices(readings.size());
    // Every k-subset in lexicographic order: `pick` is a bit mask with k ones.
    std::vector<bool> pick(n, false);
    std::fill(pick.begin(), pick.begin() + k, true);
    std::vector<int> best;
    double best_error = std::numeric_limits<double>::infinity();
    std::vector<RangeObs> ranges(k);
    std::vector<int> subset(k);
    do {
      for (int i = 0, j = 0; i < n; ++i) {
        if (pick[i]) {
          subset[j] = i;
          ranges[j++] = readings[i].range;
        }
      }
      const MultilaterationResult fix = Multilaterate(ranges, options);
      if (!fix.ok()) continue;
      const double error = (fix.p_w_tag.head<2>() - p_w_true).norm();
      if (error < best_error) {
        best_error = error;
        best = subset;
      }
    } while (std::prev_permutation(pick.begin(), pick.end()));
    if (best.empty()) {
      best.resize(k);
      std::iota(best.begin(), best.end(), 0);
    }
    return best;
  };
}

std::vector<AnchorReading> BuildAnchorReadings(const Recording& recording,
                                               const RangeEpoch& epoch,
                                               const std::vector<Eigen::Vector3d>& offsets_w) {
  CHECK(offsets_w.empty() || offsets_w.size() == epoch.ranges.size())
      << "BuildAnchorReadings: " << offsets_w.size() << " offsets for " << epoch.ranges.size()
      << " ranges";
  std::vector<AnchorReading> readings;
  readings.reserve(epoch.ranges.size());
  for (size_t i = 0; i < epoch.ranges.size(); ++i) {
    const UwbRange& r = epoch.ranges[i];
    const Anchor* anchor = recording.FindAnchor(r.anchor);
    if (anchor == nullptr) {
      throw DataError("uwb.csv", 0, 0, "anchor",
                      "range of agent '" + r.agent +
                          "' at t = " + std::to_string(NsToSeconds(r.t_ns)) + " s names anchor '" +
                          r.anchor + "', which anchors.csv does not list");
    }
    AnchorReading reading;
    reading.range.anchor = r.anchor;
    reading.range.p_w_anchor = anchor->p_w_anchor;
    reading.range.range_m = r.range_m;
    if (!offsets_w.empty()) reading.range.offset_w = offsets_w[i];
    reading.range.dt_ns = r.t_ns - epoch.t_ns;
    reading.rx_power_dbm = r.rx_power_dbm;
    reading.fp_power_dbm = r.fp_power_dbm;
    readings.push_back(std::move(reading));
  }
  return readings;
}

MultilaterationResult AnnotateReadings(std::vector<AnchorReading>* readings,
                                       const MultilaterationOptions& options,
                                       const sim::WallMap* wall_map) {
  CHECK(readings != nullptr);
  constexpr double kMaxLeverage = 0.95;
  std::vector<RangeObs> ranges;
  ranges.reserve(readings->size());
  for (AnchorReading& r : *readings) {
    r.annotated = true;
    r.fit_residual_m.reset();
    r.loo_residual_m.reset();
    r.leverage.reset();
    r.walls_predicted.reset();
    ranges.push_back(r.range);
  }
  MultilaterationResult fix = Multilaterate(ranges, options);
  if (!fix.ok()) return fix;
  const int dim = fix.z_estimated ? 3 : 2;
  const int n = static_cast<int>(readings->size());
  Eigen::MatrixXd jacobian(n, dim);
  Eigen::VectorXd weight(n);
  for (int i = 0; i < n; ++i) {
    const RangeObs& r = ranges[i];
    const Eigen::Vector3d d = fix.p_w_tag + r.offset_w - r.p_w_anchor;
    const double norm = d.norm();
    jacobian.row(i).setZero();
    if (norm > 1e-9) jacobian.row(i) = (d / norm).head(dim).transpose();
    const double sigma = r.sigma_m > 0.0 ? r.sigma_m : options.range_sigma_m;
    weight(i) = 1.0 / (sigma * sigma);
  }
  const Eigen::MatrixXd normal = jacobian.transpose() * weight.asDiagonal() * jacobian;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normal);
  const bool invertible = eigen.info() == Eigen::Success &&
                          eigen.eigenvalues().minCoeff() > 1e-9 * eigen.eigenvalues().maxCoeff();
  const Eigen::MatrixXd normal_inverse =
      invertible
          ? Eigen::MatrixXd(eigen.eigenvectors() * eigen.eigenvalues().cwiseInverse().asDiagonal() *
                            eigen.eigenvectors().transpose())
          : Eigen::MatrixXd::Zero(dim, dim);
  for (int i = 0; i < n; ++i) {
    AnchorReading& r = (*readings)[i];
    r.fit_residual_m = fix.residuals_m[i];
    if (invertible) {
      const Eigen::VectorXd j = jacobian.row(i).transpose();
      const double h = std::clamp(weight(i) * j.dot(normal_inverse * j), 0.0, 1.0);
      r.leverage = h;
      if (h <= kMaxLeverage) r.loo_residual_m = fix.residuals_m[i] / (1.0 - h);
    }
    if (wall_map != nullptr) {
      const Eigen::Vector3d p_w_at_range = fix.p_w_tag + r.range.offset_w;
      r.walls_predicted = wall_map->Link(p_w_at_range, r.range.p_w_anchor).walls_crossed;
    }
  }
  return fix;
}

RfFeatures ComputeRfFeatures(int64_t t_ns,
                             const std::string& agent,
                             const std::vector<AnchorReading>& readings,
                             const AnchorSelectionFn& select,
                             const MultilaterationOptions& options,
                             const std::optional<Eigen::Vector3d>& initial,
                             MultilaterationResult* fix) {
  std::vector<int> selected = select ? select(readings) : AllIndices(readings.size());
  std::vector<bool> seen(readings.size(), false);
  for (int i : selected) {
    CHECK(i >= 0 && i < static_cast<int>(readings.size()))
        << "anchor selection returned index " << i << " for " << readings.size() << " readings";
    CHECK(!seen[i]) << "anchor selection returned index " << i << " twice";
    seen[i] = true;
  }
  std::stable_sort(selected.begin(), selected.end(), [&readings](int a, int b) {
    return readings[a].range.range_m < readings[b].range.range_m;
  });

  std::vector<RangeObs> ranges;
  ranges.reserve(selected.size());
  RfFeatures features;
  features.t_ns = t_ns;
  features.agent = agent;
  features.num_heard = static_cast<int>(readings.size());
  for (int i : selected) {
    const AnchorReading& reading = readings[i];
    ranges.push_back(reading.range);
    RfAnchorFeature anchor;
    anchor.anchor = reading.range.anchor;
    anchor.reading = i;
    anchor.range_m = reading.range.range_m;
    anchor.rx_power_dbm = reading.rx_power_dbm.value_or(kNan);
    anchor.fp_power_dbm = reading.fp_power_dbm.value_or(kNan);
    features.anchors.push_back(std::move(anchor));
  }

  MultilaterationResult result = Multilaterate(ranges, options, initial);
  features.status = result.status;
  features.x_u = result.p_w_tag.x();
  features.y_u = result.p_w_tag.y();
  features.z_u = result.p_w_tag.z();
  features.z_estimated = result.z_estimated;
  if (result.ok()) {
    features.cov_xy = result.cov_xy;
    features.residual_rms_m = result.residual_rms_m;
  }
  if (fix) *fix = std::move(result);
  return features;
}

}  // namespace rovar::rf
