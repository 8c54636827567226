#include <memory>

#include "rovar/trackers/ekf_tracker.hpp"
#include "rovar/trackers/graph_tracker.hpp"
#include "rovar/trackers/learned_trackers.hpp"
#include "rovar/trackers/rf_tracker.hpp"
#include "rovar/trackers/tracker.hpp"
#include "rovar/trackers/vo_tracker.hpp"

namespace rovar {

void RegisterBuiltinTrackers() {
  static const bool registered = [] {
    TrackerRegistry& registry = TrackerRegistry::Instance();
    // One line per tracker, in the order the result tables list them.
    registry.Register(
        "rf", "UWB alone: anchor selection + multilateration per epoch",
        [](const TrackerConfig& config) { return std::make_unique<RfTracker>(config); });
    registry.Register("vo", "visual odometry alone, SE(2)-aligned to GT at the start",
                      [](const TrackerConfig& config) {
                        CheckTrackerConfig("vo", config, {});
                        return std::make_unique<VoTracker>();
                      });
    registry.Register(
        "ekf", "the paper's EKF: VO predicts, UWB ranges (or the fix) update x, y, yaw, speed",
        [](const TrackerConfig& config) { return std::make_unique<EkfTracker>(config); });
    registry.Register(
        "rovar-graph", "UWB ranges + VO in the factor graph (window or batch), no learning",
        [](const TrackerConfig& config) { return std::make_unique<GraphTracker>(config); });
    registry.Register(
        "rovar-net", "the learned fusion alone: FusionNet's (x, y) (the paper's system)",
        [](const TrackerConfig& config) { return std::make_unique<RovarNetTracker>(config); });
    registry.Register("bb",
                      "the paper's black box: BlackBoxNet on raw ranges, powers and VO deltas",
                      [](const TrackerConfig& config) {
                        return std::make_unique<RovarNetTracker>(config, "bb");
                      });
    registry.Register(
        "rovar",
        "FusionNet + the window smoother: its attention weights the factors, its LSTM adds priors",
        [](const TrackerConfig& config) { return std::make_unique<GraphTracker>(config, true); });
    return true;
  }();
  (void)registered;
}

}  // namespace rovar
