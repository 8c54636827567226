// WriteRecording: writes a recording folder (include/rovar/recording.hpp).
//
// Output is byte-deterministic: rows are stably sorted by (t, agent[, anchor|peer]) as
// the reader sorts them, times are seconds with exactly 9 decimals (integer
// arithmetic), and numbers use fixed precision with snprintf (C locale):
//   %.6f  positions, ranges [m], yaw [rad], IMU [m/s^2, rad/s]
//   %.3f  rx_power and fp_power [dBm]
//   cir_power and preamble_count (raw DW1000 register values) in their shortest exact
//   form (std::to_chars), so that any positive value read back stays positive
// Empty optional fields stay empty; rx_power is left empty when it was derived from C
// and N on read (rx_power_derived), so write -> read -> write is byte-identical.
// anchors.csv, uwb.csv and meta.yaml are always written; the optional files only for
// non-empty streams (an existing optional file is removed otherwise, so the folder
// never mixes two recordings). gt.csv has a z column only when some sample has z.

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <tuple>

#include "io/csv.hpp"
#include "rovar/error.hpp"
#include "rovar/io/meta_yaml.hpp"
#include "rovar/recording.hpp"

namespace rovar {
namespace {

namespace fs = std::filesystem;
using io::FormatFixed;
using io::FormatSecondsNs;

std::string M(double value) { return FormatFixed(value, 6); }
std::string P(const std::optional<double>& value) {
  return value ? FormatFixed(*value, 3) : std::string();
}
std::string Exact(const std::optional<double>& value) {
  if (!value) return std::string();
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), *value);
  return std::string(buf, result.ptr);
}

template <typename T, typename Key>
std::vector<const T*> SortedBy(const std::vector<T>& items, Key key) {
  std::vector<const T*> out;
  out.reserve(items.size());
  for (const T& item : items) out.push_back(&item);
  std::stable_sort(out.begin(), out.end(),
                   [&](const T* a, const T* b) { return key(*a) < key(*b); });
  return out;
}

// Joins fields with ',' and ends the line.
void AddRow(std::string* out, std::initializer_list<std::string> fields) {
  bool first = true;
  for (const std::string& field : fields) {
    if (!first) *out += ',';
    *out += field;
    first = false;
  }
  *out += '\n';
}

std::string AnchorsCsv(const std::vector<Anchor>& anchors) {
  std::string out = "anchor,x,y,z\n";
  for (const Anchor& a : anchors) {
    AddRow(&out, {a.id, M(a.p_w_anchor.x()), M(a.p_w_anchor.y()), M(a.p_w_anchor.z())});
  }
  return out;
}

std::string UwbCsv(const std::vector<UwbRange>& uwb) {
  std::string out = "t,agent,anchor,range,cir_power,preamble_count,rx_power,fp_power\n";
  for (const UwbRange* r :
       SortedBy(uwb, [](const UwbRange& r) { return std::tie(r.t_ns, r.agent, r.anchor); })) {
    AddRow(&out, {FormatSecondsNs(r->t_ns), r->agent, r->anchor, M(r->range_m), Exact(r->cir_power),
                  Exact(r->preamble_count),
                  r->rx_power_derived ? std::string() : P(r->rx_power_dbm), P(r->fp_power_dbm)});
  }
  return out;
}

std::string VoCsv(const std::vector<VoSample>& vo) {
  const bool has_z = std::any_of(vo.begin(), vo.end(), [](const VoSample& s) { return s.z; });
  std::string out = has_z ? "t,agent,x,y,yaw,keypoints,z\n" : "t,agent,x,y,yaw,keypoints\n";
  for (const VoSample* s :
       SortedBy(vo, [](const VoSample& s) { return std::tie(s.t_ns, s.agent); })) {
    const std::string keypoints = s->visual() ? std::to_string(s->keypoints) : std::string();
    if (has_z) {
      AddRow(&out, {FormatSecondsNs(s->t_ns), s->agent, M(s->x), M(s->y), M(s->yaw), keypoints,
                    s->z ? M(*s->z) : std::string()});
    } else {
      AddRow(&out, {FormatSecondsNs(s->t_ns), s->agent, M(s->x), M(s->y), M(s->yaw), keypoints});
    }
  }
  return out;
}

std::string ImuCsv(const std::vector<ImuSample>& imu) {
  std::string out = "t,agent,ax,ay,az,gx,gy,gz\n";
  for (const ImuSample* s :
       SortedBy(imu, [](const ImuSample& s) { return std::tie(s.t_ns, s.agent); })) {
    AddRow(&out, {FormatSecondsNs(s->t_ns), s->agent, M(s->acc.x()), M(s->acc.y()), M(s->acc.z()),
                  M(s->gyro.x()), M(s->gyro.y()), M(s->gyro.z())});
  }
  return out;
}

std::string InterAgentCsv(const std::vector<InterAgentRange>& ranges) {
  std::string out = "t,agent,peer,range\n";
  for (const InterAgentRange* r : SortedBy(
           ranges, [](const InterAgentRange& r) { return std::tie(r.t_ns, r.agent, r.peer); })) {
    AddRow(&out, {FormatSecondsNs(r->t_ns), r->agent, r->peer, M(r->range_m)});
  }
  return out;
}

std::string GtCsv(const std::vector<GtSample>& gt) {
  const bool has_z = std::any_of(gt.begin(), gt.end(), [](const GtSample& s) { return s.z; });
  std::string out = has_z ? "t,agent,x,y,z\n" : "t,agent,x,y\n";
  for (const GtSample* s :
       SortedBy(gt, [](const GtSample& s) { return std::tie(s.t_ns, s.agent); })) {
    if (has_z) {
      AddRow(&out, {FormatSecondsNs(s->t_ns), s->agent, M(s->x), M(s->y),
                    s->z ? M(*s->z) : std::string()});
    } else {
      AddRow(&out, {FormatSecondsNs(s->t_ns), s->agent, M(s->x), M(s->y)});
    }
  }
  return out;
}

std::string UwbTruthCsv(const std::vector<UwbRangeTruth>& truth) {
  std::string out = "t,agent,anchor,nlos,walls_crossed,true_range\n";
  for (const UwbRangeTruth* r : SortedBy(
           truth, [](const UwbRangeTruth& r) { return std::tie(r.t_ns, r.agent, r.anchor); })) {
    AddRow(&out, {FormatSecondsNs(r->t_ns), r->agent, r->anchor, r->nlos ? "1" : "0",
                  std::to_string(r->walls_crossed), M(r->true_range_m)});
  }
  return out;
}

}  // namespace

void WriteVoCsv(const std::vector<VoSample>& vo, const std::string& path) {
  io::WriteWholeFile(path, VoCsv(vo));
}

void WriteRecording(const Recording& recording, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw DataError(dir, 0, 0, "", "cannot create recording folder: " + ec.message());
  }
  const auto path_of = [&](const std::string& name) { return (fs::path(dir) / name).string(); };
  // meta.yaml (required) goes first and comes back last: a write cut short in between
  // leaves a folder no reader takes for a recording, never a mix of old and new files.
  fs::remove(path_of("meta.yaml"), ec);
  if (ec) throw DataError(path_of("meta.yaml"), 0, 0, "", "cannot remove: " + ec.message());
  io::WriteWholeFile(path_of("anchors.csv"), AnchorsCsv(recording.anchors));
  io::WriteWholeFile(path_of("uwb.csv"), UwbCsv(recording.uwb));

  // Optional files: written when non-empty, removed otherwise.
  const auto optional_file = [&](const std::string& name, bool empty, auto format) {
    const std::string path = path_of(name);
    if (!empty) {
      io::WriteWholeFile(path, format());
      return;
    }
    std::error_code remove_ec;
    fs::remove(path, remove_ec);
    if (remove_ec)
      throw DataError(path, 0, 0, "", "cannot remove stale file: " + remove_ec.message());
  };
  optional_file("vo.csv", recording.vo.empty(), [&] { return VoCsv(recording.vo); });
  optional_file("imu.csv", recording.imu.empty(), [&] { return ImuCsv(recording.imu); });
  optional_file("inter_agent_uwb.csv", recording.inter_agent.empty(),
                [&] { return InterAgentCsv(recording.inter_agent); });
  optional_file("gt.csv", recording.gt.empty(), [&] { return GtCsv(recording.gt); });
  optional_file("uwb_truth.csv", recording.uwb_truth.empty(),
                [&] { return UwbTruthCsv(recording.uwb_truth); });
  io::WriteRecordingMeta(recording.meta, path_of("meta.yaml"));
}

}  // namespace rovar
