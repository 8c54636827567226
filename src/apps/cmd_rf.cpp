// rovar import, rovar nlos-benchmark, rovar train-selector
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "rovar/error.hpp"
#include "rovar/io/importers.hpp"
#include "rovar/io/output.hpp"
#include "rovar/recording.hpp"
#include "rovar/rf/anchor_selector.hpp"
#include "rovar/rf/nlos_classifier.hpp"
#include "rovar/rf/rf_report.hpp"
#include "rovar/rf/selector_training.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/wall_map.hpp"
#include "rovar/trajectory.hpp"

namespace rovar::app {

int RunImport(const Flags& flags) {
  const std::string kind = flags.Get("dataset");
  io::ImportOptions options;
  options.run = flags.GetOr("run", "");
  const std::string src = ResolvePath(flags.Get("src"));
  const std::string out = flags.Get("out");
  io::ImportReport report;
  Trajectories baselines;
  const Recording recording = io::ImportDataset(kind, src, options, &report, &baselines);
  io::OutputFiles own = io::RecordingOutputFiles();
  own.patterns.insert(own.patterns.end(), {"*/", "*.tum"});  // baselines/NAME/*.tum
  io::PrepareOutputFolder(out, flags.Has("force"), own);
  WriteRecording(recording, out);
  std::cout << io::FormatImportReport(report);
  // The dataset's own estimates, on the same clock, for a side-by-side evaluation.
  for (const auto& [name, trajectory] : baselines) {
    WriteTrajectories({{trajectory.agent, trajectory}}, out + "/baselines/" + name);
    std::cout << "wrote the dataset's " << name << " estimate to " << out << "/baselines/" << name
              << "/\n";
  }
  std::cout << "wrote " << out << ": " << recording.Agents().size() << " agent(s), "
            << recording.uwb.size() << " ranges, " << recording.gt.size() << " GT poses\n";
  return 0;
}

int RunNlosBenchmark(const Flags& flags) {
  const std::string data = ResolvePath(flags.Get("data"));
  rf::NlosBenchmarkOptions options;
  options.rule_threshold_db = flags.GetDouble("rule-db");
  options.progress = [](const std::string& line) {
    std::cerr << "nlos-benchmark: " << line << "\n";
  };
  const std::vector<rf::NlosBenchmarkRow> rows = rf::RunNlosBenchmark(data, options);
  std::cout << rf::FormatNlosBenchmark(rows);
  return 0;
}

int RunRfReport(const Flags& flags) {
  rf::RfReportOptions options;
  options.data_dir = ResolvePath(flags.Get("data"));
  options.config_dir = ResolvePath("config");
  options.quick = flags.Has("quick");
  options.seed = flags.GetUint64("seed");
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  const rf::RfReport report = rf::BuildRfReport(
      options, [](const std::string& line) { std::cerr << "rf-report: " << line << "\n"; });
  std::cout << rf::FormatRfReport(report);
  if (flags.Has("csv")) {
    std::ofstream out(flags.Get("csv"));
    out << rf::FormatRfReportCsv(report);
    if (!out) throw DataError(flags.Get("csv"), 0, 0, "", "cannot write");
  }
  return 0;
}

int RunTrainSelector(const Flags& flags) {
  rf::SelectorLabelOptions label;
  label.k = flags.GetInt("k");
  std::vector<rf::SelectorSample> samples;
  // --data A B C, --data A --data B, or --data A,B: every folder given.
  std::vector<std::string> dirs = flags.GetAll("data");
  dirs.insert(dirs.end(), flags.positionals().begin(), flags.positionals().end());
  if (dirs.empty()) throw DataError("train-selector: give one or more recordings with --data");
  for (size_t i = 0; i < dirs.size(); ++i) {
    const Recording recording = ReadRecording(dirs[i]);
    std::unique_ptr<sim::WallMap> map;
    if (flags.Has("map")) {
      map = std::make_unique<sim::WallMap>(
          sim::LoadEnvironment(EnvironmentMapPath(flags.Get("map"), recording, dirs[i])));
    }
    label.wall_map = map.get();
    const std::vector<rf::SelectorSample> part = rf::BuildSelectorSamples(recording, label);
    samples.insert(samples.end(), part.begin(), part.end());
    std::cerr << "train-selector: [" << i + 1 << "/" << dirs.size() << "] " << dirs[i] << ": "
              << part.size() << " labelled epochs\n";
  }
  rf::AnchorSelectorOptions options;
  options.k = label.k;
  options.model = flags.Get("model");
  options.seed = flags.GetUint64("seed");
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  std::cerr << "train-selector: training on " << samples.size() << " epochs (model "
            << options.model << ")\n";
  rf::SelectorTrainReport report;
  const rf::AnchorSelector selector = rf::AnchorSelector::Train(samples, options, &report);
  selector.Save(flags.Get("out"));
  std::cout << "model " << report.model << (report.uses_power ? " (range + power" : " (range only")
            << (report.uses_context ? ", fit context" : "") << (report.uses_los ? ", map" : "")
            << "), " << report.train_samples << " train / " << report.validation_samples
            << " validation epochs\n";
  for (const auto& [model, accuracy] : report.validation_accuracy) {
    std::cout << "  validation subset accuracy " << model << ": " << accuracy << "\n";
  }
  if (!report.note.empty()) std::cout << "note: " << report.note << "\n";
  std::cout << "wrote " << flags.Get("out") << "\n";
  return 0;
}

}  // namespace rovar::app
