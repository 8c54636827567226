#include "rovar/io/validate.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "io/csv.hpp"

namespace rovar::io {
namespace {

// Anchors closer than this are one position (a duplicated row with a new id).
constexpr double kSamePositionM = 1e-3;
// A line when the spread across it is under this fraction of the spread along it.
constexpr double kCollinearRatio = 0.01;
// Ranges may come out shorter than the geometry allows by noise and a negative bias;
// the tolerance is a fraction of the vertical distance, at least this.
constexpr double kRangeToleranceM = 0.5;
// Ranges of one agent within this span are taken as one tag position (an epoch).
constexpr int64_t kEpochNs = 100'000'000;

std::string Metres(double value) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%.3f m", value);
  return buffer;
}

std::string Seconds(int64_t t_ns) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%.3f", NsToSeconds(t_ns));
  return buffer;
}

// The geometry of the anchors the ranges name (anchors.csv may list more than are heard:
// those give no position); all of them when there are no ranges.
void CheckAnchorGeometry(const Recording& recording, std::vector<RecordingFinding>* out) {
  std::set<std::string> heard;
  for (const UwbRange& r : recording.uwb) heard.insert(r.anchor);
  std::vector<Eigen::Vector2d> distinct;
  size_t ranged = 0;
  for (const Anchor& a : recording.anchors) {
    if (!heard.empty() && heard.count(a.id) == 0) continue;
    ++ranged;
    const Eigen::Vector2d p = a.p_w_anchor.head<2>();
    const bool seen = std::any_of(distinct.begin(), distinct.end(), [&](const Eigen::Vector2d& q) {
      return (p - q).norm() < kSamePositionM;
    });
    if (!seen) distinct.push_back(p);
  }
  if (distinct.size() < 3) {
    const std::string of = ranged == recording.anchors.size()
                               ? std::to_string(ranged) + " anchor(s)"
                               : std::to_string(ranged) + " of the " +
                                     std::to_string(recording.anchors.size()) +
                                     " anchors ranged in uwb.csv";
    out->push_back({true, "anchors.csv",
                    of + " at " + std::to_string(distinct.size()) +
                        " distinct position(s) in the plane: a planar position needs at least 3 "
                        "anchors not on one line (it is unobservable from ranges)"});
    return;
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : distinct) mean += p;
  mean /= static_cast<double>(distinct.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : distinct) scatter += (p - mean) * (p - mean).transpose();
  scatter /= static_cast<double>(distinct.size());
  const Eigen::Vector2d eig =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter, Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  const double across = std::sqrt(std::max(eig[0], 0.0));
  const double along = std::sqrt(std::max(eig[1], 0.0));
  if (across < kCollinearRatio * along) {
    out->push_back({true, "anchors.csv",
                    "the anchors lie on one line in the plane (rms spread across it " +
                        Metres(across) + ", along it " + Metres(along) +
                        "): the position across the line is unobservable from ranges (a "
                        "mirror ambiguity)"});
  }
}

struct Span {
  int64_t first = 0, last = 0;
  bool seen = false;
  void Add(int64_t t) {
    first = seen ? std::min(first, t) : t;
    last = seen ? std::max(last, t) : t;
    seen = true;
  }
};

template <typename T>
std::map<std::string, Span> SpansByAgent(const std::vector<T>& stream) {
  std::map<std::string, Span> spans;
  for (const T& item : stream) spans[item.agent].Add(item.t_ns);
  return spans;
}

void CheckAgentsAndTimes(const Recording& recording, std::vector<RecordingFinding>* out) {
  const std::map<std::string, Span> uwb = SpansByAgent(recording.uwb);
  for (const std::string& agent : recording.meta.agents) {
    if (uwb.count(agent) == 0) {
      out->push_back({true, "uwb.csv",
                      "agent '" + agent + "' is named in meta.yaml but has no range in uwb.csv"});
    }
  }
  const auto overlap = [&](const std::string& file, const std::map<std::string, Span>& spans) {
    for (const auto& [agent, span] : spans) {
      const auto it = uwb.find(agent);
      if (it == uwb.end()) continue;
      if (span.last < it->second.first || span.first > it->second.last) {
        out->push_back({true, file,
                        "agent '" + agent + "': its samples span [" + Seconds(span.first) + ", " +
                            Seconds(span.last) + "] s but its ranges [" +
                            Seconds(it->second.first) + ", " + Seconds(it->second.last) +
                            "] s: no overlap (two time bases?)"});
      }
    }
  };
  overlap("vo.csv", SpansByAgent(recording.vo));
  overlap("imu.csv", SpansByAgent(recording.imu));
  overlap("gt.csv", SpansByAgent(recording.gt));
  overlap("inter_agent_uwb.csv", SpansByAgent(recording.inter_agent));
}

// The vertical distance between the tag's plane and an anchor bounds every range to it
// from below: a tag height that most ranges contradict is wrong.
void CheckTagHeight(const Recording& recording, std::vector<RecordingFinding>* out) {
  if (!recording.meta.tag_height_m) return;
  const double height = *recording.meta.tag_height_m;
  std::map<std::string, std::pair<int, int>> counts;  // anchor -> (contradicting, all)
  std::map<std::string, double> vertical;
  for (const Anchor& a : recording.anchors) vertical[a.id] = std::abs(a.p_w_anchor.z() - height);
  for (const UwbRange& r : recording.uwb) {
    const double dz = vertical[r.anchor];
    auto& [contradicting, all] = counts[r.anchor];
    ++all;
    if (r.range_m < dz - std::max(kRangeToleranceM, 0.2 * dz)) ++contradicting;
  }
  for (const auto& [anchor, n] : counts) {
    const double fraction = static_cast<double>(n.first) / static_cast<double>(n.second);
    if (fraction <= 0.05) continue;
    char percent[32];
    std::snprintf(percent, sizeof(percent), "%.0f %%", 100.0 * fraction);
    out->push_back({fraction > 0.5, "meta.yaml",
                    "tag_height_m " + Metres(height) + " puts the tag " + Metres(vertical[anchor]) +
                        " above or below anchor '" + anchor + "', but " + percent + " of its " +
                        std::to_string(n.second) +
                        " ranges are shorter than that: the tag height is wrong"});
  }
}

// Two ranges from one tag position differ by at most the distance between their anchors
// (the triangle inequality), give or take the noise and the NLoS excess, allowed for as
// 10 % of the anchors' largest spacing (the building's scale), at least 1 m. A range that
// breaks it against most of the other ranges of its epoch cannot be true: a glitch, not
// NLoS. A share of them over 1 % is a warning (robust trackers drop them; rf does not).
void CheckRangeConsistency(const Recording& recording, std::vector<RecordingFinding>* out) {
  std::map<std::string, Eigen::Vector3d> anchor;
  for (const Anchor& a : recording.anchors) anchor[a.id] = a.p_w_anchor;
  double spacing = 0.0;
  for (const auto& [i, p] : anchor) {
    for (const auto& [j, q] : anchor) spacing = std::max(spacing, (p - q).norm());
  }
  const double tolerance = std::max(1.0, 0.1 * spacing);
  std::map<std::string, std::vector<const UwbRange*>> epoch;  // per agent, the open epoch
  int inconsistent = 0;
  std::map<std::string, int> by_anchor;
  const auto close = [&](std::vector<const UwbRange*>& ranges) {
    for (const UwbRange* r : ranges) {
      int compared = 0, broken = 0;
      for (const UwbRange* o : ranges) {
        if (o->anchor == r->anchor) continue;
        ++compared;
        const double d = (anchor[r->anchor] - anchor[o->anchor]).norm();
        if (std::abs(r->range_m - o->range_m) > d + tolerance) ++broken;
      }
      if (compared >= 2 && 2 * broken > compared) {
        ++inconsistent;
        ++by_anchor[r->anchor];
      }
    }
    ranges.clear();
  };
  for (const UwbRange& r : recording.uwb) {
    std::vector<const UwbRange*>& open = epoch[r.agent];
    if (!open.empty() && r.t_ns - open.front()->t_ns > kEpochNs) close(open);
    open.push_back(&r);
  }
  for (auto& [agent, open] : epoch) close(open);
  if (recording.uwb.empty() || 100 * inconsistent <= static_cast<int>(recording.uwb.size())) return;
  std::string anchors;
  for (const auto& [id, n] : by_anchor) {
    anchors += (anchors.empty() ? "" : ", ") + id + " " + std::to_string(n);
  }
  char share[32];
  std::snprintf(share, sizeof(share), "%.1f %%", 100.0 * inconsistent / recording.uwb.size());
  out->push_back({false, "uwb.csv",
                  std::to_string(inconsistent) + " ranges (" + share +
                      ") differ from most others of their epoch by more than the distance "
                      "between the anchors plus " +
                      Metres(tolerance) + ": they cannot be true (" + anchors +
                      "); trackers without outlier rejection (rf) will be off"});
}

}  // namespace

std::string RecordingFinding::Text() const {
  return std::string(error ? "error: " : "warning: ") + file + ": " + message;
}

bool HasError(const std::vector<RecordingFinding>& findings) {
  return std::any_of(findings.begin(), findings.end(),
                     [](const RecordingFinding& f) { return f.error; });
}

std::vector<RecordingFinding> CheckRecording(const Recording& recording, const std::string& dir) {
  std::vector<RecordingFinding> out;
  CheckAnchorGeometry(recording, &out);
  CheckAgentsAndTimes(recording, &out);
  CheckTagHeight(recording, &out);
  CheckRangeConsistency(recording, &out);
  std::string meta;
  if (!dir.empty() && ReadWholeFile((std::filesystem::path(dir) / "meta.yaml").string(), &meta) &&
      !meta.empty() && meta.back() != '\n') {
    out.push_back({false, "meta.yaml", "no final newline: the file may have been cut short"});
  }
  return out;
}

}  // namespace rovar::io
