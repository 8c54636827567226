#pragma once
// `ekf`: the paper's EKF baseline (rovar::baselines::Ekf) as a registered tracker: UWB
// ranges (or the multilateration fix) and VO fused by an extended Kalman filter over
// x, y, yaw and speed.

#include <string>

#include "rovar/baselines/ekf.hpp"
#include "rovar/trackers/rf_tracker.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar {

class EkfTracker : public Tracker {
 public:
  // Config keys: "config" (an EKF YAML, baselines::LoadEkfOptions; absent or empty: the
  // built-in baselines::EkfOptions{} defaults. The library never looks for a file by
  // itself: `rovar track` / `rovar compare` pass the shipped config/trackers/ekf.yaml,
  // the values `rovar tune-ekf` found, unless --ekf-config names another), "selector" and
  // "map" (TrackerAnchorSelection, as for rf), "epoch_span_s" (ApplyEpochSpan, after the
  // YAML).
  explicit EkfTracker(const TrackerConfig& config = {});
  std::string Name() const override { return "ekf"; }
  Trajectories Track(const Recording& recording) override;
  const baselines::EkfOptions& options() const { return options_; }

 private:
  baselines::EkfOptions options_;
  TrackerAnchorSelection selection_;
};

}  // namespace rovar
