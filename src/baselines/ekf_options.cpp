// EkfOptions: validation and the strict YAML form (include/rovar/baselines/ekf.hpp).
#include <cmath>
#include <sstream>

#include "io/yaml_params.hpp"
#include "rovar/baselines/ekf.hpp"
#include "rovar/error.hpp"

namespace rovar::baselines {
namespace {

constexpr const char* kUpdateKey = "update";

// Every numeric setting, in file order (load, save and SameSettings go through it).
const std::vector<io::ParamField<EkfOptions>>& Fields() {
  using O = EkfOptions;
  static const std::vector<io::ParamField<O>> fields = {
      io::RealField("position_sigma", &O::position_sigma, "process noise of x and y, m / sqrt(s)"),
      io::RealField("yaw_sigma", &O::yaw_sigma, "process noise of yaw, rad / sqrt(s)"),
      io::RealField("speed_sigma", &O::speed_sigma, "process noise of the speed, (m/s) / sqrt(s)"),
      io::RealField("no_vo_noise_scale", &O::no_vo_noise_scale,
                    "process noise variance factor without VO (constant-speed model)"),
      io::RealField("range_sigma_m", &O::range_sigma_m, "ranges: sigma of one UWB range, m"),
      io::IntegerField("range_noise_window", &O::range_noise_window,
                       "ranges: > 0: the range noise from this many newest innovations; 0: fixed"),
      io::RealField("fix_sigma_m", &O::fix_sigma_m,
                    "fix: range sigma of the multilateration fix's covariance, m"),
      io::RealField("range_gate_chi2", &O::range_gate_chi2, "gate of a range, chi-square 1 dof"),
      io::RealField("fix_gate_chi2", &O::fix_gate_chi2, "gate of a fix, chi-square 2 dof"),
      io::IntegerField("max_rejected_epochs", &O::max_rejected_epochs,
                       "restart after this many epochs in a row with every measurement gated"),
      io::RealField("init_min_path_m", &O::init_min_path_m,
                    "yaw initialisation: distance moved first, m"),
      io::IntegerField("init_min_fixes", &O::init_min_fixes,
                       "yaw initialisation: fixes needed at least"),
      io::RealField("init_window_s", &O::init_window_s,
                    "yaw initialisation without VO: fixes of the last seconds"),
      io::RealField("init_speed_sigma", &O::init_speed_sigma,
                    "random-walk speed while the yaw is unknown, m/s"),
      io::RealField("init_min_yaw_sigma", &O::init_min_yaw_sigma,
                    "floor of the initial yaw sigma, rad"),
  };
  return fields;
}

}  // namespace

EkfUpdate ParseEkfUpdate(const std::string& text) {
  if (text == "ranges") return EkfUpdate::kRanges;
  if (text == "fix") return EkfUpdate::kFix;
  throw DataError("", 0, 0, kUpdateKey,
                  "unknown EKF update '" + text + "'; valid values: ranges, fix");
}

const char* ToString(EkfUpdate update) {
  switch (update) {
    case EkfUpdate::kRanges:
      return "ranges";
    case EkfUpdate::kFix:
      return "fix";
  }
  return "unknown";
}

bool EkfOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& why) {
    if (error) *error = "EkfOptions: " + why;
    return false;
  };
  if (update != EkfUpdate::kRanges && update != EkfUpdate::kFix) {
    return fail("update must be ranges or fix");
  }
  for (const io::ParamField<EkfOptions>& field : Fields()) {
    if (field.real != nullptr && !std::isfinite(this->*field.real)) {
      return fail(std::string(field.name) + " must be finite");
    }
  }
  if (!(position_sigma > 0.0)) return fail("position_sigma must be > 0");
  if (!(yaw_sigma > 0.0)) return fail("yaw_sigma must be > 0");
  if (!(speed_sigma > 0.0)) return fail("speed_sigma must be > 0");
  if (!(no_vo_noise_scale >= 1.0)) return fail("no_vo_noise_scale must be >= 1");
  if (!(range_sigma_m > 0.0)) return fail("range_sigma_m must be > 0");
  if (range_noise_window < 0) return fail("range_noise_window must be >= 0");
  if (!(fix_sigma_m > 0.0)) return fail("fix_sigma_m must be > 0");
  if (!(range_gate_chi2 > 0.0)) return fail("range_gate_chi2 must be > 0");
  if (!(fix_gate_chi2 > 0.0)) return fail("fix_gate_chi2 must be > 0");
  if (max_rejected_epochs < 1) return fail("max_rejected_epochs must be >= 1");
  if (!(init_min_path_m > 0.0)) return fail("init_min_path_m must be > 0");
  if (init_min_fixes < 3) return fail("init_min_fixes must be >= 3");
  if (!(init_window_s > 0.0)) return fail("init_window_s must be > 0");
  if (!(init_speed_sigma > 0.0)) return fail("init_speed_sigma must be > 0");
  if (!(init_min_yaw_sigma > 0.0)) return fail("init_min_yaw_sigma must be > 0");
  return epochs.IsValid(error) && multilateration.IsValid(error) && vo.IsValid(error);
}

bool EkfOptions::SameSettings(const EkfOptions& other) const {
  return update == other.update && io::SameParamFields(*this, other, Fields());
}

EkfOptions LoadEkfOptions(const std::string& path) {
  const YAML::Node root = io::LoadYamlMap(path, "EKF settings");
  EkfOptions options;
  bool has_update = false;
  io::ReadParamFields<EkfOptions>(
      path, root, Fields(), &options, [&](const std::string& key, const YAML::Node& node) {
        if (key != kUpdateKey) return false;
        if (!node.IsScalar()) io::FailAtYaml(path, node.Mark(), key, "expected ranges or fix");
        try {
          options.update = ParseEkfUpdate(node.Scalar());
        } catch (const DataError& e) {
          io::FailAtYaml(path, node.Mark(), key, e.message());
        }
        has_update = true;
        return true;
      });
  if (!has_update) throw DataError(path, 0, 0, kUpdateKey, "missing key");
  std::string error;
  if (!options.IsValid(&error)) throw DataError(path, 0, 0, "", error);
  return options;
}

void SaveEkfOptions(const EkfOptions& options,
                    const std::string& path,
                    const std::string& comment) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(path, 0, 0, "", error);
  std::ostringstream out;
  out << "# EKF baseline settings (rovar::baselines::EkfOptions, "
         "include/rovar/baselines/ekf.hpp).\n"
      << "# Strict: every key must be present, no others.\n";
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  out << kUpdateKey << ": " << ToString(options.update) << "  # ranges | fix\n";
  io::WriteParamFields(options, Fields(), out);
  io::WriteTextFile(path, out.str());
}

}  // namespace rovar::baselines
