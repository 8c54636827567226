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
  // A new epoch starts when a range is more than this after the epoch's first range, or
  // repeats an anchor already in the epoch, s.
  double max_span_s = 0.1;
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
};

// One epoch of one agent: its ranges in time order, at most one per anchor.
struct RangeEpoch {
  std::string agent;
  int64_t t_ns = 0;  // the epoch time: the last range's time
  std::vector<UwbRange> ranges;
};

// Groups `ranges` (one agent, non-decreasing time) into epochs. Throws DataError on
// mixed agents or out-of-order times.
std::vector<RangeEpoch> GroupEpochs(const std::vector<UwbRange>& ranges,
                                    const EpochOptions& options = {});

// The agent's rows of recording.uwb (in order) grouped into epochs. Throws DataError
// when a range names an anchor the recording does not list.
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
