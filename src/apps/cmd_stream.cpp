// rovar stream: the factor-graph tracker (rovar-graph, online) on live measurement
// streams, for on-device use: measurement lines in on stdin, one estimate line out on
// stdout per smoother update.
//
// Input: one measurement per line in the line protocol of rovar/io/stream_line.hpp
//   uwb,t,agent,anchor,range[,cir_power,preamble_count,rx_power,fp_power]
//   vo,t,agent,x,y,yaw,keypoints[,z]
//   imu,t,agent,ax,ay,az,gx,gy,gz
//   peer,t,agent,peer,range          (with --joint only)
// An empty rx_power is derived from cir_power and preamble_count (DW1000, meta.yaml's
// prf_mhz) as the uwb.csv reader does. Each stream (kind and agent) must be in
// non-decreasing time; streams are expected roughly in time order with each other
// (graph/online_inputs.hpp). Empty lines and lines starting with '#' are skipped. The
// IMU is fused where the window fuses it (a known tag height, graph::WindowFusesImu, and
// an imu factor in the configuration); else its lines are counted and go nowhere.
//
// Each agent has its own window smoother (as each device would), or with --joint one
// window holds every agent, and the inter-agent ranges become factors.
//
// Output, one line per update of a window smoother, flushed at once:
//   t,agent,x,y,yaw,cov_xx,cov_xy,cov_yy
// the agent's newest pose (world frame, m, rad) at node time t (s, 9 decimals) and its
// (x, y) covariance (m^2; the three fields are empty when no covariance was computed).
// An estimate whose position is undetermined (window max_output_sigma_m) or out of every
// anchor's reach is withheld and counted.
//
// A malformed line gives one error line on stderr, "rovar stream: stdin:LINE: field NAME
// (column C): ...; line skipped" (the first 20), a line longer than --max-line one too;
// a measurement the node inputs reject (late, duplicate, far ahead of the clock, unknown
// anchor, out of the physical bounds, unlisted agent or one over --max-agents, peer
// without --joint) gives one line too (the first 20). All are counted, and a summary goes
// to stderr at EOF, with the per-line and per-update latency (median, p99: a bounded
// quantile sketch, so memory stays flat over any run). The exit status is 0 unless the
// setup (flags, files) fails.

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "io/csv.hpp"
#include "rovar/error.hpp"
#include "rovar/eval/quantile_sketch.hpp"
#include "rovar/graph/graph_config.hpp"
#include "rovar/graph/online_inputs.hpp"
#include "rovar/graph/smoother.hpp"
#include "rovar/io/meta_yaml.hpp"
#include "rovar/io/stream_line.hpp"
#include "rovar/recording.hpp"
#include "rovar/trackers/rf_tracker.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar::app {
namespace {

constexpr int kMaxRejectionLines = 20;

// What the loop counted, for the summary.
struct StreamCounts {
  int64_t lines = 0, malformed = 0, rejected = 0, unlisted = 0, without_joint = 0;
  int64_t estimates = 0, unreachable = 0;
};

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

std::string FormatG(double value) {
  char buffer[32];  // %.6g of any double: at most 13 characters
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

// t,agent,x,y,yaw,cov_xx,cov_xy,cov_yy and the newline (no fixed-size buffer: any value).
std::string FormatEstimate(const graph::NodeEstimate& e) {
  std::string out = io::FormatSecondsNs(e.t_ns) + "," + e.agent + "," + io::FormatFixed(e.x, 6) +
                    "," + io::FormatFixed(e.y, 6) + "," + io::FormatFixed(e.yaw, 6) + ",";
  if (e.cov) {
    out += FormatG((*e.cov)(0, 0)) + "," + FormatG((*e.cov)(0, 1)) + "," + FormatG((*e.cov)(1, 1));
  } else {
    out += ",";
  }
  return out + "\n";
}

std::string Summary(const StreamCounts& counts,
                    bool imu_fused,
                    const graph::OnlineInputReport& report,
                    const graph::SmootherStats& stats,
                    const eval::QuantileSketch& line_ms,
                    const eval::QuantileSketch& update_ms) {
  std::ostringstream out;
  out << "rovar stream: " << counts.lines << " lines: " << report.uwb << " uwb, " << report.vo
      << " vo, " << report.imu << " imu" << (imu_fused || report.imu == 0 ? "" : " (not fused)")
      << ", " << report.peer << " peer accepted; " << counts.malformed << " malformed; "
      << counts.rejected << " rejected (late " << report.late << ", duplicate " << report.duplicate
      << ", unknown anchor " << report.unknown_anchor << ", invalid " << report.invalid
      << ", ahead of the clock " << report.ahead << ", over the agent cap " << report.over_agent_cap
      << ", unlisted agent " << counts.unlisted << ", peer without --joint " << counts.without_joint
      << "); " << report.clock_jumps << " clock jumps; " << stats.nodes << " nodes ("
      << report.inputs.fill_nodes << " fixed-rate, " << report.vo_timeouts
      << " without VO in time, " << report.imu_timeouts << " without the IMU in time, "
      << report.inputs.restarts << " restarts after a gap), " << counts.estimates
      << " estimates (withheld: " << stats.withheld << " undetermined, " << counts.unreachable
      << " out of the anchors' reach); ";
  char latency[256];
  std::snprintf(latency, sizeof(latency),
                "per line: median %.3f ms, p99 %.3f ms, max %.3f ms; per update: median %.3f ms, "
                "p99 %.3f ms",
                line_ms.Quantile(50), line_ms.Quantile(99), line_ms.max(), update_ms.Quantile(50),
                update_ms.Quantile(99));
  out << latency;
  return out.str();
}

// Lines in, estimates out: parse, route to the node inputs, update the windows, write what
// is determined and within the anchors' reach; everything else reported and counted.
struct StreamLoop {
  StreamLoop(graph::OnlineInputs& inputs_in,
             graph::AgentWindows& windows_in,
             const std::set<std::string>& listed_in,
             bool joint_in,
             size_t max_line_bytes_in,
             double max_range_m_in)
      : inputs(inputs_in),
        windows(windows_in),
        listed(listed_in),
        joint(joint_in),
        max_line_bytes(max_line_bytes_in),
        max_range_m(max_range_m_in) {}

  graph::OnlineInputs& inputs;
  graph::AgentWindows& windows;
  const std::set<std::string>& listed;  // empty: any agent
  bool joint = false;
  size_t max_line_bytes = 0;
  double max_range_m = 0.0;
  StreamCounts counts;
  eval::QuantileSketch line_ms, update_ms;

  void Run(std::istream& in) {
    io::LineReader lines(in, "stdin", max_line_bytes);
    std::string line;
    bool overlong = false;
    while (lines.Next(&line, &overlong)) {
      ++counts.lines;
      if (overlong) {
        ++counts.malformed;
        std::cerr << "rovar stream: stdin:" << counts.lines << ": line longer than "
                  << max_line_bytes << " bytes (--max-line); line skipped\n";
        continue;
      }
      const std::string_view text = io::Trim(line);
      if (text.empty() || text.front() == '#') continue;
      const auto start = std::chrono::steady_clock::now();
      Take(text);
      line_ms.Add(MillisecondsSince(start));
    }
    inputs.Finish();
    for (const graph::NodeInput& node : inputs.Pop()) Update(node);
  }

  void Take(std::string_view text) {
    io::StreamMeasurement m;
    io::StreamLineError error;
    if (!io::ParseStreamLine(text, &m, &error)) {
      ++counts.malformed;
      if (counts.malformed <= kMaxRejectionLines) {
        std::cerr << "rovar stream: stdin:" << counts.lines << ": field " << error.field
                  << " (column " << error.column << "): " << error.message << "; line skipped"
                  << (counts.malformed == kMaxRejectionLines ? " (further ones only counted)" : "")
                  << "\n";
      }
      return;
    }
    if (!listed.empty() && listed.count(m.agent()) == 0) {
      ++counts.unlisted;
      Reject("agent " + io::QuoteForError(m.agent()) + " is not listed (--agents / meta.yaml)");
      return;
    }
    if (m.kind == io::StreamMeasurement::Kind::kPeer && !joint) {
      ++counts.without_joint;
      Reject("inter-agent ranges need --joint (one window for all agents)");
      return;
    }
    std::string why;
    if (!Push(m, &why)) Reject(why);
    for (const graph::NodeInput& node : inputs.Pop()) Update(node);
  }

  bool Push(const io::StreamMeasurement& m, std::string* why) {
    switch (m.kind) {
      case io::StreamMeasurement::Kind::kUwb:
        return inputs.Push(m.uwb, why);
      case io::StreamMeasurement::Kind::kVo:
        return inputs.Push(m.vo, why);
      case io::StreamMeasurement::Kind::kImu:
        return inputs.Push(m.imu, why);
      case io::StreamMeasurement::Kind::kPeer:
        return inputs.Push(m.peer, why);
    }
    return false;
  }

  void Update(const graph::NodeInput& node) {
    const auto start = std::chrono::steady_clock::now();
    const std::optional<graph::NodeEstimate> e = windows.Update(node);
    update_ms.Add(MillisecondsSince(start));
    if (!e) return;
    if (!WithinReach(e->x, e->y, inputs.anchors(), max_range_m)) {
      ++counts.unreachable;  // nonsense, whatever made it: withheld
      return;
    }
    const std::string out = FormatEstimate(*e);
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fflush(stdout);
    ++counts.estimates;
  }

  void Reject(const std::string& message) {
    ++counts.rejected;
    if (counts.rejected <= kMaxRejectionLines) {
      std::cerr << "rovar stream: stdin:" << counts.lines << ": rejected: " << message
                << (counts.rejected == kMaxRejectionLines ? " (further rejections only counted)"
                                                          : "")
                << "\n";
    }
  }
};

}  // namespace

int RunStream(const Flags& flags) {
  // --- setup: anything wrong here is a DataError (one line, exit 1) -------------------
  const std::string config_path = ResolvePath(flags.Get("graph-config"));
  const graph::GraphConfig config = graph::LoadGraphConfig(config_path);
  if (!flags.Has("anchors")) {
    throw DataError("--anchors anchors.csv is required (the UWB anchor positions)");
  }
  const std::string anchors_path = ResolvePath(flags.Get("anchors"));
  std::vector<Anchor> anchors = ReadAnchorsCsv(anchors_path);
  RecordingMeta meta;
  if (flags.Has("meta")) meta = io::ReadRecordingMeta(ResolvePath(flags.Get("meta")));
  std::vector<std::string> agents = meta.agents;
  if (flags.Has("agents")) agents = flags.GetAll("agents");
  const factors::TagMount mount = graph::TagMountOf(meta);
  const std::map<std::string, factors::TagMount> mounts = graph::TagMounts(meta, agents);
  const std::set<std::string> listed(agents.begin(), agents.end());

  TrackerConfig selection_config;
  if (flags.Has("selector")) selection_config["selector"] = ResolvePath(flags.Get("selector"));
  if (flags.Has("map")) selection_config["map"] = ResolvePath(flags.Get("map"));
  TrackerAnchorSelection selection;
  selection.Load("stream", selection_config);

  graph::GraphInputOptions input_options;
  input_options.select = selection.Select();
  input_options.wall_map = selection.map();
  input_options.fill_rate_hz = config.fill_rate_hz;
  input_options.horizon_s = config.horizon_s;
  input_options.vo.deltas.max_gap_s = config.vo_gap_s;
  input_options.vo.deltas.gap_intervals = config.vo_gap_intervals;
  input_options.with_imu = config.factors.Has("imu") && graph::WindowFusesImu(mount);
  graph::OnlineInputOptions online_options;
  online_options.vo_wait_s = flags.GetDouble("vo-wait");
  online_options.max_ahead_s = flags.GetDouble("max-ahead");
  online_options.max_agents = flags.GetInt("max-agents");
  const int max_line = flags.GetInt("max-line");
  if (max_line < 64) throw DataError("--max-line must be >= 64 bytes");
  const size_t max_line_bytes = static_cast<size_t>(max_line);
  graph::OnlineInputs inputs(std::move(anchors), graph::OnlineInputSettings::FromMeta(meta),
                             input_options, online_options);
  // One window per agent (each device runs its own), or one for all with --joint, where
  // the inter-agent ranges become factors (as rovar track --online with inter-agent data).
  const bool joint = flags.Has("joint");
  graph::AgentWindows windows(config.smoother, config.factors, mounts, joint);

  std::string factor_names;
  for (const auto& [name, params] : config.factors.factors) {
    factor_names += (factor_names.empty() ? "" : ", ") + name;
  }
  std::ostringstream height;
  if (mount.height_state && mount.height_sigma_m == 0.0) {
    height << "estimated";
  } else {
    height << mount.tag_height_m << " m";
    if (mount.height_state) height << " (std " << mount.height_sigma_m << " m)";
  }
  std::string agent_names;
  for (const std::string& agent : agents) agent_names += (agent_names.empty() ? "" : ",") + agent;
  std::cerr << "rovar stream: " << config_path << " (window lag " << config.smoother.lag_s
            << " s, fixed-rate nodes " << config.fill_rate_hz << " Hz, factors " << factor_names
            << "); " << anchors_path << "; tag height " << height.str() << "; agents "
            << (agent_names.empty() ? "any" : agent_names) << "; selector "
            << (selection.has_selector() ? flags.Get("selector") : "none") << "; VO wait "
            << online_options.vo_wait_s << " s; IMU "
            << (input_options.with_imu ? "fused" : "not fused") << "; "
            << (joint ? "one window for all agents" : "a window per agent") << "\n";

  // --- the loop: never throws on data; memory bounded whatever the input -------------
  StreamLoop loop(inputs, windows, listed, joint, max_line_bytes, online_options.max_range_m);
  loop.Run(std::cin);
  windows.Finish();
  std::cerr << Summary(loop.counts, input_options.with_imu, inputs.report(), windows.stats(),
                       loop.line_ms, loop.update_ms)
            << "\n";
  return 0;
}

}  // namespace rovar::app
