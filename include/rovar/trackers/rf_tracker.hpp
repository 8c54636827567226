#pragma once
// `rf`: UWB alone, the paper's RF baseline (rovar::baselines::RfOnly): anchor selection
// by the trained classifier chain when a model is given, else all anchors heard, then
// geometry-constrained multilateration per epoch.

#include <memory>
#include <optional>
#include <string>

#include "rovar/baselines/rf_only.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar {

class RfTracker : public Tracker {
 public:
  // Config keys: "selector" (anchor-selector model file; empty or absent: all anchors),
  // "map" (an environment YAML: its walls, built into an OctoMap, give the selector's
  // ray-cast wall counts; needs "selector").
  explicit RfTracker(const TrackerConfig& config = {});
  ~RfTracker() override;
  std::string Name() const override { return "rf"; }
  Trajectories Track(const Recording& recording) override;

 private:
  std::optional<rf::AnchorSelector> selector_;
  std::unique_ptr<sim::WallMap> map_;
};

// Throws DataError naming the first key of `config` not in `known`.
void CheckTrackerConfig(const std::string& tracker,
                        const TrackerConfig& config,
                        const std::vector<std::string>& known);

}  // namespace rovar
