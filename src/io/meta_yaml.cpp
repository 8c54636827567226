// meta.yaml of a recording folder, format_version 1.
//
// Every key except format_version is optional; an unknown or duplicate key, an
// ill-typed value or a value out of range is a DataError naming the file, line and key.
//
//   format_version: 1        # required integer, must be 1
//   source: simulator        # string: "simulator" (its options no other key records, where
//                            #   not the defaults, in brackets), or the dataset converted
//   environment: office-1    # string: config/environments/NAME.yaml
//   environment_set: trained # trained | unseen | (absent for real data)
//   conditions: practical    # favorable | practical | (absent)
//   motion: walk             # walk | run | (absent)
//   seed: 42                 # unsigned 64-bit integer
//   rates:                   # in [0, 1e4] Hz; each key optional (default 0)
//     uwb_hz: 15             #   UWB epoch rate (all anchors ranged once per epoch)
//     vo_hz: 30
//     gt_hz: 50
//   prf_mhz: 64              # 16 or 64 (DW1000 PRF; selects the rx-power constant A)
//   tag_height_m: 1.2        # tag height above the floor (world z), |h| <= 1e7 [m]; absent:
//                            #   unknown (rovar-graph estimates it per node)
//   tag_height_sigma_m: 0.1  # (0, 1e3]; only with tag_height_m: the height varies about it
//                            #   with this std (a state with a prior), else it is fixed
//   p_b_tag: [0, 0, 0.1]     # 3 numbers, each |v| <= 10: tag lever arm in the body frame [m]
//   nlos_anchors: [a2, a5]   # unique anchor ids (ReadRecording checks them against anchors.csv)
//   lighting_zones:          # axis-aligned floor regions in the world frame [m]
//     - name: dim            #   all four keys required; min <= max, |v| <= 1e7; lighting in [0, 1]
//       min: [0, 0]
//       max: [4, 3]
//       lighting: 0.2
//   agents: [a, b]           # unique agent ids, in order
//
// Strings are printable ASCII; ids are 1-64 characters of [A-Za-z0-9_.:-]. Writing emits the keys
// in the order above, leaves out empty strings, empty lists and unset optionals, writes doubles in
// their shortest round-trip form (std::to_chars) and quotes strings only when needed,
// so load -> save -> load gives an equal RecordingMeta and save is byte-deterministic.

#include "rovar/io/meta_yaml.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "io/csv.hpp"
#include "rovar/error.hpp"
#include "rovar/limits.hpp"

namespace rovar::io {
namespace {

// ---- reading ----------------------------------------------------------------------

class MetaParser {
 public:
  explicit MetaParser(std::string file) : file_(std::move(file)) {}

  RecordingMeta Parse(const YAML::Node& root) const;

 private:
  std::string file_;

  DataError Error(const YAML::Node& node, const std::string& key, const std::string& msg) const {
    const YAML::Mark mark = node.Mark();
    const int line = mark.line >= 0 ? mark.line + 1 : 0;
    const int column = mark.column >= 0 ? mark.column + 1 : 0;
    return DataError(file_, line, column, key, msg);
  }
  std::string Shown(const YAML::Node& node) const {
    if (node.IsScalar()) return QuoteForError(node.Scalar());
    if (node.IsSequence()) return "a sequence";
    if (node.IsMap()) return "a mapping";
    return "null";
  }

  // Checks `node` is a mapping whose keys are unique scalars from `allowed`.
  void CheckMap(const YAML::Node& node,
                const std::string& key,
                const std::vector<std::string>& allowed) const;
  std::string String(const YAML::Node& node, const std::string& key) const;
  std::string Choice(const YAML::Node& node,
                     const std::string& key,
                     const std::vector<std::string>& values) const;
  double Double(const YAML::Node& node, const std::string& key) const;
  // A finite number in [lo, hi] (rovar/limits.hpp).
  double Bounded(const YAML::Node& node, const std::string& key, double lo, double hi) const;
  int64_t Integer(const YAML::Node& node, const std::string& key) const;
  uint64_t Unsigned(const YAML::Node& node, const std::string& key) const;
  // `size` numbers, each within +-bound.
  std::vector<double> Vector(const YAML::Node& node,
                             const std::string& key,
                             size_t size,
                             double bound) const;
  std::vector<std::string> Ids(const YAML::Node& node, const std::string& key) const;
  LightingZone Zone(const YAML::Node& node, const std::string& key) const;
};

void MetaParser::CheckMap(const YAML::Node& node,
                          const std::string& key,
                          const std::vector<std::string>& allowed) const {
  if (!node.IsMap()) throw Error(node, key, "expected a mapping, got " + Shown(node));
  std::set<std::string> seen;
  for (const auto& entry : node) {
    const YAML::Node& k = entry.first;
    if (!k.IsScalar()) throw Error(k, key, "expected a plain key, got " + Shown(k));
    const std::string name = k.Scalar();
    const std::string path = key.empty() ? name : key + "." + name;
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw Error(k, Escaped(path),  // no raw control bytes on a terminal
                  "unknown key " + QuoteForError(name) + " (expected one of: " + list + ")");
    }
    if (!seen.insert(name).second) throw Error(k, path, "duplicate key '" + name + "'");
  }
}

std::string MetaParser::String(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) throw Error(node, key, "expected a string, got " + Shown(node));
  for (const char c : node.Scalar()) {
    if (c < 0x20 || c > 0x7e) throw Error(node, key, "expected printable ASCII text");
  }
  return node.Scalar();
}

std::string MetaParser::Choice(const YAML::Node& node,
                               const std::string& key,
                               const std::vector<std::string>& values) const {
  const std::string value = String(node, key);
  if (std::find(values.begin(), values.end(), value) != values.end()) return value;
  std::string list;
  for (const auto& v : values) list += (list.empty() ? "" : ", ") + v;
  throw Error(node, key, "expected one of: " + list + ", got " + QuoteForError(value));
}

double MetaParser::Double(const YAML::Node& node, const std::string& key) const {
  double value = 0.0;
  std::string error;
  if (!node.IsScalar() || !ParseFiniteDouble(node.Scalar(), &value, &error)) {
    throw Error(node, key, "expected a finite number, got " + Shown(node));
  }
  return value;
}

double MetaParser::Bounded(const YAML::Node& node,
                           const std::string& key,
                           double lo,
                           double hi) const {
  const double value = Double(node, key);
  if (value < lo || value > hi) throw Error(node, key, OutsideBounds(value, lo, hi));
  return value;
}

int64_t MetaParser::Integer(const YAML::Node& node, const std::string& key) const {
  int64_t value = 0;
  std::string error;
  if (!node.IsScalar() || !ParseInt64(node.Scalar(), &value, &error)) {
    throw Error(node, key, "expected an integer, got " + Shown(node));
  }
  return value;
}

uint64_t MetaParser::Unsigned(const YAML::Node& node, const std::string& key) const {
  uint64_t value = 0;
  const std::string text = node.IsScalar() ? node.Scalar() : std::string();
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (!node.IsScalar() || text.empty() || result.ec != std::errc() || result.ptr != end) {
    throw Error(node, key, "expected an unsigned 64-bit integer, got " + Shown(node));
  }
  return value;
}

std::vector<double> MetaParser::Vector(const YAML::Node& node,
                                       const std::string& key,
                                       size_t size,
                                       double bound) const {
  if (!node.IsSequence() || node.size() != size) {
    throw Error(node, key,
                "expected a sequence of " + std::to_string(size) + " numbers, got " + Shown(node));
  }
  std::vector<double> out;
  for (size_t i = 0; i < size; ++i) {
    out.push_back(Bounded(node[i], key + "[" + std::to_string(i) + "]", -bound, bound));
  }
  return out;
}

std::vector<std::string> MetaParser::Ids(const YAML::Node& node, const std::string& key) const {
  if (!node.IsSequence()) throw Error(node, key, "expected a sequence of ids, got " + Shown(node));
  std::vector<std::string> out;
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string item_key = key + "[" + std::to_string(i) + "]";
    const std::string id = String(node[i], item_key);
    if (!IsValidId(id)) {
      throw Error(node[i], item_key, "expected an id (1-64 characters of A-Z a-z 0-9 _ - . :)");
    }
    if (std::find(out.begin(), out.end(), id) != out.end()) {
      throw Error(node[i], item_key, "duplicate id '" + id + "'");
    }
    out.push_back(id);
  }
  return out;
}

LightingZone MetaParser::Zone(const YAML::Node& node, const std::string& key) const {
  CheckMap(node, key, {"name", "min", "max", "lighting"});
  for (const char* required : {"name", "min", "max", "lighting"}) {
    if (!node[required]) throw Error(node, key + "." + required, "missing key");
  }
  LightingZone zone;
  zone.name = String(node["name"], key + ".name");
  const std::vector<double> min = Vector(node["min"], key + ".min", 2, limits::kMaxCoordinateM);
  const std::vector<double> max = Vector(node["max"], key + ".max", 2, limits::kMaxCoordinateM);
  zone.min_xy = {min[0], min[1]};
  zone.max_xy = {max[0], max[1]};
  if (zone.min_xy.x() > zone.max_xy.x() || zone.min_xy.y() > zone.max_xy.y()) {
    throw Error(node["max"], key + ".max", "max must be >= min in x and y");
  }
  zone.lighting = Double(node["lighting"], key + ".lighting");
  if (zone.lighting < 0.0 || zone.lighting > 1.0) {
    throw Error(node["lighting"], key + ".lighting", "expected a value in [0, 1]");
  }
  return zone;
}

RecordingMeta MetaParser::Parse(const YAML::Node& root) const {
  CheckMap(root, "",
           {"format_version", "source", "environment", "environment_set", "conditions", "motion",
            "seed", "rates", "prf_mhz", "tag_height_m", "tag_height_sigma_m", "p_b_tag",
            "nlos_anchors", "lighting_zones", "agents"});
  RecordingMeta meta;
  if (!root["format_version"]) throw Error(root, "format_version", "missing required key");
  const int64_t version = Integer(root["format_version"], "format_version");
  if (version != 1) {
    throw Error(root["format_version"], "format_version",
                "unsupported format_version " + std::to_string(version) + " (expected 1)");
  }
  meta.format_version = 1;
  if (root["source"]) meta.source = String(root["source"], "source");
  if (root["environment"]) meta.environment = String(root["environment"], "environment");
  if (root["environment_set"]) {
    meta.environment_set =
        Choice(root["environment_set"], "environment_set", {"trained", "unseen"});
  }
  if (root["conditions"]) {
    meta.conditions = Choice(root["conditions"], "conditions", {"favorable", "practical"});
  }
  if (root["motion"]) meta.motion = Choice(root["motion"], "motion", {"walk", "run"});
  if (root["seed"]) meta.seed = Unsigned(root["seed"], "seed");
  if (const YAML::Node rates = root["rates"]) {
    CheckMap(rates, "rates", {"uwb_hz", "vo_hz", "gt_hz"});
    const std::pair<const char*, double*> keys[] = {
        {"uwb_hz", &meta.uwb_rate_hz}, {"vo_hz", &meta.vo_rate_hz}, {"gt_hz", &meta.gt_rate_hz}};
    for (const auto& [name, target] : keys) {
      if (!rates[name]) continue;
      const std::string key = std::string("rates.") + name;
      *target = Bounded(rates[name], key, 0.0, limits::kMaxRateHz);
    }
  }
  if (root["prf_mhz"]) {
    meta.prf_mhz = Double(root["prf_mhz"], "prf_mhz");
    if (meta.prf_mhz != 16.0 && meta.prf_mhz != 64.0) {
      throw Error(root["prf_mhz"], "prf_mhz", "expected 16 or 64 (MHz)");
    }
  }
  if (root["tag_height_m"]) {
    meta.tag_height_m = Bounded(root["tag_height_m"], "tag_height_m", -limits::kMaxCoordinateM,
                                limits::kMaxCoordinateM);
  }
  if (const YAML::Node sigma = root["tag_height_sigma_m"]) {
    if (!meta.tag_height_m) throw Error(sigma, "tag_height_sigma_m", "needs tag_height_m");
    meta.tag_height_sigma_m = Bounded(sigma, "tag_height_sigma_m", 0.0, 1e3);
    if (!(*meta.tag_height_sigma_m > 0.0)) {
      throw Error(sigma, "tag_height_sigma_m", "must be > 0 (leave it out for a fixed height)");
    }
  }
  if (root["p_b_tag"]) {
    const std::vector<double> p = Vector(root["p_b_tag"], "p_b_tag", 3, limits::kMaxLeverArmM);
    meta.p_b_tag = {p[0], p[1], p[2]};
  }
  if (root["nlos_anchors"]) meta.nlos_anchors = Ids(root["nlos_anchors"], "nlos_anchors");
  if (const YAML::Node zones = root["lighting_zones"]) {
    if (!zones.IsSequence()) {
      throw Error(zones, "lighting_zones", "expected a sequence of zones, got " + Shown(zones));
    }
    for (size_t i = 0; i < zones.size(); ++i) {
      meta.lighting_zones.push_back(Zone(zones[i], "lighting_zones[" + std::to_string(i) + "]"));
    }
  }
  if (root["agents"]) meta.agents = Ids(root["agents"], "agents");
  return meta;
}

// Parses events only, to count the documents in `text` (at most `cap`).
int CountDocuments(const std::string& text, int cap) {
  class NoOpHandler : public YAML::EventHandler {
   public:
    void OnDocumentStart(const YAML::Mark&) override {}
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&,
                  const std::string&,
                  YAML::anchor_t,
                  const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&,
                         const std::string&,
                         YAML::anchor_t,
                         YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&,
                    const std::string&,
                    YAML::anchor_t,
                    YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
  };
  std::istringstream in(text);
  YAML::Parser parser(in);
  NoOpHandler handler;
  int documents = 0;
  while (documents < cap && parser.HandleNextDocument(handler)) ++documents;
  return documents;
}

// ---- writing ----------------------------------------------------------------------

std::string YamlDouble(double value) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, result.ptr);
}

// A plain scalar when that reads back as the same string, else double-quoted.
std::string YamlString(const std::string& text) {
  bool plain = !text.empty() && text != "null" && text != "Null" && text != "NULL";
  for (size_t i = 0; plain && i < text.size(); ++i) {
    const char c = text[i];
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    plain = alnum || c == '_' || (i > 0 && (c == '-' || c == '.'));
  }
  if (plain) return text;
  std::string out = "\"";
  for (const char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {  // not readable back (strings are printable ASCII)
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", u);
      out += buf;
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string IdList(const std::vector<std::string>& ids) {
  std::string out = "[";
  for (size_t i = 0; i < ids.size(); ++i) out += (i ? ", " : "") + YamlString(ids[i]);
  return out + "]";
}

}  // namespace

RecordingMeta ParseRecordingMeta(const std::string& yaml_text, const std::string& file) {
  try {
    // YAML::LoadAll is not used: in yaml-cpp 0.7 it can loop forever, allocating, on
    // malformed input (jbeder/yaml-cpp PR #1319). Load reads the first document and
    // CountDocuments looks for a second one with a bounded number of parser steps.
    const YAML::Node root = YAML::Load(yaml_text);
    if (CountDocuments(yaml_text, 2) > 1) {
      throw DataError(file, 0, 0, "", "expected one YAML document, got several");
    }
    if (root.IsNull()) {
      throw DataError(file, 0, 0, "", "empty file, expected a mapping with format_version");
    }
    return MetaParser(file).Parse(root);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    const int column = e.mark.column >= 0 ? e.mark.column + 1 : 0;
    throw DataError(file, line, column, "", "YAML: " + e.msg);
  }
}

std::string FormatRecordingMeta(const RecordingMeta& meta) {
  std::string out = "format_version: " + std::to_string(meta.format_version) + "\n";
  const std::pair<const char*, const std::string*> strings[] = {
      {"source", &meta.source},
      {"environment", &meta.environment},
      {"environment_set", &meta.environment_set},
      {"conditions", &meta.conditions},
      {"motion", &meta.motion}};
  for (const auto& [key, value] : strings) {
    if (!value->empty()) out += std::string(key) + ": " + YamlString(*value) + "\n";
  }
  if (meta.seed) out += "seed: " + std::to_string(*meta.seed) + "\n";
  out += "rates:\n";
  out += "  uwb_hz: " + YamlDouble(meta.uwb_rate_hz) + "\n";
  out += "  vo_hz: " + YamlDouble(meta.vo_rate_hz) + "\n";
  out += "  gt_hz: " + YamlDouble(meta.gt_rate_hz) + "\n";
  out += "prf_mhz: " + YamlDouble(meta.prf_mhz) + "\n";
  if (meta.tag_height_m) out += "tag_height_m: " + YamlDouble(*meta.tag_height_m) + "\n";
  if (meta.tag_height_sigma_m) {
    out += "tag_height_sigma_m: " + YamlDouble(*meta.tag_height_sigma_m) + "\n";
  }
  out += "p_b_tag: [" + YamlDouble(meta.p_b_tag.x()) + ", " + YamlDouble(meta.p_b_tag.y()) + ", " +
         YamlDouble(meta.p_b_tag.z()) + "]\n";
  if (!meta.nlos_anchors.empty()) out += "nlos_anchors: " + IdList(meta.nlos_anchors) + "\n";
  if (!meta.lighting_zones.empty()) {
    out += "lighting_zones:\n";
    for (const LightingZone& zone : meta.lighting_zones) {
      out += "  - name: " + YamlString(zone.name) + "\n";
      out +=
          "    min: [" + YamlDouble(zone.min_xy.x()) + ", " + YamlDouble(zone.min_xy.y()) + "]\n";
      out +=
          "    max: [" + YamlDouble(zone.max_xy.x()) + ", " + YamlDouble(zone.max_xy.y()) + "]\n";
      out += "    lighting: " + YamlDouble(zone.lighting) + "\n";
    }
  }
  if (!meta.agents.empty()) out += "agents: " + IdList(meta.agents) + "\n";
  return out;
}

RecordingMeta ReadRecordingMeta(const std::string& path) {
  constexpr uintmax_t kMaxBytes = 1 << 20;  // a meta.yaml is a few hundred bytes
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxBytes) {
    throw DataError(path, 0, 0, "",
                    "file of " + std::to_string(size) + " bytes: not a meta.yaml (at most 1 MiB)");
  }
  std::string text;
  if (!ReadWholeFile(path, &text)) throw DataError(path, 0, 0, "", "cannot read file");
  return ParseRecordingMeta(text, path);
}

void WriteRecordingMeta(const RecordingMeta& meta, const std::string& path) {
  WriteWholeFile(path, FormatRecordingMeta(meta));
}

}  // namespace rovar::io
