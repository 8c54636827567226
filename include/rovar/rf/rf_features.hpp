#pragma once
// The RF features of one epoch of one agent (DESIGN.md; the paper's Sec. 4.2.1): the
// multilateration fix (x_u, y_u) over the selected anchors with its covariance and
// residual (the paper's "optimization error"), and the range R_i and received power P_i
// of each selected anchor. ComputeRfFeatures is the one function every consumer uses
// (the rf baseline, the learned fusion), so the features are the same everywhere.
//
// World frame, metres; powers in dBm; times int64 ns.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rovar/recording.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/rf/epochs.hpp"
#include "rovar/rf/multilateration.hpp"

namespace rovar::sim {
class WallMap;
}  // namespace rovar::sim

namespace rovar::rf {

// Picks the anchors to multilaterate with: indices into the readings, distinct.
using AnchorSelectionFn = std::function<std::vector<int>(const std::vector<AnchorReading>&)>;

// Every anchor heard.
AnchorSelectionFn SelectAllAnchors();
// An AnchorSelector's choice (kept by reference: it must outlive the function).
inline AnchorSelectionFn SelectWith(const AnchorSelector& selector) {
  return
      [&selector](const std::vector<AnchorReading>& readings) { return selector.Select(readings); };
}
// The oracle (simulator tables, selector labels): among the K-subsets of the readings,
// the one whose successful fix is closest to the true tag position p_w_true in (x, y).
// All readings when at most k are heard; the first k when no subset gives a fix.
AnchorSelectionFn SelectBestKByGt(const Eigen::Vector2d& p_w_true,
                                  int k,
                                  const MultilaterationOptions& options);

// One selected anchor's features.
struct RfAnchorFeature {
  std::string anchor;
  int reading = -1;           // index into the epoch's readings
  double range_m = 0.0;       // R_i (after any bias correction the caller applied)
  double rx_power_dbm = 0.0;  // P_i, NaN when absent
  double fp_power_dbm = 0.0;  // first-path power, NaN when absent
};

struct RfFeatures {
  int64_t t_ns = 0;
  std::string agent;
  MultilaterationStatus status = MultilaterationStatus::kTooFewRanges;
  double x_u = 0.0, y_u = 0.0;  // the fix, world frame (meaningful when status is kOk)
  double z_u = 0.0;             // its height (fixed, or estimated when z_estimated)
  bool z_estimated = false;
  Eigen::Matrix2d cov_xy = Eigen::Matrix2d::Zero();  // m^2, zero unless kOk
  double residual_rms_m = 0.0;
  std::vector<RfAnchorFeature> anchors;  // the K selected, sorted by range (ascending)
  int num_heard = 0;                     // readings in the epoch

  bool ok() const { return status == MultilaterationStatus::kOk; }
};

// The readings of an epoch: one per range, in the epoch's order, with the anchor's
// position from the recording, offsets_w[i] (empty: zero) as the motion offset, the
// range's time from the epoch's (RangeObs::dt_ns) and the powers where present. Throws
// DataError for an anchor the recording does not list.
std::vector<AnchorReading> BuildAnchorReadings(const Recording& recording,
                                               const RangeEpoch& epoch,
                                               const std::vector<Eigen::Vector3d>& offsets_w = {});

// Fills the context features of the readings (AnchorReading::fit_residual_m and after)
// from one preliminary fix with every reading, and returns that fix. Per reading i, with
// J_i the gradient of |p + offset_i - anchor_i| over the fix's unknowns (x, y, and z when
// it was estimated) and w_i = 1 / sigma_i^2:
//   fit_residual_i = range_i - |fix + offset_i - anchor_i|
//   leverage_i     = w_i J_i (sum_j w_j J_j^T J_j)^-1 J_i^T  (the hat matrix diagonal)
//   loo_residual_i = fit_residual_i / (1 - leverage_i)   (the PRESS residual: the range's
//                    residual against the fix without it, to first order; unset when
//                    leverage_i > 0.95, i.e. the other ranges cannot check it)
//   walls_predicted_i = walls crossed by the ray from the fix to anchor_i in `wall_map`
//                    (only when a map is given).
// Every reading is marked annotated; the features stay unset when the fix fails.
MultilaterationResult AnnotateReadings(std::vector<AnchorReading>* readings,
                                       const MultilaterationOptions& options,
                                       const sim::WallMap* wall_map = nullptr);

// Multilaterates the readings chosen by `select` (empty function: all) and collects the
// features. A selection with an index out of range or repeated is a programmer error
// (CHECK). `fix`, when given, receives the full multilateration result (its residuals in
// the order of features.anchors).
RfFeatures ComputeRfFeatures(int64_t t_ns,
                             const std::string& agent,
                             const std::vector<AnchorReading>& readings,
                             const AnchorSelectionFn& select,
                             const MultilaterationOptions& options,
                             const std::optional<Eigen::Vector3d>& initial = std::nullopt,
                             MultilaterationResult* fix = nullptr);

}  // namespace rovar::rf
