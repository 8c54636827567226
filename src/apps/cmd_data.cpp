// rovar inspect, rovar track, rovar eval, rovar compare
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "commands.hpp"
#include "rovar/error.hpp"
#include "rovar/eval/report.hpp"
#include "rovar/io/inspect.hpp"
#include "rovar/io/output.hpp"
#include "rovar/io/validate.hpp"
#include "rovar/learned/runtime.hpp"
#include "rovar/recording.hpp"
#include "rovar/trackers/tracker.hpp"
#include "rovar/trajectory.hpp"

namespace rovar::app {
namespace {

std::string OnlyPositional(const Flags& flags, const std::string& what) {
  if (flags.positionals().size() != 1) throw DataError("expected one argument: " + what);
  return flags.positionals().front();
}

std::vector<std::string> SplitComma(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Reads a recording and checks it as a whole (io::CheckRecording): every finding goes to
// stderr; an error (a meaningless result) stops the verb, unless --unchecked. Without
// uwb_truth.csv, which no tracker reads.
Recording ReadCheckedRecording(const Flags& flags, const std::string& dir) {
  ReadOptions options;
  options.with_truth = false;
  Recording recording = ReadRecording(dir, options);
  const std::vector<io::RecordingFinding> findings = io::CheckRecording(recording, dir);
  for (const io::RecordingFinding& finding : findings) std::cerr << finding.Text() << "\n";
  if (io::HasError(findings) && !flags.Has("unchecked")) {
    throw DataError(dir, 0, 0, "",
                    "the recording does not support a meaningful estimate (above); --unchecked "
                    "tracks it anyway");
  }
  return recording;
}

// Removes (and reports) the poses out of the anchors' reach: nonsense, not written.
void WithholdNonsense(const std::string& method,
                      const std::vector<Anchor>& anchors,
                      Trajectories* trajectories) {
  const int withheld = WithholdUnreachable(anchors, ReadOptions{}.max_range_m, trajectories);
  if (withheld > 0) {
    std::cerr << method << ": withheld " << withheld << " pose(s) more than "
              << ReadOptions{}.max_range_m << " m from every anchor (out of the radio's reach)\n";
  }
}

}  // namespace

std::vector<Recording> TrainingRecordings(
    const Flags& flags,
    const std::function<std::vector<Recording>(std::vector<std::string>* names)>& simulate,
    const std::function<void(const std::string&)>& progress,
    std::vector<std::string>* names) {
  std::vector<std::string> dirs = flags.GetAll("data");
  dirs.insert(dirs.end(), flags.positionals().begin(), flags.positionals().end());
  names->clear();
  if (dirs.empty()) return simulate(names);
  std::vector<Recording> recordings;
  for (const std::string& dir : dirs) {
    progress("read " + dir);
    recordings.push_back(ReadRecording(dir));
    names->push_back(dir);
  }
  return recordings;
}

bool IsLearned(const std::string& method) {
  return method == "rovar" || method == "rovar-net" || method == "bb";
}

// The settings each tracker gets from the flags: the anchor-selector model and the
// environment map go to the trackers that select anchors.
TrackerConfig ConfigFor(const std::string& method,
                        const Flags& flags,
                        const Recording& recording,
                        const std::string& recording_dir) {
  TrackerConfig config;
  if (method == "ekf") {
    // The shipped (tuned) settings; without them the tracker's built-in defaults.
    const std::string ekf_config = ResolvePath(flags.Get("ekf-config"));
    if (flags.Has("ekf-config") || std::filesystem::exists(ekf_config)) {
      config["config"] = ekf_config;
    }
  }
  if (method == "rovar-graph") {
    config["config"] = ResolvePath(flags.Get("graph-config"));
    if (flags.Has("online") && flags.Has("batch")) {
      throw DataError("give --online or --batch, not both");
    }
    if (flags.Has("online")) config["mode"] = "online";
    if (flags.Has("batch")) config["mode"] = "batch";
  }
  if (method == "bb") {
    config["model"] = ResolvePath(flags.Get("bb-net"));  // every anchor: no selector
    if (flags.Has("epoch-span")) config["epoch_span_s"] = flags.Get("epoch-span");
    return config;
  }
  const bool learned = method == "rovar" || method == "rovar-net";
  if (learned) {
    config["model"] = ResolvePath(flags.Get("net"));
    if (method == "rovar") {
      if (flags.Has("no-learned-prior")) config["learned_prior"] = "false";
      if (flags.Has("learned-weights")) config["learned_weights"] = "true";
      config["unselected_weight"] = flags.Get("unselected-weight");
      config["config"] = ResolvePath(flags.Get("graph-config"));
      if (flags.Has("online") && flags.Has("batch")) {
        throw DataError("give --online or --batch, not both");
      }
      if (flags.Has("batch")) config["mode"] = "batch";
    }
  }
  if (method != "rf" && method != "ekf" && method != "rovar-graph" && !learned) return config;
  if (flags.Has("epoch-span")) config["epoch_span_s"] = flags.Get("epoch-span");
  // The learned trackers select anchors with the shipped selector (as they were trained)
  // unless told otherwise; --selector none: all anchors.
  const std::string selector =
      flags.Has("selector") ? flags.Get("selector")
                            : (learned ? std::string(kShippedAnchorSelector) : std::string());
  if (!selector.empty() && selector != "none") config["selector"] = ResolvePath(selector);
  if (flags.Has("map")) {
    config["map"] = EnvironmentMapPath(flags.Get("map"), recording, recording_dir);
  }
  return config;
}

std::string EnvironmentMapPath(const std::string& map_flag,
                               const Recording& recording,
                               const std::string& recording_dir) {
  if (map_flag != "auto") return ResolvePath(map_flag);
  if (recording.meta.environment.empty()) {
    throw DataError(recording_dir + "/meta.yaml", 0, 0, "environment",
                    "--map auto needs the recording's environment name; give --map FILE");
  }
  return ResolvePath("config/environments/" + recording.meta.environment + ".yaml");
}

int RunInspect(const Flags& flags) {
  const std::string dir = OnlyPositional(flags, "the recording folder");
  ReadOptions options;
  options.skip_bad_rows = flags.Has("skip-bad-rows");
  ReadReport read_report;
  const Recording recording = ReadRecording(dir, options, &read_report);
  const std::vector<io::RecordingFinding> findings = io::CheckRecording(recording, dir);
  const bool invalid = io::HasError(findings);
  std::cout << "recording " << dir << ": "
            << (invalid ? "every row valid, but the recording as a whole is not" : "valid") << "\n";
  for (const io::RecordingFinding& finding : findings) std::cout << finding.Text() << "\n";
  if (read_report.TotalSkipped() > 0) {
    std::cout << "skipped " << read_report.TotalSkipped() << " invalid row(s):";
    for (const auto& [file, n] : read_report.rows_skipped) {
      if (n > 0) std::cout << " " << file << " " << n;
    }
    std::cout << "\n";
    for (const std::string& message : read_report.messages) std::cout << "  " << message << "\n";
  }
  std::cout << io::FormatSummary(io::Summarize(recording));
  return invalid ? 1 : 0;
}

int RunTrack(const Flags& flags) {
  TrackerRegistry& registry = TrackerRegistry::Instance();
  if (flags.Has("list")) {
    for (const std::string& name : registry.Names()) {
      std::string padded = name;
      padded.resize(14, ' ');
      std::cout << padded << registry.Description(name) << "\n";
    }
    return 0;
  }
  const std::string method = flags.Get("method");
  const std::vector<std::string> names = registry.Names();
  // An unknown name fails first, with the list of the known ones.
  if (std::find(names.begin(), names.end(), method) == names.end()) registry.Create(method);
  Recording recording = ReadCheckedRecording(flags, flags.Get("data"));
  const std::string out = flags.Get("out");
  io::PrepareOutputFolder(out, flags.Has("force"), io::TrajectoryOutputFiles());
  std::unique_ptr<Tracker> tracker =
      registry.Create(method, ConfigFor(method, flags, recording, flags.Get("data")));
  const std::vector<Anchor> anchors = recording.anchors;
  Trajectories trajectories = tracker->TrackAndRelease(std::move(recording));
  for (const std::string& line : tracker->ReportLines()) std::cout << line << "\n";
  WithholdNonsense(method, anchors, &trajectories);
  WriteTrajectories(trajectories, out);
  std::cout << "wrote " << trajectories.size() << " trajectory(ies) to " << out << "\n";
  return 0;
}

int RunEval(const Flags& flags) {
  const Recording recording = ReadRecording(flags.Get("gt"));
  if (recording.gt.empty())
    throw DataError(flags.Get("gt") + "/gt.csv", 0, 0, "", "no GT to evaluate against");
  eval::AteOptions options;
  options.alignment = eval::ParseAlignment(flags.Get("align"));
  options.max_gap_s = flags.GetDouble("max-gap");
  const std::map<std::string, Trajectories> estimates = {
      {"estimate", ReadTrajectories(flags.Get("est"))}};
  const std::vector<eval::TrackerEvaluation> evaluations =
      eval::EvaluateTrackers(estimates, recording, options);
  std::cout << eval::FormatAteTable(evaluations);
  if (recording.Agents().size() > 1) std::cout << "\n" << eval::FormatPairTable(evaluations);
  if (flags.Has("csv")) {
    eval::WriteTextFile(flags.Get("csv"), eval::FormatAteCsv(evaluations));
    std::cout << "wrote " << flags.Get("csv") << "\n";
  }
  return 0;
}

int RunCompare(const Flags& flags) {
  const std::string data = flags.Get("data");
  const Recording recording = ReadCheckedRecording(flags, data);
  if (flags.Has("out")) {
    io::PrepareOutputFolder(flags.Get("out"), flags.Has("force"),
                            {{"ate.csv", "pose_errors.csv", "*/", "*.tum"}});
  }
  TrackerRegistry& registry = TrackerRegistry::Instance();
  const std::vector<std::string> methods =
      flags.Has("methods") ? SplitComma(flags.Get("methods")) : registry.Names();
  std::map<std::string, Trajectories> estimates;
  for (const std::string& method : methods) {
    if (!flags.Has("methods") && IsLearned(method) && !learned::Runtime().available) {
      std::cerr << "compare: " << method << " skipped: " << learned::NotBuiltInMessage(method)
                << "\n";
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    std::unique_ptr<Tracker> tracker =
        registry.Create(method, ConfigFor(method, flags, recording, data));
    estimates[method] = tracker->Track(recording);
    WithholdNonsense(method, recording.anchors, &estimates[method]);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char line[160];
    std::snprintf(line, sizeof(line), "compare: %s done in %.1f ms\n", method.c_str(),
                  seconds * 1e3);
    std::cerr << line;
    if (flags.Has("out")) {
      const std::string dir = flags.Get("out") + "/" + method;
      io::PrepareOutputSubfolder(dir);
      WriteTrajectories(estimates[method], dir);
    }
  }
  const std::vector<eval::TrackerEvaluation> evaluations =
      eval::EvaluateTrackers(estimates, recording);
  std::cout << "ATE against " << data << "/gt.csv (metres, no alignment):\n"
            << eval::FormatAteTable(evaluations);
  if (recording.Agents().size() > 1) std::cout << "\n" << eval::FormatPairTable(evaluations);
  for (const auto& [method, trajectories] : estimates) {
    const eval::NeesResult nees = eval::PositionNees(trajectories, recording);
    if (nees.n == 0) continue;
    char line[200];
    std::snprintf(line, sizeof(line),
                  "%s covariance: (x, y) NEES mean %.2f (2 = consistent), %.1f%% inside the "
                  "95%% ellipse, %d poses\n",
                  method.c_str(), nees.mean, 100.0 * nees.inside_95, nees.n);
    std::cout << line;
  }
  if (flags.Has("out")) {
    eval::WriteTextFile(flags.Get("out") + "/ate.csv", eval::FormatAteCsv(evaluations));
    eval::WritePoseErrorsCsv(evaluations, flags.Get("out") + "/pose_errors.csv");
    std::cout << "wrote " << flags.Get("out") << "/{TRACKER/AGENT.tum,ate.csv,pose_errors.csv}\n";
  }
  return 0;
}

}  // namespace rovar::app
