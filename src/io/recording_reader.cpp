// ReadRecording: reads and validates a recording folder (include/rovar/recording.hpp).
//
// Per file, every row is checked (column count, types, the physical bounds of
// rovar/limits.hpp, ranges > 0 and within max_range_m, known anchors, and, when meta.yaml
// names its agents, known agents) and, per agent, times must not go backwards and a key
// must not repeat:
//   vo, gt, imu          key (t, agent)            times strictly increasing per agent
//   uwb, uwb_truth       key (t, agent, anchor)    times non-decreasing per agent
//   inter_agent_uwb      key (t, agent, peer)      times non-decreasing per agent
// A bad row throws DataError (FILE:LINE:COLUMN (FIELD): MESSAGE), or with
// ReadOptions::skip_bad_rows is skipped, counted and described in ReadReport.
// Structural problems (missing required file, a path that cannot be accessed, e.g. a
// symlink loop, bad header, bad meta.yaml, unknown nlos_anchors) always throw. After reading, each
// stream is stably sorted by (t, agent[, anchor|peer]).

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>

#include "io/csv.hpp"
#include "rovar/error.hpp"
#include "rovar/io/meta_yaml.hpp"
#include "rovar/limits.hpp"
#include "rovar/recording.hpp"

namespace rovar {
namespace {

namespace fs = std::filesystem;
using io::CsvFile;
using io::CsvRow;

// Rows accepted or skipped in one file; merged into the ReadReport at the end.
class FileReader {
 public:
  FileReader(const ReadOptions& options, ReadReport* report, std::string name)
      : options_(options), report_(report), name_(std::move(name)) {}

  // Calls parse(row) for each data row, skipping failed rows when allowed.
  template <typename ParseRow>
  void ForEachRow(CsvFile* csv, ParseRow&& parse) {
    int read = 0, skipped = 0;
    CsvRow row;
    while (csv->Next(&row)) {
      try {
        row.CheckColumnCount();
        parse(row);
        ++read;
      } catch (const DataError& e) {
        if (!options_.skip_bad_rows) throw;
        ++skipped;
        if (static_cast<int>(report_->messages.size()) < options_.max_messages) {
          report_->messages.push_back(std::string("skipped: ") + e.what());
        }
      }
    }
    report_->rows_read[name_] = read;
    report_->rows_skipped[name_] = skipped;
  }

  const ReadOptions& options() const { return options_; }

 private:
  const ReadOptions& options_;
  ReadReport* report_;
  std::string name_;
};

// Per agent: times must not go backwards and (t, agent, key) must not repeat.
// `strict` streams (one sample per time) use an empty key, so equal times repeat.
class OrderCheck {
 public:
  // Throws for a bad row, else records it. Call last, once the row is otherwise valid.
  void Accept(const CsvRow& row,
              const std::string& agent,
              int64_t t_ns,
              const std::string& key,
              const std::string& key_name) {
    State& state = last_[agent];
    if (state.seen && t_ns < state.t_ns) {
      throw row.Error(0, "time goes backwards for agent '" + agent +
                             "': " + io::FormatSecondsNs(t_ns) + " after " +
                             io::FormatSecondsNs(state.t_ns) + " (rows must be in time order)");
    }
    if (state.seen && t_ns == state.t_ns) {
      if (!state.keys.insert(key).second) {
        throw row.Error(0, "duplicate timestamp " + io::FormatSecondsNs(t_ns) + " for agent '" +
                               agent + "'" +
                               (key_name.empty() ? "" : ", " + key_name + " '" + key + "'"));
      }
      return;
    }
    state.seen = true;
    state.t_ns = t_ns;
    state.keys = {key};
  }

 private:
  struct State {
    bool seen = false;
    int64_t t_ns = 0;
    std::set<std::string> keys;
  };
  std::map<std::string, State> last_;
};

double ReadRange(const CsvRow& row, int column, const ReadOptions& options) {
  const double range = row.Double(column);
  if (range < 0.0) throw row.Error(column, "negative range " + io::FormatFixed(range, 6) + " m");
  if (range == 0.0) throw row.Error(column, "range 0 (no measurement: ranges must be > 0)");
  if (range > options.max_range_m) {
    throw row.Error(column, "absurd range " + io::FormatFixed(range, 3) + " m (> max_range_m " +
                                io::FormatFixed(options.max_range_m, 3) + ")");
  }
  return range;
}

// An agent id; with meta.yaml naming its agents, one of them.
std::string ReadAgent(const CsvRow& row, int column, const std::vector<std::string>& agents) {
  std::string id = row.Id(column);
  if (!agents.empty() && std::find(agents.begin(), agents.end(), id) == agents.end()) {
    std::string list;
    for (const std::string& a : agents) list += (list.empty() ? "" : ", ") + a;
    throw row.Error(column, "agent '" + id + "' is not one of meta.yaml's agents (" + list + ")");
  }
  return id;
}

std::string ReadKnownAnchor(const CsvRow& row, int column, const std::set<std::string>& known) {
  std::string id = row.Id(column);
  if (!known.count(id))
    throw row.Error(column, "unknown anchor id '" + id + "' (not in anchors.csv)");
  return id;
}

std::optional<double> ReadPositive(const CsvRow& row, int column) {
  const std::optional<double> value =
      row.OptionalBounded(column, -limits::kMaxCirPower, limits::kMaxCirPower);
  if (value && *value <= 0.0) {
    throw row.Error(column, "expected a positive number, got " + io::FormatFixed(*value, 6));
  }
  return value;
}

std::optional<double> ReadPower(const CsvRow& row, int column) {
  return row.OptionalBounded(column, limits::kMinPowerDbm, limits::kMaxPowerDbm);
}

std::vector<Anchor> ReadAnchors(CsvFile* csv, FileReader* reader) {
  csv->ExpectHeader({{"anchor", "x", "y", "z"}});
  std::vector<Anchor> anchors;
  std::map<std::string, int> first_line;
  reader->ForEachRow(csv, [&](const CsvRow& row) {
    Anchor anchor;
    anchor.id = row.Id(0);
    anchor.p_w_anchor = {row.Coordinate(1), row.Coordinate(2), row.Coordinate(3)};
    const auto [it, inserted] = first_line.emplace(anchor.id, row.line());
    if (!inserted) {
      throw row.Error(0, "duplicate anchor id '" + anchor.id + "' (first on line " +
                             std::to_string(it->second) + ")");
    }
    anchors.push_back(anchor);
  });
  return anchors;
}

std::vector<UwbRange> ReadUwb(CsvFile* csv,
                              FileReader* reader,
                              const std::set<std::string>& anchors,
                              const RecordingMeta& meta) {
  const std::vector<std::string>& agents = meta.agents;
  csv->ExpectHeader(
      {{"t", "agent", "anchor", "range", "cir_power", "preamble_count", "rx_power", "fp_power"}});
  std::vector<UwbRange> out;
  OrderCheck order;
  reader->ForEachRow(csv, [&](const CsvRow& row) {
    UwbRange r;
    r.t_ns = row.TimeNs(0);
    r.agent = ReadAgent(row, 1, agents);
    r.anchor = ReadKnownAnchor(row, 2, anchors);
    r.range_m = ReadRange(row, 3, reader->options());
    r.cir_power = ReadPositive(row, 4);
    r.preamble_count = ReadPositive(row, 5);
    r.rx_power_dbm = ReadPower(row, 6);
    r.fp_power_dbm = ReadPower(row, 7);
    if (!r.rx_power_dbm && r.cir_power && r.preamble_count) {
      r.rx_power_dbm = RxPowerDbm(*r.cir_power, *r.preamble_count, meta.prf_mhz);
      r.rx_power_derived = true;
    }
    order.Accept(row, r.agent, r.t_ns, r.anchor, "anchor");
    out.push_back(std::move(r));
  });
  return out;
}

std::vector<VoSample> ReadVo(CsvFile* csv,
                             FileReader* reader,
                             const std::vector<std::string>& agents) {
  const bool has_z = csv->ExpectHeader({{"t", "agent", "x", "y", "yaw", "keypoints"},
                                        {"t", "agent", "x", "y", "yaw", "keypoints", "z"}}) == 1;
  std::vector<VoSample> out;
  OrderCheck order;
  reader->ForEachRow(csv, [&](const CsvRow& row) {
    VoSample s;
    s.t_ns = row.TimeNs(0);
    s.agent = ReadAgent(row, 1, agents);
    s.x = row.Coordinate(2);
    s.y = row.Coordinate(3);
    s.yaw = row.Bounded(4, -limits::kMaxYawRad, limits::kMaxYawRad);
    s.keypoints = row.Raw(5).empty() ? VoSample::kNotVisual : row.NonNegativeInt(5);
    if (has_z) s.z = row.OptionalBounded(6, -limits::kMaxCoordinateM, limits::kMaxCoordinateM);
    order.Accept(row, s.agent, s.t_ns, "", "");
    out.push_back(std::move(s));
  });
  return out;
}

std::vector<ImuSample> ReadImu(CsvFile* csv,
                               FileReader* reader,
                               const std::vector<std::string>& agents) {
  csv->ExpectHeader({{"t", "agent", "ax", "ay", "az", "gx", "gy", "gz"}});
  std::vector<ImuSample> out;
  OrderCheck order;
  reader->ForEachRow(csv, [&](const CsvRow& row) {
    ImuSample s;
    s.t_ns = row.TimeNs(0);
    s.agent = ReadAgent(row, 1, agents);
    const auto acc = [&](int c) {
      return row.Bounded(c, -limits::kMaxAccelerationMps2, limits::kMaxAccelerationMps2);
    };
    const auto gyro = [&](int c) {
      return row.Bounded(c, -limits::kMaxAngularRateRadps, limits::kMaxAngularRateRadps);
    };
    s.acc = {acc(2), acc(3), acc(4)};
    s.gyro = {gyro(5), gyro(6), gyro(7)};
    order.Accept(row, s.agent, s.t_ns, "", "");
    out.push_back(std::move(s));
  });
  return out;
}

std::vector<InterAgentRange> ReadInterAgent(CsvFile* csv,
                                            FileReader* reader,
                                            const std::vector<std::string>& agents) {
  csv->ExpectHeader({{"t", "agent", "peer", "range"}});
  std::vector<InterAgentRange> out;
  OrderCheck order;
  reader->ForEachRow(csv, [&](const CsvRow& row) {
    InterAgentRange r;
    r.t_ns = row.TimeNs(0);
    r.agent = ReadAgent(row, 1, agents);
    r.peer = ReadAgent(row, 2, agents);
    if (r.peer == r.agent) throw row.Error(2, "peer equals agent '" + r.agent + "'");
    r.range_m = ReadRange(row, 3, reader->options());
    order.Accept(row, r.agent, r.t_ns, r.peer, "peer");
    out.push_back(std::move(r));
  });
  return out;
}

std::vector<GtSample> ReadGt(CsvFile* csv,
                             FileReader* reader,
                             const std::vector<std::string>& agents) {
  const bool has_z =
      csv->ExpectHeader({{"t", "agent", "x", "y"}, {"t", "agent", "x", "y", "z"}}) == 1;
  std::vector<GtSample> out;
  OrderCheck order;
  reader->ForEachRow(csv, [&](const CsvRow& row) {
    GtSample s;
    s.t_ns = row.TimeNs(0);
    s.agent = ReadAgent(row, 1, agents);
    s.x = row.Coordinate(2);
    s.y = row.Coordinate(3);
    if (has_z) s.z = row.OptionalBounded(4, -limits::kMaxCoordinateM, limits::kMaxCoordinateM);
    order.Accept(row, s.agent, s.t_ns, "", "");
    out.push_back(std::move(s));
  });
  return out;
}

std::vector<UwbRangeTruth> ReadUwbTruth(CsvFile* csv,
                                        FileReader* reader,
                                        const std::set<std::string>& anchors,
                                        const std::vector<std::string>& agents) {
  csv->ExpectHeader({{"t", "agent", "anchor", "nlos", "walls_crossed", "true_range"}});
  std::vector<UwbRangeTruth> out;
  OrderCheck order;
  reader->ForEachRow(csv, [&](const CsvRow& row) {
    UwbRangeTruth r;
    r.t_ns = row.TimeNs(0);
    r.agent = ReadAgent(row, 1, agents);
    r.anchor = ReadKnownAnchor(row, 2, anchors);
    if (row.Raw(3) != "0" && row.Raw(3) != "1") throw row.Error(3, "expected 0 or 1");
    r.nlos = row.Raw(3) == "1";
    r.walls_crossed = row.NonNegativeInt(4);
    r.true_range_m = row.Bounded(5, 0.0, limits::kMaxCoordinateM);
    order.Accept(row, r.agent, r.t_ns, r.anchor, "anchor");
    out.push_back(std::move(r));
  });
  return out;
}

// Sorts, and gives back the growth headroom (up to half the memory of a long stream).
template <typename T, typename Key>
void SortBy(std::vector<T>* items, Key key) {
  std::stable_sort(items->begin(), items->end(),
                   [&](const T& a, const T& b) { return key(a) < key(b); });
  items->shrink_to_fit();
}

}  // namespace

std::vector<Anchor> ReadAnchorsCsv(const std::string& path) {
  CsvFile csv = io::OpenCsv(path);
  ReadReport report;
  FileReader reader(ReadOptions{}, &report, "anchors.csv");
  std::vector<Anchor> anchors = ReadAnchors(&csv, &reader);
  if (anchors.empty()) throw DataError(path, 0, 0, "", "no anchors");
  return anchors;
}

Recording ReadRecording(const std::string& dir, const ReadOptions& options, ReadReport* report) {
  if (!(options.max_range_m > 0.0) || options.max_messages < 0) {
    throw DataError("ReadOptions: max_range_m must be > 0 and max_messages >= 0");
  }
  ReadReport local_report;
  ReadReport* rep = report ? report : &local_report;
  *rep = ReadReport{};
  std::error_code dir_ec;
  const fs::file_status dir_status = fs::status(dir, dir_ec);
  if (dir_ec && dir_ec != std::errc::no_such_file_or_directory) {
    throw DataError(dir, 0, 0, "", "cannot access: " + dir_ec.message());
  }
  if (!fs::is_directory(dir_status)) throw DataError(dir, 0, 0, "", "not a recording folder");

  const auto path_of = [&](const std::string& name) { return (fs::path(dir) / name).string(); };
  // Returns false for an absent optional file; throws for a missing required one.
  const auto present = [&](const std::string& name, bool required) {
    const std::string path = path_of(name);
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    // A symlink loop or an unreadable folder is an error, never an absent file.
    if (ec && ec != std::errc::no_such_file_or_directory) {
      throw DataError(path, 0, 0, "", "cannot access: " + ec.message());
    }
    if (!fs::exists(status)) {
      if (required) throw DataError(path, 0, 0, "", "missing required file " + name);
      return false;
    }
    if (!fs::is_regular_file(status)) throw DataError(path, 0, 0, "", "not a regular file");
    return true;
  };

  Recording rec;
  present("meta.yaml", true);
  rec.meta = io::ReadRecordingMeta(path_of("meta.yaml"));

  present("anchors.csv", true);
  {
    CsvFile csv = io::OpenCsv(path_of("anchors.csv"));
    FileReader reader(options, rep, "anchors.csv");
    rec.anchors = ReadAnchors(&csv, &reader);
  }
  std::set<std::string> anchor_ids;
  for (const Anchor& a : rec.anchors) anchor_ids.insert(a.id);
  for (const std::string& id : rec.meta.nlos_anchors) {
    if (!anchor_ids.count(id)) {
      throw DataError(path_of("meta.yaml"), 0, 0, "nlos_anchors",
                      "unknown anchor id '" + id + "' (not in anchors.csv)");
    }
  }

  present("uwb.csv", true);
  {
    CsvFile csv = io::OpenCsv(path_of("uwb.csv"));
    FileReader reader(options, rep, "uwb.csv");
    rec.uwb = ReadUwb(&csv, &reader, anchor_ids, rec.meta);
  }
  // Reads an optional file with `read(csv, reader)` when it exists.
  const auto optional_file = [&](const std::string& name, auto read) {
    if (!present(name, false)) return;
    CsvFile csv = io::OpenCsv(path_of(name));
    FileReader reader(options, rep, name);
    read(&csv, &reader);
  };
  const std::vector<std::string>& agents = rec.meta.agents;
  optional_file("vo.csv", [&](CsvFile* c, FileReader* r) { rec.vo = ReadVo(c, r, agents); });
  optional_file("imu.csv", [&](CsvFile* c, FileReader* r) { rec.imu = ReadImu(c, r, agents); });
  optional_file("inter_agent_uwb.csv",
                [&](CsvFile* c, FileReader* r) { rec.inter_agent = ReadInterAgent(c, r, agents); });
  optional_file("gt.csv", [&](CsvFile* c, FileReader* r) { rec.gt = ReadGt(c, r, agents); });
  if (options.with_truth) {
    optional_file("uwb_truth.csv", [&](CsvFile* c, FileReader* r) {
      rec.uwb_truth = ReadUwbTruth(c, r, anchor_ids, agents);
    });
  }

  SortBy(&rec.uwb, [](const UwbRange& r) { return std::tie(r.t_ns, r.agent, r.anchor); });
  SortBy(&rec.vo, [](const VoSample& s) { return std::tie(s.t_ns, s.agent); });
  SortBy(&rec.imu, [](const ImuSample& s) { return std::tie(s.t_ns, s.agent); });
  SortBy(&rec.inter_agent,
         [](const InterAgentRange& r) { return std::tie(r.t_ns, r.agent, r.peer); });
  SortBy(&rec.gt, [](const GtSample& s) { return std::tie(s.t_ns, s.agent); });
  SortBy(&rec.uwb_truth,
         [](const UwbRangeTruth& r) { return std::tie(r.t_ns, r.agent, r.anchor); });
  return rec;
}

}  // namespace rovar
