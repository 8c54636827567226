#include <glog/logging.h>

#include <algorithm>
#include <cmath>

#include "rovar/error.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar {

TrackerRegistry& TrackerRegistry::Instance() {
  static TrackerRegistry registry;
  return registry;
}

void TrackerRegistry::Register(const std::string& name,
                               const std::string& description,
                               Factory factory) {
  for (const Entry& entry : entries_) {
    CHECK(entry.name != name) << "Tracker registered twice: " << name;
  }
  entries_.push_back({name, description, std::move(factory)});
}

std::unique_ptr<Tracker> TrackerRegistry::Create(const std::string& name,
                                                 const TrackerConfig& config) const {
  for (const Entry& entry : entries_) {
    if (entry.name == name) return entry.factory(config);
  }
  std::string known;
  for (const Entry& entry : entries_) known += (known.empty() ? "" : ", ") + entry.name;
  throw DataError("unknown tracker '" + name + "' (registered: " + known + ")");
}

std::vector<std::string> TrackerRegistry::Names() const {
  std::vector<std::string> names;
  for (const Entry& entry : entries_) names.push_back(entry.name);
  return names;
}

std::string TrackerRegistry::Description(const std::string& name) const {
  for (const Entry& entry : entries_) {
    if (entry.name == name) return entry.description;
  }
  return "";
}

bool WithinReach(double x, double y, const std::vector<Anchor>& anchors, double max_range_m) {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  return std::any_of(anchors.begin(), anchors.end(), [&](const Anchor& a) {
    return std::hypot(x - a.p_w_anchor.x(), y - a.p_w_anchor.y()) <= max_range_m;
  });
}

int WithholdUnreachable(const std::vector<Anchor>& anchors,
                        double max_range_m,
                        Trajectories* trajectories) {
  int withheld = 0;
  for (auto& [agent, trajectory] : *trajectories) {
    std::vector<TrajectoryPoint>& points = trajectory.points;
    const auto end = std::remove_if(points.begin(), points.end(), [&](const TrajectoryPoint& p) {
      return !WithinReach(p.p_w_b.x(), p.p_w_b.y(), anchors, max_range_m);
    });
    withheld += static_cast<int>(points.end() - end);
    points.erase(end, points.end());
  }
  return withheld;
}

}  // namespace rovar
