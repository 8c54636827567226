#include <memory>

#include "rovar/trackers/tracker.hpp"
#include "rovar/trackers/vo_tracker.hpp"

namespace rovar {

void RegisterBuiltinTrackers() {
  static const bool registered = [] {
    TrackerRegistry& registry = TrackerRegistry::Instance();
    // One line per tracker, in the order the result tables list them.
    registry.Register("vo", "visual odometry alone, SE(2)-aligned to GT at the start",
                      [] { return std::make_unique<VoTracker>(); });
    return true;
  }();
  (void)registered;
}

}  // namespace rovar
