#pragma once
// UWB ranges arrive one anchor at a time (two-way ranging to each anchor in turn; the
// simulator ranges all anchors within 1 / 15 s). This groups one agent's time-ordered
// range stream into epochs, one multilateration fix each, and propagates the tag's
// motion between the ranges of an epoch so that the fix refers to one time.
//
// Times are int64 ns; positions, velocities and offsets are world frame (metres, m/s).
// See the top of src/rf/epochs.cpp for the propagation model.

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "rovar/recording.hpp"
#include "rovar/types.hpp"

namespace rovar::rf {

enum class MotionPropagation {
  kNone,              // "none": zero offsets
  kConstantVelocity,  // "constant_velocity": offset_i = v * (t_i - t_epoch)
};
// "none" | "constant_velocity"; throws DataError listing the valid values.
MotionPropagation ParseMotionPropagation(const std::string& text);
const char* ToString(MotionPropagation propagation);

struct EpochOptions {
  // A new epoch starts when a range is more than the span after the epoch's first range,
  // or repeats an anchor of an epoch that already holds the 3 anchors a planar fix takes
  // (all of `anchors` when fewer). A repeat into an epoch with fewer supersedes that
  // anchor's earlier range: anchors heard a few times each in turn still make fixes, and
  // rounds over every anchor group as before. The span is max_span_s (s) or, longer, the
  // time the stream takes to range the 4 anchors a 3-D fix needs (all of them when there
  // are fewer), when follow_rate: from its epoch rate (epoch_rate_hz > 0), or longer,
  // fix_span_s measured on the stream. Ranges that go round the anchors one at a time
  // (libRSF's robot: 4 anchors, 2 epochs a second) then make one epoch per round, not one
  // per range.
  double max_span_s = 0.1;
  double epoch_rate_hz = 0.0;  // all anchors ranged once per epoch, Hz; 0: unknown
  double fix_span_s = 0.0;     // the stream's time to range a fix's anchors, s; 0: unknown
  int anchors = 0;             // anchors ranged per epoch; 0: unknown (a whole epoch)
  bool follow_rate = true;     // false: max_span_s exactly (an explicit --epoch-span)
  // Every repeated anchor closes the epoch, whatever it holds: the graph's nodes (see
  // graph::NodeEpochs), which need no fix each and take every range as a factor.
  bool close_on_repeat = false;
  MotionPropagation propagation = MotionPropagation::kConstantVelocity;
  // The velocity is forgotten after a gap between successful fixes longer than this, s.
  double velocity_reset_gap_s = 1.0;
  // The velocity is (p_last - p_ref) / (t_last - t_ref) over the successful fixes: p_ref
  // is the oldest fix no more than velocity_window_s before the last one (at least the
  // one before it), s. 0: the two previous fixes exactly; their difference over one
  // epoch (1 / 15 s) amplifies the fix noise (~0.1 m) to ~1 m/s, and the feedback of the
  // fixes into the velocity rings. The default 0.5 s was the best in a sweep on the
  // simulator (see src/rf/epochs.cpp).
  double velocity_window_s = 0.5;

  bool IsValid(std::string* error) const;
  double SpanS() const;  // the span in use, s
};

// `options` at the range stream's pace, and anchors: those heard in `ranges` (one agent,
// time order), else `anchors`. The pace: epoch_rate_hz = `declared_hz` (meta.yaml
// rates.uwb_hz) when > 0; else measured on `ranges`, epoch_rate_hz = 1 / (median step x
// anchors heard), and fix_span_s = the median over the ranges of how far back the ranges
// to a fix's anchors reach, plus half the median step (a round over k anchors at one
// step s: (k - 1/2) s, below the k s of the rate; anchors heard a few times each in turn
// reach further back, and the span follows).
EpochOptions AtStreamRate(EpochOptions options,
                          double declared_hz,
                          const std::vector<UwbRange>& ranges,
                          int anchors = 0);

// One epoch of one agent: its ranges in time order, at most one per anchor (the latest).
struct RangeEpoch {
  std::string agent;
  int64_t t_ns = 0;  // the epoch time: the last range's time
  std::vector<UwbRange> ranges;
  // The earlier ranges to anchors that `ranges` holds a later range of, in time order:
  // not part of the fix (counted; none where close_on_repeat, as in the graph's epochs).
  std::vector<UwbRange> superseded;

  int64_t FirstNs() const;  // the time of the epoch's first range (superseded or not)
};

// Groups one agent's range stream into epochs one range at a time: GroupEpochs, and the
// online inputs as ranges arrive, so both group alike.
class EpochGrouper {
 public:
  // The options as GroupEpochs takes them (throws DataError unless valid).
  explicit EpochGrouper(const EpochOptions& options);

  // Adds the next range (the caller keeps one agent and non-decreasing times); returns the
  // epoch that the range closes, if any.
  std::optional<RangeEpoch> Add(UwbRange range);
  // Closes the open epoch if no range at or after `now_ns` can join it (now_ns is more
  // than the span after its first range).
  std::optional<RangeEpoch> CloseBefore(int64_t now_ns);
  // Closes the open epoch, if any (the end of the stream).
  std::optional<RangeEpoch> Close();
  const std::optional<RangeEpoch>& open() const { return open_; }

 private:
  int64_t span_ns_;
  size_t fix_anchors_;
  std::optional<RangeEpoch> open_;
};

// Groups `ranges` (one agent, non-decreasing time) into epochs. Throws DataError on
// mixed agents or out-of-order times.
std::vector<RangeEpoch> GroupEpochs(const std::vector<UwbRange>& ranges,
                                    const EpochOptions& options = {});

// The agent's rows of recording.uwb (in order) grouped into epochs, at the recording's
// epoch rate (AtStreamRate with meta.yaml rates.uwb_hz). Throws DataError when a range
// names an anchor the recording does not list.
std::vector<RangeEpoch> GroupEpochs(const Recording& recording,
                                    const std::string& agent,
                                    const EpochOptions& options = {});

// Motion propagation for one agent: feed it the successful fixes (AddFix) and ask it for
// the offsets of the next epoch's ranges. Planar: the z velocity is taken as 0.
class MotionPropagator {
 public:
  explicit MotionPropagator(const EpochOptions& options = {});

  // Per range of `epoch`, p_w_tag(t_i) - p_w_tag(t_epoch): v * (t_i - t_epoch) with the
  // velocity at the epoch time, or zero (kNone, or no valid velocity).
  std::vector<Eigen::Vector3d> Offsets(const RangeEpoch& epoch) const;
  // The velocity to use at t_ns: set when two fixes within velocity_reset_gap_s of each
  // other are known and the last one is no more than velocity_reset_gap_s before t_ns.
  std::optional<Eigen::Vector3d> Velocity(int64_t t_ns) const;
  // A successful fix at t_ns (non-decreasing times; an older or equal time is ignored).
  // A gap longer than velocity_reset_gap_s after the last fix restarts the history.
  void AddFix(int64_t t_ns, const Eigen::Vector3d& p_w_tag);
  void Reset();

 private:
  struct Fix {
    int64_t t_ns;
    Eigen::Vector3d p_w_tag;
  };
  EpochOptions options_;
  std::deque<Fix> fixes_;  // time-ordered, spanning at most velocity_window_s (+1 fix)
};

}  // namespace rovar::rf
