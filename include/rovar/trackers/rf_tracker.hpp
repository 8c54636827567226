#pragma once
// `rf`: UWB alone, the paper's RF baseline (rovar::baselines::RfOnly): anchor selection
// by the trained classifier chain when a model is given, else all anchors heard, then
// geometry-constrained multilateration per epoch.

#include <optional>
#include <string>

#include "rovar/baselines/rf_only.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar {

class RfTracker : public Tracker {
 public:
  // Config keys: "selector" (anchor-selector model file; empty or absent: all anchors).
  explicit RfTracker(const TrackerConfig& config = {});
  std::string Name() const override { return "rf"; }
  Trajectories Track(const Recording& recording) override;

 private:
  std::optional<rf::AnchorSelector> selector_;
};

// Throws DataError naming the first key of `config` not in `known`.
void CheckTrackerConfig(const std::string& tracker,
                        const TrackerConfig& config,
                        const std::vector<std::string>& known);

}  // namespace rovar
