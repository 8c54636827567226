#include <glog/logging.h>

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

}  // namespace rovar
