// rovar calibrate, rovar version
#include <ceres/ceres.h>

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "rovar/error.hpp"
#include "rovar/learned/runtime.hpp"
#include "rovar/sim/calibration.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar::app {

int RunCalibrate(const Flags& flags) {
  namespace fs = std::filesystem;
  const std::string data = ResolvePath(flags.Get("data"));
  const std::string out = flags.Get("out");
  const sim::UwbModelParams base = sim::LoadUwbModelParams(ResolvePath(flags.Get("base")));
  std::vector<sim::UwbLinkStats> real;
  const fs::path jf =
      fs::path(data) /
      "JaronFontaine+UWB-dataset-from-an-office-industrial-and-university-environment";
  const fs::path cu = fs::path(data) / "cucudasluv+UWB-dataset";
  if (!fs::exists(jf)) throw DataError(jf.string(), 0, 0, "", "dataset folder not found");
  std::cerr << "calibrate: reading " << jf.string() << "\n";
  real.push_back(sim::JaronFontaineStats(jf.string()));
  if (fs::exists(cu)) {
    std::cerr << "calibrate: reading " << cu.string() << "\n";
    real.push_back(sim::CucudasluvStaticStats(cu.string()));
  }
  const sim::UwbModelParams fitted = sim::FitUwbModel(real, base);
  sim::WriteFittedUwbModel(real, fitted, out);
  std::cout << "wrote " << out << " (fitted to " << real.size() << " real dataset(s))\n";
  return 0;
}

int RunVersion(const Flags&) {
  const learned::RuntimeInfo torch = learned::Runtime();
  std::cout << "rovar " << ROVAR_VERSION << "\n"
            << "ceres " << CERES_VERSION_STRING << ", SuiteSparse: "
            << (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ? "yes"
                                                                                      : "NO")
            << "\n"
            << "libtorch: " << (torch.available ? torch.torch_version : std::string("not built in"))
            << "\n"
            << "trackers:";
  for (const std::string& name : TrackerRegistry::Instance().Names()) std::cout << " " << name;
  std::cout << "\n";
  return 0;
}

}  // namespace rovar::app
