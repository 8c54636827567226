#include "rovar/trackers/vo_tracker.hpp"

#include <glog/logging.h>

#include <utility>

namespace rovar {

VoTracker::VoTracker(baselines::VoOnlyOptions options) : options_(std::move(options)) {
  std::string error;
  CHECK(options_.IsValid(&error)) << error;
}

Trajectories VoTracker::Track(const Recording& recording) {
  return baselines::VoOnly(recording, options_);
}

}  // namespace rovar
