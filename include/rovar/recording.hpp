#pragma once
// A recording: the folder of CSV files described in DESIGN.md, held in memory.
//
//   anchors.csv          anchor,x,y,z
//   uwb.csv              t,agent,anchor,range,cir_power,preamble_count,rx_power,fp_power
//   vo.csv               t,agent,x,y,yaw,keypoints
//   imu.csv (opt)        t,agent,ax,ay,az,gx,gy,gz
//   inter_agent_uwb.csv  t,agent,peer,range                      (optional)
//   gt.csv               t,agent,x,y[,z]
//   uwb_truth.csv (opt)  t,agent,anchor,nlos,walls_crossed,true_range   (simulator only)
//   meta.yaml            see RecordingMeta
//
// Every reader validates; a bad line throws rovar::DataError naming file, line, column
// and what was expected. With ReadOptions::skip_bad_rows the row is skipped instead,
// and counted and described in ReadReport, never dropped silently.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rovar/limits.hpp"
#include "rovar/types.hpp"

namespace rovar {

// An axis-aligned region of the floor with its lighting level (0 dark .. 1 bright).
struct LightingZone {
  std::string name;
  Eigen::Vector2d min_xy = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_xy = Eigen::Vector2d::Zero();
  double lighting = 1.0;
};

// meta.yaml. Every key is optional on read except `format_version`; unknown keys are an
// error (strict loading, STYLE.md section 5).
struct RecordingMeta {
  int format_version = 1;
  std::string source;           // "simulator", or the dataset it was converted from
  std::string environment;      // environment name (config/environments/NAME.yaml)
  std::string environment_set;  // "trained" | "unseen" | "" (real data)
  std::string conditions;       // "favorable" | "practical" | ""
  std::string motion;           // "walk" | "run" | ""
  std::optional<uint64_t> seed;
  double uwb_rate_hz = 0.0;  // epoch rate (all anchors ranged once per epoch)
  double vo_rate_hz = 0.0;
  double gt_rate_hz = 0.0;
  double prf_mhz = 64.0;                              // DW1000 pulse repetition frequency: 16 or 64
  std::optional<double> tag_height_m;                 // tag height above the floor (world z)
  std::optional<double> tag_height_sigma_m;           // with tag_height_m: its std (else fixed)
  Eigen::Vector3d p_b_tag = Eigen::Vector3d::Zero();  // tag lever arm in the body frame
  std::vector<std::string> nlos_anchors;              // anchors placed into NLoS for this run
  std::vector<LightingZone> lighting_zones;
  std::vector<std::string> agents;  // agent ids, in order

  bool operator==(const RecordingMeta& other) const;
};

struct Recording {
  std::vector<Anchor> anchors;
  std::vector<UwbRange> uwb;  // sorted by (t, agent, anchor) on read
  std::vector<VoSample> vo;
  std::vector<ImuSample> imu;
  std::vector<InterAgentRange> inter_agent;
  std::vector<GtSample> gt;
  std::vector<UwbRangeTruth> uwb_truth;
  RecordingMeta meta;

  // Agent ids seen in any stream (meta.agents first, in order, then any others sorted).
  std::vector<std::string> Agents() const;
  const Anchor* FindAnchor(const std::string& id) const;
};

struct ReadOptions {
  // Skip rows that fail validation instead of throwing; each skip is counted in
  // ReadReport and its message kept (up to max_messages).
  bool skip_bad_rows = false;
  // Largest UWB / inter-agent range (the radio's reach); longer ranges are rejected.
  double max_range_m = limits::kDefaultMaxRangeM;
  int max_messages = 20;
  // false: uwb_truth.csv is left unread (trackers never see it; a long recording's
  // truth is as large as its ranges).
  bool with_truth = true;
};

struct ReadReport {
  std::map<std::string, int> rows_read;     // file name -> rows accepted
  std::map<std::string, int> rows_skipped;  // file name -> rows skipped
  std::vector<std::string> messages;        // first max_messages skip reasons
  int TotalSkipped() const;
};

// Reads and validates a recording folder. Throws DataError on the first problem
// (unless options.skip_bad_rows) and on a missing required file.
Recording ReadRecording(const std::string& dir,
                        const ReadOptions& options = {},
                        ReadReport* report = nullptr);

// One anchors.csv on its own (e.g. for `rovar stream`), as strictly as ReadRecording
// reads it; also an error when it lists no anchor.
std::vector<Anchor> ReadAnchorsCsv(const std::string& path);

// Writes a recording folder (creates it). Optional files are written only when the
// stream is non-empty (a stale one is removed). Output is byte-deterministic for equal
// input. Each file is written atomically (rovar/io/output.hpp), meta.yaml removed first
// and written last, so a write cut short never leaves a folder that reads as a
// recording. The folder is taken as it is: the CLI checks it is new or empty first.
void WriteRecording(const Recording& recording, const std::string& dir);

// Writes one vo.csv file (the same bytes WriteRecording writes for `vo`), e.g. for
// `rovar import-vo`, leaving the rest of the folder alone.
void WriteVoCsv(const std::vector<VoSample>& vo, const std::string& path);

// DW1000 received power (user manual 4.7.1): P_rx = 10 log10(C 2^17 / N^2) - A, with
// A = 121.74 dBm at 64 MHz PRF and 113.77 dBm at 16 MHz.
double RxPowerDbm(double cir_power, double preamble_count, double prf_mhz);
double RxPowerConstantA(double prf_mhz);

}  // namespace rovar
