#pragma once
// `rovar simulate --report`: the simulator's calibration table. Simulates every shipped
// environment under favorable and practical conditions, measures the same figures on
// the simulated recordings that the real DW1000 datasets and the paper report, and puts
// them side by side with the relative deviation (target: within 25%).

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "rovar/sim/uwb_model.hpp"
#include "rovar/sim/vo_model.hpp"

namespace rovar::sim {

struct SimReportOptions {
  std::string data_dir = "../shared/data";  // real datasets (optional)
  std::string environments_dir = "config/environments";
  std::vector<std::string> environments = {"office-1", "office-2", "home", "office-3"};
  uint64_t seed = 1;
  int seeds_per_case = 2;   // recordings per environment x conditions
  double tolerance = 0.25;  // relative deviation counted as "ok"
};

struct SimReportRow {
  std::string quantity;  // what is measured, with its unit
  double simulated = 0.0;
  std::optional<double> target;     // none when the source is unavailable
  std::optional<double> target_hi;  // set when the target is a band [target, target_hi]
  std::string source;               // where the target comes from
  std::string note;                 // why a deviation is expected, or what is missing
  // "ok" (within tolerance or inside the band), "off", or "n/a" (no target available).
  std::string Status(double tolerance) const;
};

struct SimReport {
  std::vector<SimReportRow> rows;
  std::vector<std::string> notes;
  double tolerance = 0.25;
};

// Progress lines go to *progress when given.
SimReport BuildSimReport(const UwbModelParams& uwb,
                         const VoModelParams& vo,
                         const SimReportOptions& options,
                         std::ostream* progress = nullptr);

std::string FormatSimReport(const SimReport& report);

}  // namespace rovar::sim
