// rovar stream: the factor-graph tracker (rovar-graph, online) on live measurement
// streams, for on-device use: measurement lines in on stdin, one estimate line out on
// stdout per smoother update.
//
// Input, one measurement per line, comma-separated (spaces and tabs around a field are
// ignored, a CR before the newline too); times in seconds as in the recording CSV files
// (DESIGN.md: [+]DIGITS[.DIGITS], at most 9 decimals), metres, radians:
//   uwb,t,agent,anchor,range[,cir_power,preamble_count,rx_power,fp_power]
//   vo,t,agent,x,y,yaw,keypoints
//   peer,t,agent,peer,range          (with --joint only)
// The optional uwb fields may be left out or empty; an empty rx_power is derived from
// cir_power and preamble_count (DW1000, meta.yaml's prf_mhz) as the uwb.csv reader does.
// Each stream (kind and agent) must be in non-decreasing time; streams are expected
// roughly in time order with each other (graph/online_inputs.hpp). Empty lines and lines
// starting with '#' are skipped.
//
// Each agent has its own window smoother (as each device would), or with --joint one
// window holds every agent, and the inter-agent ranges become factors.
//
// Output, one line per update of a window smoother, flushed at once:
//   t,agent,x,y,yaw,cov_xx,cov_xy,cov_yy
// the agent's newest pose (world frame, m, rad) at node time t (s, 9 decimals) and its
// (x, y) covariance (m^2; the three fields are empty when no covariance was computed).
//
// A malformed line gives one error line on stderr, "rovar stream: stdin:LINE: field NAME
// (column C): ...; line skipped", and is skipped; a measurement the node inputs reject
// (late, duplicate, unknown anchor, unlisted agent, peer without --joint) gives one line
// too (the first 20). Both are counted, and a summary goes to stderr at EOF, with the
// per-line latency. The exit status is 0 unless the setup (flags, files) fails.

#include <glog/logging.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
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
#include "rovar/eval/metrics.hpp"
#include "rovar/graph/graph_config.hpp"
#include "rovar/graph/online_inputs.hpp"
#include "rovar/graph/smoother.hpp"
#include "rovar/io/meta_yaml.hpp"
#include "rovar/recording.hpp"
#include "rovar/trackers/rf_tracker.hpp"

namespace rovar::app {
namespace {

constexpr int kMaxRejectionLines = 20;

// A bad field of a line: column is 1-based.
struct FieldError {
  int column = 0;
  std::string field;
  std::string message;
};

// Fields split at ',' and trimmed (as the CSV readers; io::Trim also drops a '\r').
std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(io::Trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

// The recording readers' parsers (src/io/csv.hpp), with the same formats and messages.
bool ParseTime(std::string_view text, int64_t* t_ns, std::string* error) {
  return io::ParseSecondsToNs(text, /*lenient=*/false, t_ns, error);
}

bool ParseDouble(std::string_view text, double* value, std::string* error) {
  return io::ParseFiniteDouble(text, value, error);
}

bool ParseCount(std::string_view text, int* value, std::string* error) {
  int64_t v = 0;
  if (!io::ParseInt64(text, &v, error)) return false;
  if (v < 0 || v > std::numeric_limits<int>::max()) {
    *error = "expected a non-negative integer, got " + io::QuoteForError(text);
    return false;
  }
  *value = static_cast<int>(v);
  return true;
}

bool ParseId(std::string_view text, std::string* id, std::string* error) {
  if (!io::IsValidId(text)) {
    *error = "expected an id (1-64 of A-Z a-z 0-9 _ . : -), got " + io::QuoteForError(text);
    return false;
  }
  *id = std::string(text);
  return true;
}

// One parsed input line.
struct Measurement {
  enum class Kind { kUwb, kVo, kPeer } kind = Kind::kUwb;
  UwbRange uwb;
  VoSample vo;
  InterAgentRange peer;
  const std::string& agent() const {
    return kind == Kind::kUwb ? uwb.agent : kind == Kind::kVo ? vo.agent : peer.agent;
  }
};

// Parses one line; false with *error naming the field.
bool ParseLine(std::string_view line, Measurement* m, FieldError* error) {
  const std::vector<std::string_view> f = SplitFields(line);
  static const std::vector<std::string> kUwb = {"kind",           "t",        "agent",
                                                "anchor",         "range",    "cir_power",
                                                "preamble_count", "rx_power", "fp_power"};
  static const std::vector<std::string> kVo = {"kind", "t", "agent", "x", "y", "yaw", "keypoints"};
  static const std::vector<std::string> kPeer = {"kind", "t", "agent", "peer", "range"};
  const std::vector<std::string>* names = nullptr;
  size_t min_fields = 0;
  if (f[0] == "uwb") {
    m->kind = Measurement::Kind::kUwb;
    names = &kUwb;
    min_fields = 5;
  } else if (f[0] == "vo") {
    m->kind = Measurement::Kind::kVo;
    names = &kVo;
    min_fields = 7;
  } else if (f[0] == "peer") {
    m->kind = Measurement::Kind::kPeer;
    names = &kPeer;
    min_fields = 5;
  } else {
    *error = {1, "kind", "expected uwb, vo or peer, got " + io::QuoteForError(f[0])};
    return false;
  }
  if (f.size() < min_fields || f.size() > names->size()) {
    const std::string expected =
        "expected " +
        (min_fields == names->size()
             ? std::to_string(min_fields)
             : std::to_string(min_fields) + " to " + std::to_string(names->size())) +
        " fields for " + std::string(f[0]) + ", got " + std::to_string(f.size());
    if (f.size() < min_fields) {
      *error = {static_cast<int>(f.size()) + 1, (*names)[f.size()], "missing (" + expected + ")"};
    } else {
      *error = {static_cast<int>(names->size()) + 1, "(extra)",
                "too many fields (" + expected + ")"};
    }
    return false;
  }
  std::string why;
  const auto fail = [&](size_t column) {
    *error = {static_cast<int>(column) + 1, (*names)[column], why};
    return false;
  };
  const auto number = [&](size_t column, double* value) {
    return ParseDouble(f[column], value, &why);
  };
  const auto optional_number = [&](size_t column, std::optional<double>* value) {
    if (column >= f.size() || f[column].empty()) return true;
    double v = 0.0;
    if (!ParseDouble(f[column], &v, &why)) return false;
    *value = v;
    return true;
  };
  int64_t t_ns = 0;
  std::string agent;
  if (!ParseTime(f[1], &t_ns, &why)) return fail(1);
  if (!ParseId(f[2], &agent, &why)) return fail(2);
  switch (m->kind) {
    case Measurement::Kind::kUwb: {
      UwbRange& r = m->uwb;
      r.t_ns = t_ns;
      r.agent = agent;
      if (!ParseId(f[3], &r.anchor, &why)) return fail(3);
      if (!number(4, &r.range_m)) return fail(4);
      if (r.range_m < 0.0) {
        why = "negative range";
        return fail(4);
      }
      for (size_t c = 5; c <= 8; ++c) {
        std::optional<double>* target = c == 5   ? &r.cir_power
                                        : c == 6 ? &r.preamble_count
                                        : c == 7 ? &r.rx_power_dbm
                                                 : &r.fp_power_dbm;
        if (!optional_number(c, target)) return fail(c);
        if (c <= 6 && *target && !(**target > 0.0)) {
          why = "expected a positive number";
          return fail(c);
        }
      }
      return true;
    }
    case Measurement::Kind::kVo: {
      VoSample& s = m->vo;
      s.t_ns = t_ns;
      s.agent = agent;
      if (!number(3, &s.x)) return fail(3);
      if (!number(4, &s.y)) return fail(4);
      if (!number(5, &s.yaw)) return fail(5);
      if (!ParseCount(f[6], &s.keypoints, &why)) return fail(6);
      return true;
    }
    case Measurement::Kind::kPeer: {
      InterAgentRange& r = m->peer;
      r.t_ns = t_ns;
      r.agent = agent;
      if (!ParseId(f[3], &r.peer, &why)) return fail(3);
      if (r.peer == r.agent) {
        why = "peer equals agent " + io::QuoteForError(agent);
        return fail(3);
      }
      if (!number(4, &r.range_m)) return fail(4);
      if (r.range_m < 0.0) {
        why = "negative range";
        return fail(4);
      }
      return true;
    }
  }
  return false;
}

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
  // The smoother takes the mounts up front; an agent it does not know gets the default
  // mount (height 0), so with a mount from meta.yaml the agents must be named.
  if (agents.empty() && (mount.tag_height_m != 0.0 || !mount.p_b_tag.isZero())) {
    throw DataError(
        "meta.yaml gives the tag mount but no agents; name them with --agents A,B (the "
        "window smoother needs every agent's mount up front)");
  }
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
  graph::OnlineInputOptions online_options;
  online_options.vo_wait_s = flags.GetDouble("vo-wait");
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
  std::string agent_names;
  for (const std::string& agent : agents) agent_names += (agent_names.empty() ? "" : ",") + agent;
  std::cerr << "rovar stream: " << config_path << " (window lag " << config.smoother.lag_s
            << " s, fixed-rate nodes " << config.fill_rate_hz << " Hz, factors " << factor_names
            << "); " << anchors_path << "; tag height " << mount.tag_height_m << " m; agents "
            << (agent_names.empty() ? "any" : agent_names) << "; selector "
            << (selection.has_selector() ? flags.Get("selector") : "none") << "; VO wait "
            << online_options.vo_wait_s << " s; "
            << (joint ? "one window for all agents" : "a window per agent") << "\n";

  // --- the loop: never throws on data -------------------------------------------------
  int lines = 0, malformed = 0, rejected = 0, unlisted = 0, without_joint = 0, estimates = 0;
  std::vector<double> line_ms, update_ms;
  const auto update = [&](const graph::NodeInput& node) {
    const auto start = std::chrono::steady_clock::now();
    const std::optional<graph::NodeEstimate> e = windows.Update(node);
    update_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    if (!e) return;
    char buffer[256];
    if (e->cov) {
      const Eigen::Matrix3d& c = *e->cov;
      std::snprintf(buffer, sizeof(buffer), "%s,%s,%.6f,%.6f,%.6f,%.6g,%.6g,%.6g\n",
                    io::FormatSecondsNs(e->t_ns).c_str(), e->agent.c_str(), e->x, e->y, e->yaw,
                    c(0, 0), c(0, 1), c(1, 1));
    } else {
      std::snprintf(buffer, sizeof(buffer), "%s,%s,%.6f,%.6f,%.6f,,,\n",
                    io::FormatSecondsNs(e->t_ns).c_str(), e->agent.c_str(), e->x, e->y, e->yaw);
    }
    std::fputs(buffer, stdout);
    std::fflush(stdout);
    ++estimates;
  };
  const auto report_rejection = [&](const std::string& message) {
    ++rejected;
    if (rejected <= kMaxRejectionLines) {
      std::cerr << "rovar stream: stdin:" << lines << ": rejected: " << message
                << (rejected == kMaxRejectionLines ? " (further rejections only counted)" : "")
                << "\n";
    }
  };
  std::string line;
  while (std::getline(std::cin, line)) {
    ++lines;
    const auto start = std::chrono::steady_clock::now();
    const std::string_view text = io::Trim(line);
    if (text.empty() || text.front() == '#') continue;
    Measurement m;
    FieldError error;
    if (!ParseLine(text, &m, &error)) {
      ++malformed;
      std::cerr << "rovar stream: stdin:" << lines << ": field " << error.field << " (column "
                << error.column << "): " << error.message << "; line skipped\n";
      continue;
    }
    if (!listed.empty() && listed.count(m.agent()) == 0) {
      ++unlisted;
      report_rejection("agent " + io::QuoteForError(m.agent()) +
                       " is not listed (--agents / meta.yaml)");
      continue;
    }
    if (m.kind == Measurement::Kind::kPeer && !joint) {
      ++without_joint;
      report_rejection("inter-agent ranges need --joint (one window for all agents)");
      continue;
    }
    std::string why;
    const bool accepted = m.kind == Measurement::Kind::kUwb  ? inputs.Push(m.uwb, &why)
                          : m.kind == Measurement::Kind::kVo ? inputs.Push(m.vo, &why)
                                                             : inputs.Push(m.peer, &why);
    if (!accepted) report_rejection(why);
    for (const graph::NodeInput& node : inputs.Pop()) update(node);
    line_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
  }
  inputs.Finish();
  for (const graph::NodeInput& node : inputs.Pop()) update(node);

  const graph::OnlineInputReport& report = inputs.report();
  const int nodes = windows.stats().nodes;
  std::sort(line_ms.begin(), line_ms.end());
  std::sort(update_ms.begin(), update_ms.end());
  const auto quantile = [](const std::vector<double>& sorted, double q) {
    return sorted.empty() ? 0.0 : eval::Percentile(sorted, q);
  };
  char latency[256];
  std::snprintf(latency, sizeof(latency),
                "per line: median %.3f ms, p99 %.3f ms, max %.3f ms; per update: median %.3f ms, "
                "p99 %.3f ms",
                quantile(line_ms, 50), quantile(line_ms, 99), quantile(line_ms, 100),
                quantile(update_ms, 50), quantile(update_ms, 99));
  std::cerr << "rovar stream: " << lines << " lines: " << report.uwb << " uwb, " << report.vo
            << " vo, " << report.peer << " peer accepted; " << malformed << " malformed; "
            << rejected << " rejected (late " << report.late << ", duplicate " << report.duplicate
            << ", unknown anchor " << report.unknown_anchor << ", invalid " << report.invalid
            << ", unlisted agent " << unlisted << ", peer without --joint " << without_joint
            << "); " << nodes << " nodes (" << report.inputs.fill_nodes << " fixed-rate, "
            << report.vo_timeouts << " without VO in time), " << estimates << " estimates; "
            << latency << "\n";
  return 0;
}

}  // namespace rovar::app
