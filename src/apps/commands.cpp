#include "commands.hpp"

#include <filesystem>

namespace rovar::app {

std::string ResolvePath(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::exists(path) || fs::path(path).is_absolute()) return path;
  const fs::path in_source = fs::path(ROVAR_SOURCE_DIR) / path;
  return fs::exists(in_source) ? in_source.lexically_normal().string() : path;
}

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"simulate",
       "simulate a recording in an environment, or print the calibration report (--report)",
       "",
       {{"env", "FILE", "environment YAML (config/environments/NAME.yaml)", ""},
        {"conditions", "C", "favorable | practical", "favorable"},
        {"motion", "M", "walk | run", "walk"},
        {"agents", "N", "agents on the path, 1..3", "1"},
        {"seed", "S", "random seed", "1"},
        {"path", "NAME", "path of the environment to follow (default: its first)", ""},
        {"laps", "N", "laps of a closed path / traversals of an open one", "1"},
        {"inter-agent", "", "also simulate UWB ranges between the agents' tags", ""},
        {"out", "DIR", "recording folder to write", ""},
        {"uwb-model", "FILE", "UWB channel model", "config/sim/uwb_model.yaml"},
        {"vo-model", "FILE", "VO model", "config/sim/vo_model.yaml"},
        {"report", "", "print simulated vs target (real data, paper) calibration table", ""},
        {"data", "DIR", "real datasets for --report", "../shared/data"}},
       RunSimulate},
      {"inspect",
       "validate a recording and summarise its streams",
       "DIR",
       {{"skip-bad-rows", "", "skip (and count) invalid rows instead of stopping", ""}},
       RunInspect},
      {"track",
       "run one tracker on a recording and write a TUM trajectory per agent",
       "",
       {{"method", "NAME", "tracker name (--list shows them)", "vo"},
        {"data", "DIR", "recording folder", ""},
        {"out", "DIR", "folder for AGENT.tum files", ""},
        {"list", "", "list the registered trackers", ""},
        {"selector", "FILE",
         "anchor-selector model for rf, e.g. data/models/anchor_selector.yml (default: all "
         "anchors)",
         ""}},
       RunTrack},
      {"eval",
       "evaluate estimated trajectories against a recording's ground truth",
       "",
       {{"gt", "DIR", "recording folder with gt.csv", ""},
        {"est", "DIR", "folder of AGENT.tum estimates", ""},
        {"align", "A", "none | se2 | se3 (Umeyama, for relative trackers)", "none"},
        {"max-gap", "S", "association tolerance to GT, seconds", "0.1"},
        {"csv", "FILE", "also write the table as CSV", ""}},
       RunEval},
      {"compare",
       "run every registered tracker on a recording and print the ATE table",
       "",
       {{"data", "DIR", "recording folder", ""},
        {"out", "DIR", "write each tracker's trajectories to OUT/TRACKER/", ""},
        {"methods", "A,B", "comma-separated trackers (default: all registered)", ""},
        {"selector", "FILE",
         "anchor-selector model for rf, e.g. data/models/anchor_selector.yml (default: all "
         "anchors)",
         ""}},
       RunCompare},
      {"calibrate",
       "fit the simulator's UWB channel model to the real DW1000 data",
       "",
       {{"data", "DIR", "real datasets folder", "../shared/data"},
        {"base", "FILE", "model whose materials are kept", "config/sim/uwb_model.yaml"},
        {"out", "FILE", "where to write the fitted model", ""}},
       RunCalibrate},
      {"import",
       "convert a public UWB dataset run into a rovar recording",
       "",
       {{"dataset", "KIND", "rcv | lias | cucudasluv", ""},
        {"src", "DIR", "the dataset folder (under ../shared/data)", ""},
        {"run", "NAME", "rcv: sequenceN; lias: fast | mid; cucudasluv: LOS/Trajectory_A/Case_1",
         ""},
        {"out", "DIR", "recording folder to write", ""}},
       RunImport},
      {"nlos-benchmark",
       "NLoS identification on the real DW1000 diagnostics: rule vs classifiers",
       "",
       {{"data", "DIR", "the JaronFontaine dataset folder",
         "../shared/data/"
         "JaronFontaine+UWB-dataset-from-an-office-industrial-and-university-environment"},
        {"rule-db", "DB", "threshold of the rx - fp rule", "6"}},
       RunNlosBenchmark},
      {"train-selector",
       "train the anchor selector (classifier chain) on recordings with GT",
       "",
       {{"data", "DIR...", "recording folders with gt.csv (several: repeat or list)", ""},
        {"out", "FILE", "model file to write", ""},
        {"k", "K", "anchors to select", "3"},
        {"model", "M", "svm | logreg | rtrees | auto", "auto"},
        {"seed", "S", "random seed", "42"}},
       RunTrainSelector},
      {"rf-report",
       "the RF module's measurements: real-data multilateration, the paper's Figs. 4, 7-8",
       "",
       {{"data", "DIR", "real datasets folder", "../shared/data"},
        {"quick", "", "fewer, shorter runs (seconds instead of ~2 minutes)", ""},
        {"seed", "S", "simulation seed", "1"},
        {"csv", "FILE", "also write the rows as CSV", ""}},
       RunRfReport},
      {"version", "print the version and what this build includes", "", {}, RunVersion},
  };
  return commands;
}

}  // namespace rovar::app
