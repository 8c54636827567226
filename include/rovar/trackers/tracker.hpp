#pragma once
// The Tracker interface and the registry by name (DESIGN.md, "Extension points").
// A tracker turns a Recording into one trajectory per agent; `rovar track --method NAME`
// and the experiments create trackers through the registry.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rovar/recording.hpp"
#include "rovar/trajectory.hpp"

namespace rovar {

class Tracker {
 public:
  virtual ~Tracker() = default;
  virtual std::string Name() const = 0;
  // Tracks every agent of the recording. Throws DataError when a stream the tracker
  // needs is missing (naming the stream), never crashes on odd data.
  virtual Trajectories Track(const Recording& recording) = 0;
  // Track, for a caller with no further use of the recording: a tracker may free what it
  // has read once it needs it no more (the batch graph, before it builds the problem).
  virtual Trajectories TrackAndRelease(Recording&& recording) { return Track(recording); }
  // What the last Track() did, one line each (counts, timings), for `rovar track`.
  virtual std::vector<std::string> ReportLines() const { return {}; }
};

// Settings a tracker takes from the command line or an experiment, by key (e.g.
// "selector" -> the anchor-selector model file of `rf`). A tracker rejects keys it does
// not know with a DataError naming them.
using TrackerConfig = std::map<std::string, std::string>;

class TrackerRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Tracker>(const TrackerConfig&)>;

  static TrackerRegistry& Instance();

  // Registers a factory under `name` with a one-line description; a duplicate name is a
  // programmer error (CHECK).
  void Register(const std::string& name, const std::string& description, Factory factory);
  // Creates the tracker; throws DataError listing the registered names when unknown.
  std::unique_ptr<Tracker> Create(const std::string& name, const TrackerConfig& config = {}) const;
  std::vector<std::string> Names() const;  // in registration order
  std::string Description(const std::string& name) const;

 private:
  struct Entry {
    std::string name, description;
    Factory factory;
  };
  std::vector<Entry> entries_;
};

// Whether a position can have been heard by the anchors at all: within max_range_m
// (horizontally) of the nearest one. What is not is nonsense, whatever produced it.
bool WithinReach(double x, double y, const std::vector<Anchor>& anchors, double max_range_m);

// Removes the poses out of the anchors' reach (WithinReach) from every trajectory and
// returns how many: the CLI withholds them, and says so, rather than write them.
int WithholdUnreachable(const std::vector<Anchor>& anchors,
                        double max_range_m,
                        Trajectories* trajectories);

// Registers the built-in trackers once (explicit, so static-library linking never drops
// a registration). Safe to call more than once.
void RegisterBuiltinTrackers();

}  // namespace rovar
