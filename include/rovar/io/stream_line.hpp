#pragma once
// The line protocol of `rovar stream` (one measurement a line, comma-separated; spaces and
// tabs around a field are ignored, a CR before the newline too; times in seconds as in the
// recording CSV files, [+]DIGITS[.DIGITS] with at most 9 decimals; metres, radians):
//   uwb,t,agent,anchor,range[,cir_power,preamble_count,rx_power,fp_power]
//   vo,t,agent,x,y,yaw,keypoints[,z]
//   imu,t,agent,ax,ay,az,gx,gy,gz
//   peer,t,agent,peer,range
// (the columns of uwb.csv, vo.csv, imu.csv and inter_agent_uwb.csv). The optional fields
// may be left out or empty; an empty keypoints field is odometry that is not visual
// (VoSample::kNotVisual); z is the odometry's height (a drone's). The parser checks the syntax and
// the field types with the recording readers' parsers and messages (src/io/csv.hpp); the physical
// bounds and the time order are the online inputs' (graph/online_inputs.hpp).

#include <string>
#include <string_view>

#include "rovar/types.hpp"

namespace rovar::io {

struct StreamMeasurement {
  enum class Kind { kUwb, kVo, kImu, kPeer } kind = Kind::kUwb;
  UwbRange uwb;
  VoSample vo;
  ImuSample imu;
  InterAgentRange peer;
  const std::string& agent() const {
    return kind == Kind::kUwb   ? uwb.agent
           : kind == Kind::kVo  ? vo.agent
           : kind == Kind::kImu ? imu.agent
                                : peer.agent;
  }
};

// A bad field of a line: column is 1-based.
struct StreamLineError {
  int column = 0;
  std::string field;
  std::string message;
};

// Parses one line (without its newline; not empty, not a '#' comment); false with *error
// naming the field. Never throws.
bool ParseStreamLine(std::string_view line, StreamMeasurement* m, StreamLineError* error);

}  // namespace rovar::io
