#include "rovar/trackers/rf_tracker.hpp"

#include <glog/logging.h>

#include <algorithm>

#include "rovar/error.hpp"

namespace rovar {

void CheckTrackerConfig(const std::string& tracker,
                        const TrackerConfig& config,
                        const std::vector<std::string>& known) {
  for (const auto& [key, value] : config) {
    (void)value;
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw DataError("tracker " + tracker + ": unknown setting '" + key +
                      "' (known: " + (list.empty() ? "none" : list) + ")");
    }
  }
}

RfTracker::RfTracker(const TrackerConfig& config) {
  CheckTrackerConfig("rf", config, {"selector"});
  const auto it = config.find("selector");
  if (it != config.end() && !it->second.empty()) {
    selector_ = rf::AnchorSelector::Load(it->second);
  }
}

Trajectories RfTracker::Track(const Recording& recording) {
  baselines::RfOnlyOptions options;
  if (selector_) options.select = rf::SelectWith(*selector_);
  baselines::RfOnlyReport report;
  Trajectories out = baselines::RfOnly(recording, options, &report);
  LOG(INFO) << "rf: " << report.fixes << "/" << report.epochs << " epochs fixed"
            << (selector_ ? " (anchor selector)" : " (all anchors)");
  return out;
}

}  // namespace rovar
