#pragma once
// `rf`: UWB alone, the paper's RF baseline (rovar::baselines::RfOnly): anchor selection
// by the trained classifier chain when a model is given, else all anchors heard, then
// geometry-constrained multilateration per epoch.

#include <memory>
#include <optional>
#include <string>

#include "rovar/baselines/rf_only.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/rf/epochs.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar {

// The anchor selection a tracker takes from its config (rf, ekf): "selector" (an
// anchor-selector model file; empty or absent: all anchors) and "map" (an environment
// YAML: its walls, built into an OctoMap, give the selector's ray-cast wall counts; needs
// "selector").
class TrackerAnchorSelection {
 public:
  TrackerAnchorSelection();
  ~TrackerAnchorSelection();
  TrackerAnchorSelection(const TrackerAnchorSelection&) = delete;
  TrackerAnchorSelection& operator=(const TrackerAnchorSelection&) = delete;

  // Loads the "selector" and "map" keys of `config` (other keys are left alone); throws
  // DataError naming `tracker` on a bad combination or file.
  void Load(const std::string& tracker, const TrackerConfig& config);
  // The selection function (empty: all anchors); it refers to this object.
  rf::AnchorSelectionFn Select() const;
  const sim::WallMap* map() const { return map_.get(); }
  bool has_selector() const { return selector_.has_value(); }

 private:
  std::optional<rf::AnchorSelector> selector_;
  std::unique_ptr<sim::WallMap> map_;
};

// The "epoch_span_s" key of `config` (rf, ekf, rovar-graph) into epochs->max_span_s,
// exactly (follow_rate off): ranges within that many seconds of an epoch's first range
// form one fix. Absent: left as it is, so the span follows the recording's epoch rate
// (rf::EpochOptions: 0.1 s, or one epoch interval where that is longer, as for libRSF's
// round-robin over 4 anchors at 2 epochs a second). Throws DataError naming `tracker` unless it is
// a number in (0, 10].
void ApplyEpochSpan(const std::string& tracker,
                    const TrackerConfig& config,
                    rf::EpochOptions* epochs);

class RfTracker : public Tracker {
 public:
  // Config keys: "selector" and "map" (TrackerAnchorSelection), "epoch_span_s"
  // (ApplyEpochSpan).
  explicit RfTracker(const TrackerConfig& config = {});
  ~RfTracker() override;
  std::string Name() const override { return "rf"; }
  Trajectories Track(const Recording& recording) override;

 private:
  TrackerAnchorSelection selection_;
  rf::EpochOptions epochs_;
};

// Throws DataError naming the first key of `config` not in `known`.
void CheckTrackerConfig(const std::string& tracker,
                        const TrackerConfig& config,
                        const std::vector<std::string>& known);

}  // namespace rovar
