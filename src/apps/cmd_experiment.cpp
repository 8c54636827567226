// rovar experiment
#include <glog/logging.h>

#include <algorithm>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rovar/error.hpp"
#include "rovar/experiments/suite.hpp"
#include "rovar/learned/runtime.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar::app {

int RunExperiment(const Flags& flags) {
  if (flags.Get("suite") != "paper") {
    throw DataError("experiment: unknown suite '" + flags.Get("suite") + "' (known: paper)");
  }
  experiments::SuiteOptions options;
  options.quick = flags.Has("quick");
  options.config_dir = ResolvePath("config");
  options.out_dir = flags.Get("out");
  options.seed = flags.GetUint64("seed");
  options.data_dir = ResolvePath(flags.Get("data"));
  options.learned = learned::Runtime().available;
  options.net = ResolvePath(flags.Get("net"));
  options.bb_net = ResolvePath(flags.Get("bb-net"));
  const std::string selector =
      flags.Has("selector") ? flags.Get("selector") : std::string(kShippedAnchorSelector);
  if (selector == "none") {
    throw DataError("experiment: the learned stages read the anchor selector: give a selector");
  }
  options.selector = ResolvePath(selector);
  options.train_models = !options.quick && !flags.Has("no-training");
  const TrackerRegistry& registry = TrackerRegistry::Instance();
  if (flags.Has("methods")) {
    const std::vector<std::string> known = registry.Names();
    for (const std::string& m : flags.GetAll("methods")) {
      if (std::find(known.begin(), known.end(), m) == known.end()) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        throw DataError("experiment: unknown tracker '" + m + "' (known: " + list + ")");
      }
      options.methods.push_back(m);
    }
  } else {
    for (const std::string& m : registry.Names()) {
      if (IsLearned(m) && !learned::Runtime().available) {
        std::cerr << "experiment: " << m << " skipped: " << learned::NotBuiltInMessage(m) << "\n";
        continue;
      }
      options.methods.push_back(m);
    }
  }
  const auto config = [&flags](const std::string& method, const Recording& recording) {
    return ConfigFor(method, flags, recording, "");
  };
  const auto progress = [](const std::string& line) {
    std::cerr << "experiment: " << line << "\n";
  };
  // The trackers' INFO lines per recording would drown the progress lines.
  FLAGS_minloglevel = std::max(FLAGS_minloglevel, static_cast<int>(google::GLOG_WARNING));
  const experiments::SuiteResult result = experiments::RunPaperSuite(options, config, progress);
  progress("plotting");
  experiments::WriteReport(result, options);
  std::cout << "wrote " << options.out_dir << "/report.md and " << options.out_dir
            << "/report.html (" << result.seconds << " s)\n";
  return 0;
}

}  // namespace rovar::app
