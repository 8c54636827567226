#include "rovar/trackers/rf_tracker.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "rovar/error.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/wall_map.hpp"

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

void ApplyEpochSpan(const std::string& tracker,
                    const TrackerConfig& config,
                    rf::EpochOptions* epochs) {
  const auto it = config.find("epoch_span_s");
  if (it == config.end()) return;
  const std::string& text = it->second;
  char* end = nullptr;
  errno = 0;
  const double span = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !std::isfinite(span) || !(span > 0.0) ||
      span > 10.0) {
    throw DataError("tracker " + tracker +
                    ": epoch_span_s must be a number of seconds in (0, 10], got '" + text + "'");
  }
  epochs->max_span_s = span;
  epochs->follow_rate = false;
}

TrackerAnchorSelection::TrackerAnchorSelection() = default;
TrackerAnchorSelection::~TrackerAnchorSelection() = default;

void TrackerAnchorSelection::Load(const std::string& tracker, const TrackerConfig& config) {
  selector_.reset();
  map_.reset();
  const auto it = config.find("selector");
  if (it != config.end() && !it->second.empty()) {
    selector_ = rf::AnchorSelector::Load(it->second);
  }
  const auto map = config.find("map");
  if (map != config.end() && !map->second.empty()) {
    if (!selector_) {
      throw DataError("tracker " + tracker +
                      ": 'map' is used by the anchor selector; give 'selector' too");
    }
    if (!selector_->uses_los()) {
      LOG(WARNING) << tracker
                   << ": the anchor selector was trained without wall counts; the map "
                      "is not used";
    } else {
      map_ = std::make_unique<sim::WallMap>(sim::LoadEnvironment(map->second));
    }
  }
}

rf::AnchorSelectionFn TrackerAnchorSelection::Select() const {
  return selector_ ? rf::SelectWith(*selector_) : rf::AnchorSelectionFn{};
}

RfTracker::RfTracker(const TrackerConfig& config) {
  CheckTrackerConfig("rf", config, {"selector", "map", "epoch_span_s"});
  selection_.Load("rf", config);
  ApplyEpochSpan("rf", config, &epochs_);
}

RfTracker::~RfTracker() = default;

Trajectories RfTracker::Track(const Recording& recording) {
  baselines::RfOnlyOptions options;
  options.epochs = epochs_;
  options.select = selection_.Select();
  options.wall_map = selection_.map();
  baselines::RfOnlyReport report;
  Trajectories out = baselines::RfOnly(recording, options, &report);
  LOG(INFO) << "rf: " << report.fixes << "/" << report.epochs << " epochs fixed"
            << (selection_.has_selector() ? " (anchor selector)" : " (all anchors)");
  return out;
}

}  // namespace rovar
