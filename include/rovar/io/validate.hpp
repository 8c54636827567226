#pragma once
// Checks of a recording as a whole, after every row has passed its reader: what no single
// row shows but makes a tracking result meaningless. Each finding is an error (the
// result would be meaningless: `rovar track`, `compare` and `inspect` exit 1) or a
// warning (printed; the result stands):
//
//   error    fewer than 3 anchors at distinct positions, or all on one line in the plane:
//            a planar position is unobservable from ranges (across the line: a mirror
//            ambiguity);
//   error    an agent named in meta.yaml without a single range in uwb.csv;
//   error    a stream of an agent (vo, imu, gt, inter_agent_uwb) whose time span does not
//            overlap the agent's ranges (two time bases, e.g. Unix time and relative);
//   error    tag_height_m that most ranges to some anchor contradict (the vertical
//            distance to it is longer than the range); a warning when more than 5 % do;
//   warning  over 1 % of the ranges break the triangle inequality against most others of
//            their epoch (|r_i - r_j| > |a_i - a_j| + 10 % of the anchors' largest
//            spacing, at least 1 m): glitches no tag position explains;
//   warning  meta.yaml without a final newline (the file may have been cut short).
//
// The thresholds are relative to the recording itself (anchor spread, its own ranges),
// never constants of one dataset.

#include <string>
#include <vector>

#include "rovar/recording.hpp"

namespace rovar::io {

struct RecordingFinding {
  bool error = false;
  std::string file;  // the file the finding is about, e.g. "anchors.csv"
  std::string message;

  std::string Text() const;  // "error: FILE: MESSAGE" / "warning: FILE: MESSAGE"
};

// `dir` (may be empty) is only read for meta.yaml's final newline.
std::vector<RecordingFinding> CheckRecording(const Recording& recording,
                                             const std::string& dir = "");

bool HasError(const std::vector<RecordingFinding>& findings);

}  // namespace rovar::io
