#include "rovar/trackers/ekf_tracker.hpp"

#include <glog/logging.h>

namespace rovar {

EkfTracker::EkfTracker(const TrackerConfig& config) {
  CheckTrackerConfig("ekf", config, {"config", "selector", "map", "epoch_span_s"});
  const auto it = config.find("config");
  if (it != config.end() && !it->second.empty()) {
    options_ = baselines::LoadEkfOptions(it->second);
    LOG(INFO) << "ekf: settings from " << it->second;
  }
  selection_.Load("ekf", config);
  ApplyEpochSpan("ekf", config, &options_.epochs);
}

Trajectories EkfTracker::Track(const Recording& recording) {
  baselines::EkfOptions options = options_;
  options.select = selection_.Select();
  options.wall_map = selection_.map();
  baselines::EkfReport report;
  Trajectories out = baselines::Ekf(recording, options, &report);
  LOG(INFO) << "ekf: " << report.points << " points from " << report.epochs << " epochs"
            << (selection_.has_selector() ? " (anchor selector)" : " (all anchors)");
  return out;
}

}  // namespace rovar
