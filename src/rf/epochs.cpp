#include "rovar/rf/epochs.hpp"

// Epochs and motion propagation.
//
// Grouping (EpochGrouper): an epoch collects consecutive ranges of one agent; the next
// range starts a new epoch when it is more than the span (EpochOptions::SpanS) after the
// epoch's first range, or repeats an anchor of an epoch that holds the 3 anchors a planar
// fix takes. Closing on any repeat made a stream that hears each anchor a few times in
// turn (a robot passing beacons) one epoch per range and no fix; a repeat into an epoch
// that can give no fix yet supersedes the anchor's earlier range instead. (Waiting for
// the 4 of a 3-D fix merged cucudasluv's incomplete 10 Hz rounds into the next.) The
// graph's epochs close on every repeat (close_on_repeat: graph::NodeEpochs). The epoch
// time is its last range's time, so the fix is as recent as the data allows (what an
// online tracker would output).
//
// Propagation (EpochOptions::propagation):
//  - "constant_velocity" (default): the tag moves at constant velocity v during the
//    epoch, v = (p_last - p_ref) / (t_last - t_ref) from the agent's previous successful
//    fixes: the last one and the oldest one within velocity_window_s (default 0.5 s)
//    before it, at least the one before it. The range to anchor i taken at t_i then
//    refers to the tag at p(t_epoch) + v (t_i - t_epoch), i.e.
//    offset_i = v (t_i - t_epoch) (t_i <= t_epoch: the offset points back along the
//    motion). The velocity is planar (z velocity 0: the tag height of a walking person
//    or a ground robot is about constant, and a 3-D fix's z is too noisy to
//    differentiate). It is reset when two fixes are more than velocity_reset_gap_s
//    (1 s) apart or the epoch is more than that after the last fix (the motion may have
//    changed completely). Without a valid velocity the offsets are 0.
//    Why a window: the two previous fixes alone (velocity_window_s = 0) are 1 / 15 s
//    apart, so ~0.1 m of fix noise becomes ~1 m/s of velocity noise, and because each
//    fix feeds the next velocity an error rings and dies out only slowly. On the
//    simulator (office-1 favorable; corridor, open_loop, rooms x seeds 1-3, walk and
//    run; median ATE of agent a0) the two-fix velocity gave 0.112-0.163 m
//    walking and 0.113-0.164 m running, no propagation 0.110-0.140 m and 0.120-0.145 m,
//    and every window from 0.35 to 1 s 0.100-0.140 m and 0.100-0.144 m: the best, in
//    each case about alike.
//  - "none": zero offsets; the epoch is treated as one instant.
// The simulator spreads an epoch of 7 anchors over 6 / 105 s; at a walking 1.4 m/s the
// first range is then 8 cm behind the epoch time, a running 3 m/s gives 17 cm.

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "rovar/error.hpp"

namespace rovar::rf {

MotionPropagation ParseMotionPropagation(const std::string& text) {
  if (text == "none") return MotionPropagation::kNone;
  if (text == "constant_velocity") return MotionPropagation::kConstantVelocity;
  throw DataError(
      "", 0, 0, "propagation",
      "unknown motion propagation '" + text + "'; valid values: none, constant_velocity");
}

const char* ToString(MotionPropagation propagation) {
  switch (propagation) {
    case MotionPropagation::kNone:
      return "none";
    case MotionPropagation::kConstantVelocity:
      return "constant_velocity";
  }
  return "unknown";
}

bool EpochOptions::IsValid(std::string* error) const {
  const char* why = nullptr;
  if (!std::isfinite(max_span_s) || !(max_span_s > 0.0)) {
    why = "max_span_s must be finite and > 0";
  } else if (!std::isfinite(epoch_rate_hz) || epoch_rate_hz < 0.0 || anchors < 0 ||
             !std::isfinite(fix_span_s) || fix_span_s < 0.0) {
    why = "epoch_rate_hz and fix_span_s must be finite and >= 0, anchors >= 0";
  } else if (!std::isfinite(velocity_reset_gap_s) || !(velocity_reset_gap_s > 0.0)) {
    why = "velocity_reset_gap_s must be finite and > 0";
  } else if (!std::isfinite(velocity_window_s) || velocity_window_s < 0.0) {
    why = "velocity_window_s must be finite and >= 0";
  } else if (propagation != MotionPropagation::kNone &&
             propagation != MotionPropagation::kConstantVelocity) {
    why = "propagation must be none or constant_velocity";
  } else {
    return true;
  }
  if (error) *error = std::string("EpochOptions: ") + why;
  return false;
}

// Anchors a 3-D multilateration fix needs, and the fewest any fix takes (planar).
constexpr int kFixAnchors = 4;
constexpr int kFewestFixAnchors = 3;

double EpochOptions::SpanS() const {
  if (!follow_rate) return max_span_s;
  const double share = anchors > 0 ? std::min(anchors, kFixAnchors) / double(anchors) : 1.0;
  const double round_s = epoch_rate_hz > 0.0 ? share / epoch_rate_hz : 0.0;
  return std::max({max_span_s, round_s, fix_span_s});
}

namespace {

// The median over `ranges` of how far back the ranges to `fix_anchors` anchors reach.
int64_t MedianFixLookbackNs(const std::vector<UwbRange>& ranges, size_t fix_anchors) {
  std::map<std::string, int64_t> last_ns;
  std::vector<int64_t> lookbacks, times;
  for (const UwbRange& r : ranges) {
    last_ns[r.anchor] = r.t_ns;
    if (last_ns.size() < fix_anchors) continue;
    times.clear();
    for (const auto& [anchor, t_ns] : last_ns) times.push_back(t_ns);
    const auto oldest = times.end() - static_cast<std::ptrdiff_t>(fix_anchors);
    std::nth_element(times.begin(), oldest, times.end());
    lookbacks.push_back(r.t_ns - *oldest);
  }
  if (lookbacks.empty()) return 0;
  const auto mid = lookbacks.begin() + static_cast<std::ptrdiff_t>(lookbacks.size() / 2);
  std::nth_element(lookbacks.begin(), mid, lookbacks.end());
  return *mid;
}

}  // namespace

EpochOptions AtStreamRate(EpochOptions options,
                          double declared_hz,
                          const std::vector<UwbRange>& ranges,
                          int anchors_listed) {
  std::set<std::string> anchors;
  std::vector<int64_t> steps;
  for (size_t i = 0; i < ranges.size(); ++i) {
    anchors.insert(ranges[i].anchor);
    if (i > 0 && ranges[i].t_ns > ranges[i - 1].t_ns) {
      steps.push_back(ranges[i].t_ns - ranges[i - 1].t_ns);
    }
  }
  options.anchors = anchors.empty() ? anchors_listed : static_cast<int>(anchors.size());
  if (declared_hz > 0.0) {
    options.epoch_rate_hz = declared_hz;
    return options;
  }
  if (steps.size() < 2) return options;
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  options.epoch_rate_hz = 1e9 / (static_cast<double>(*mid) * static_cast<double>(anchors.size()));
  const size_t fix_anchors = std::min(anchors.size(), static_cast<size_t>(kFixAnchors));
  options.fix_span_s = NsToSeconds(MedianFixLookbackNs(ranges, fix_anchors) + *mid / 2);
  return options;
}

int64_t RangeEpoch::FirstNs() const {
  const int64_t first = ranges.empty() ? t_ns : ranges.front().t_ns;
  return superseded.empty() ? first : std::min(first, superseded.front().t_ns);
}

EpochGrouper::EpochGrouper(const EpochOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  span_ns_ = SecondsToNs(options.SpanS());
  fix_anchors_ =
      options.close_on_repeat
          ? 0
          : static_cast<size_t>(options.anchors > 0 ? std::min(options.anchors, kFewestFixAnchors)
                                                    : kFewestFixAnchors);
}

std::optional<RangeEpoch> EpochGrouper::Add(UwbRange range) {
  std::optional<RangeEpoch> closed = CloseBefore(range.t_ns);
  if (open_) {
    std::vector<UwbRange>& ranges = open_->ranges;
    const auto earlier = std::find_if(ranges.begin(), ranges.end(),
                                      [&](const UwbRange& r) { return r.anchor == range.anchor; });
    if (earlier != ranges.end() && ranges.size() >= fix_anchors_) {
      closed = Close();
    } else if (earlier != ranges.end()) {  // supersede it (superseded stays in time order)
      std::vector<UwbRange>& superseded = open_->superseded;
      const auto at =
          std::upper_bound(superseded.begin(), superseded.end(), earlier->t_ns,
                           [](int64_t t_ns, const UwbRange& r) { return t_ns < r.t_ns; });
      superseded.insert(at, std::move(*earlier));
      ranges.erase(earlier);
    }
  }
  if (!open_) {
    open_.emplace();
    open_->agent = range.agent;
  }
  open_->t_ns = range.t_ns;
  open_->ranges.push_back(std::move(range));
  return closed;
}

std::optional<RangeEpoch> EpochGrouper::CloseBefore(int64_t now_ns) {
  if (!open_ || now_ns - open_->FirstNs() <= span_ns_) return std::nullopt;
  return Close();
}

std::optional<RangeEpoch> EpochGrouper::Close() {
  std::optional<RangeEpoch> closed = std::move(open_);
  open_.reset();
  return closed;
}

std::vector<RangeEpoch> GroupEpochs(const std::vector<UwbRange>& ranges,
                                    const EpochOptions& options) {
  EpochGrouper grouper(options);
  std::vector<RangeEpoch> epochs;
  for (size_t i = 0; i < ranges.size(); ++i) {
    const UwbRange& r = ranges[i];
    if (r.agent != ranges[0].agent) {
      throw DataError("uwb", 0, 0, "agent",
                      "GroupEpochs takes one agent's ranges; got '" + ranges[0].agent + "' and '" +
                          r.agent + "'");
    }
    if (i > 0 && r.t_ns < ranges[i - 1].t_ns) {
      throw DataError("uwb", 0, 0, "t",
                      "ranges of agent '" + r.agent + "' are not in time order at t = " +
                          std::to_string(NsToSeconds(r.t_ns)) + " s");
    }
    if (std::optional<RangeEpoch> closed = grouper.Add(r)) epochs.push_back(std::move(*closed));
  }
  if (std::optional<RangeEpoch> closed = grouper.Close()) epochs.push_back(std::move(*closed));
  return epochs;
}

std::vector<RangeEpoch> GroupEpochs(const Recording& recording,
                                    const std::string& agent,
                                    const EpochOptions& options) {
  std::vector<UwbRange> ranges;
  for (const UwbRange& r : recording.uwb) {
    if (r.agent != agent) continue;
    if (recording.FindAnchor(r.anchor) == nullptr) {
      throw DataError("uwb.csv", 0, 0, "anchor",
                      "range of agent '" + agent +
                          "' at t = " + std::to_string(NsToSeconds(r.t_ns)) + " s names anchor '" +
                          r.anchor + "', which anchors.csv does not list");
    }
    ranges.push_back(r);
  }
  return GroupEpochs(ranges, AtStreamRate(options, recording.meta.uwb_rate_hz, ranges));
}

MotionPropagator::MotionPropagator(const EpochOptions& options) : options_(options) {
  std::string error;
  CHECK(options_.IsValid(&error)) << error;
}

void MotionPropagator::Reset() { fixes_.clear(); }

void MotionPropagator::AddFix(int64_t t_ns, const Eigen::Vector3d& p_w_tag) {
  if (!p_w_tag.allFinite()) return;
  if (!fixes_.empty()) {
    if (t_ns <= fixes_.back().t_ns) return;
    if (NsToSeconds(t_ns - fixes_.back().t_ns) > options_.velocity_reset_gap_s) fixes_.clear();
  }
  fixes_.push_back({t_ns, p_w_tag});
  // The front becomes the oldest fix within the window, or the one before the last.
  const int64_t window_ns = SecondsToNs(options_.velocity_window_s);
  while (fixes_.size() > 2 && t_ns - fixes_[0].t_ns > window_ns) fixes_.pop_front();
}

std::optional<Eigen::Vector3d> MotionPropagator::Velocity(int64_t t_ns) const {
  if (fixes_.size() < 2) return std::nullopt;
  const Fix& last = fixes_.back();
  if (NsToSeconds(t_ns - last.t_ns) > options_.velocity_reset_gap_s) return std::nullopt;
  const Fix& ref = fixes_.front();
  const double dt_s = NsToSeconds(last.t_ns - ref.t_ns);
  if (!(dt_s > 0.0)) return std::nullopt;
  Eigen::Vector3d v = (last.p_w_tag - ref.p_w_tag) / dt_s;
  v.z() = 0.0;
  return v;
}

std::vector<Eigen::Vector3d> MotionPropagator::Offsets(const RangeEpoch& epoch) const {
  std::vector<Eigen::Vector3d> offsets(epoch.ranges.size(), Eigen::Vector3d::Zero());
  if (options_.propagation == MotionPropagation::kNone) return offsets;
  const std::optional<Eigen::Vector3d> v = Velocity(epoch.t_ns);
  if (!v) return offsets;
  for (size_t i = 0; i < epoch.ranges.size(); ++i) {
    offsets[i] = *v * NsToSeconds(epoch.ranges[i].t_ns - epoch.t_ns);
  }
  return offsets;
}

}  // namespace rovar::rf
