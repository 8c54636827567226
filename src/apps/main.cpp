// rovar: indoor multi-agent tracking by fusing UWB ranges and visual odometry.
// `rovar VERB [flags]`; `rovar --help` lists the verbs, `rovar VERB --help` their flags.

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rovar/error.hpp"
#include "rovar/trackers/tracker.hpp"

namespace {

void PrintUsage(std::ostream& out) {
  out << "usage: rovar VERB [flags]   (rovar VERB --help for the verb's flags)\n\nverbs:\n";
  for (const rovar::app::Command& command : rovar::app::Commands()) {
    std::string name = "  " + command.name;
    name.resize(14, ' ');
    out << name << command.summary << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  rovar::RegisterBuiltinTrackers();
  // The batch smoother relies on SuiteSparse; a Ceres built without it is a broken install.
  if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
    std::cerr << "rovar: error: this Ceres was built without SuiteSparse; install Debian's "
                 "libceres-dev (scripts/bootstrap.sh)\n";
    return 1;
  }
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    PrintUsage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string verb = argv[1];
  for (const rovar::app::Command& command : rovar::app::Commands()) {
    if (command.name != verb) continue;
    std::vector<std::string> args(argv + 2, argv + argc);
    for (const std::string& arg : args) {
      if (arg == "--help" || arg == "-h") {
        std::cout << "usage: rovar " << command.name << " " << command.usage << " [flags]\n"
                  << command.summary << "\n\nflags:\n"
                  << rovar::app::FlagsHelp(command.flags);
        return 0;
      }
    }
    try {
      const rovar::app::Flags flags(args, command.flags);
      return command.run(flags);
    } catch (const rovar::DataError& e) {
      std::cerr << "rovar " << verb << ": error: " << e.what() << "\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "rovar " << verb << ": internal error: " << e.what() << "\n";
      return 3;
    }
  }
  std::cerr << "rovar: unknown verb '" << verb << "'\n\n";
  PrintUsage(std::cerr);
  return 2;
}
