#include "rovar/io/stream_line.hpp"

#include <limits>
#include <optional>
#include <vector>

#include "io/csv.hpp"

namespace rovar::io {
namespace {

// Fields split at ',' and trimmed (as the CSV readers; Trim also drops a '\r').
std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

// The recording readers' parsers (src/io/csv.hpp), with the same formats and messages.
bool ParseTime(std::string_view text, int64_t* t_ns, std::string* error) {
  return ParseSecondsToNs(text, /*lenient=*/false, t_ns, error);
}

bool ParseDouble(std::string_view text, double* value, std::string* error) {
  return ParseFiniteDouble(text, value, error);
}

bool ParseCount(std::string_view text, int* value, std::string* error) {
  int64_t v = 0;
  if (!ParseInt64(text, &v, error)) return false;
  if (v < 0 || v > std::numeric_limits<int>::max()) {
    *error = "expected a non-negative integer, got " + QuoteForError(text);
    return false;
  }
  *value = static_cast<int>(v);
  return true;
}

bool ParseId(std::string_view text, std::string* id, std::string* error) {
  if (!IsValidId(text)) {
    *error = "expected an id (1-64 of A-Z a-z 0-9 _ . : -), got " + QuoteForError(text);
    return false;
  }
  *id = std::string(text);
  return true;
}

// One line's fields with their names, and the first error found in them.
struct Fields {
  std::vector<std::string_view> f;
  const std::vector<std::string>* names = nullptr;
  StreamLineError* error = nullptr;
  std::string why;

  bool Fail(size_t column) {
    *error = {static_cast<int>(column) + 1, (*names)[column], why};
    return false;
  }
  bool Number(size_t column, double* value) {
    return ParseDouble(f[column], value, &why) || Fail(column);
  }
  bool Positive(size_t column, double* value) {
    if (!Number(column, value)) return false;
    if (*value > 0.0) return true;
    why = "expected a number > 0";
    return Fail(column);
  }
  bool OptionalNumber(size_t column, std::optional<double>* value) {
    if (column >= f.size() || f[column].empty()) return true;
    double v = 0.0;
    if (!ParseDouble(f[column], &v, &why)) return Fail(column);
    *value = v;
    return true;
  }
  bool Id(size_t column, std::string* id) { return ParseId(f[column], id, &why) || Fail(column); }
};

bool ParseUwb(Fields* in, UwbRange* r) {
  if (!in->Id(3, &r->anchor) || !in->Positive(4, &r->range_m)) return false;
  for (size_t c = 5; c <= 8; ++c) {
    std::optional<double>* target = c == 5   ? &r->cir_power
                                    : c == 6 ? &r->preamble_count
                                    : c == 7 ? &r->rx_power_dbm
                                             : &r->fp_power_dbm;
    if (!in->OptionalNumber(c, target)) return false;
    if (c <= 6 && *target && !(**target > 0.0)) {
      in->why = "expected a positive number";
      return in->Fail(c);
    }
  }
  return true;
}

bool ParseVo(Fields* in, VoSample* s) {
  if (!in->Number(3, &s->x) || !in->Number(4, &s->y) || !in->Number(5, &s->yaw)) return false;
  if (in->f[6].empty()) {
    s->keypoints = VoSample::kNotVisual;
  } else if (!ParseCount(in->f[6], &s->keypoints, &in->why)) {
    return in->Fail(6);
  }
  s->z.reset();
  return in->OptionalNumber(7, &s->z);
}

bool ParseImu(Fields* in, ImuSample* s) {
  for (int k = 0; k < 3; ++k) {
    if (!in->Number(3 + k, &s->acc[k])) return false;
  }
  for (int k = 0; k < 3; ++k) {
    if (!in->Number(6 + k, &s->gyro[k])) return false;
  }
  return true;
}

bool ParsePeer(Fields* in, InterAgentRange* r) {
  if (!in->Id(3, &r->peer)) return false;
  if (r->peer == r->agent) {
    in->why = "peer equals agent " + QuoteForError(r->agent);
    return in->Fail(3);
  }
  return in->Positive(4, &r->range_m);
}

}  // namespace

bool ParseStreamLine(std::string_view line, StreamMeasurement* m, StreamLineError* error) {
  static const std::vector<std::string> kUwb = {"kind",           "t",        "agent",
                                                "anchor",         "range",    "cir_power",
                                                "preamble_count", "rx_power", "fp_power"};
  static const std::vector<std::string> kVo = {"kind", "t",   "agent",     "x",
                                               "y",    "yaw", "keypoints", "z"};
  static const std::vector<std::string> kImu = {"kind", "t",  "agent", "ax", "ay",
                                                "az",   "gx", "gy",    "gz"};
  static const std::vector<std::string> kPeer = {"kind", "t", "agent", "peer", "range"};
  Fields in;
  in.f = SplitFields(line);
  in.error = error;
  const std::string_view kind = in.f[0];
  size_t min_fields = 5;
  if (kind == "uwb") {
    m->kind = StreamMeasurement::Kind::kUwb;
    in.names = &kUwb;
  } else if (kind == "vo") {
    m->kind = StreamMeasurement::Kind::kVo;
    in.names = &kVo;
    min_fields = 7;
  } else if (kind == "imu") {
    m->kind = StreamMeasurement::Kind::kImu;
    in.names = &kImu;
    min_fields = 9;
  } else if (kind == "peer") {
    m->kind = StreamMeasurement::Kind::kPeer;
    in.names = &kPeer;
  } else {
    *error = {1, "kind", "expected uwb, vo, imu or peer, got " + QuoteForError(kind)};
    return false;
  }
  const size_t n = in.f.size(), max_fields = in.names->size();
  if (n < min_fields || n > max_fields) {
    const std::string expected = "expected " +
                                 (min_fields == max_fields ? std::to_string(min_fields)
                                                           : std::to_string(min_fields) + " to " +
                                                                 std::to_string(max_fields)) +
                                 " fields for " + std::string(kind) + ", got " + std::to_string(n);
    *error = n < min_fields ? StreamLineError{static_cast<int>(n) + 1, (*in.names)[n],
                                              "missing (" + expected + ")"}
                            : StreamLineError{static_cast<int>(max_fields) + 1, "(extra)",
                                              "too many fields (" + expected + ")"};
    return false;
  }
  int64_t t_ns = 0;
  std::string agent;
  if (!ParseTime(in.f[1], &t_ns, &in.why)) return in.Fail(1);
  if (!in.Id(2, &agent)) return false;
  switch (m->kind) {
    case StreamMeasurement::Kind::kUwb:
      m->uwb.t_ns = t_ns;
      m->uwb.agent = agent;
      return ParseUwb(&in, &m->uwb);
    case StreamMeasurement::Kind::kVo:
      m->vo.t_ns = t_ns;
      m->vo.agent = agent;
      return ParseVo(&in, &m->vo);
    case StreamMeasurement::Kind::kImu:
      m->imu.t_ns = t_ns;
      m->imu.agent = agent;
      return ParseImu(&in, &m->imu);
    case StreamMeasurement::Kind::kPeer:
      m->peer.t_ns = t_ns;
      m->peer.agent = agent;
      return ParsePeer(&in, &m->peer);
  }
  return false;
}

}  // namespace rovar::io
