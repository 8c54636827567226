#pragma once
// UWB alone, the paper's RF baseline: per agent, the ranges are grouped into epochs
// (rf/epochs.hpp), the motion inside an epoch is propagated from the previous fixes, the
// anchors are selected, and each epoch is multilaterated (rf/rf_features.hpp). One
// trajectory point per successful epoch, at the epoch time, with its (x, y) covariance.
//
// World frame, metres; times int64 ns.

#include <map>
#include <string>

#include "rovar/recording.hpp"
#include "rovar/rf/epochs.hpp"
#include "rovar/rf/multilateration.hpp"
#include "rovar/rf/rf_features.hpp"
#include "rovar/trajectory.hpp"

namespace rovar::baselines {

struct RfOnlyOptions {
  // tag_height_m unset: the recording's meta.yaml tag height when known, else z is
  // estimated (or taken mid-bounds) as MultilaterationOptions says.
  rf::MultilaterationOptions multilateration;
  rf::EpochOptions epochs;
  // The anchors of each epoch; empty: all anchors heard. With a selection function the
  // readings are annotated first (rf::AnnotateReadings: the context features of the
  // anchor selector), with wall_map's ray casts when a map is given (not owned).
  rf::AnchorSelectionFn select;
  const sim::WallMap* wall_map = nullptr;
  // > 0: the oracle instead of `select`: the best oracle_k anchors by GT
  // (rf::SelectBestKByGt at the epoch time; needs gt.csv). For the simulator tables.
  int oracle_k = 0;
  // Constant range biases subtracted from the measured ranges, m: range_bias_m from
  // every range, plus anchor_range_bias_m[anchor] from that anchor's.
  double range_bias_m = 0.0;
  std::map<std::string, double> anchor_range_bias_m;
  // Heading of the output poses: false: yaw 0 (identity quaternion); true: the
  // direction of motion (the propagator's velocity, held below 0.2 m/s).
  bool yaw_from_motion = false;

  bool IsValid(std::string* error) const;
};

struct RfOnlyReport {
  int epochs = 0;                     // epochs multilaterated, all agents
  int fixes = 0;                      // successful ones (trajectory points)
  std::map<std::string, int> failed;  // MultilaterationStatus name -> epochs
  int oracle_without_gt = 0;          // oracle epochs without GT nearby: all anchors used
  int ranges_superseded = 0;          // earlier ranges to an anchor heard again in an epoch: unused
};

// One trajectory per agent with UWB ranges (agents whose epochs all fail get an empty
// trajectory). Throws DataError when uwb.csv is empty, the options are invalid, or the
// oracle is asked for without gt.csv.
Trajectories RfOnly(const Recording& recording,
                    const RfOnlyOptions& options = {},
                    RfOnlyReport* report = nullptr);

}  // namespace rovar::baselines
