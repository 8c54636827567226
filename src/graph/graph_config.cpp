#include "rovar/graph/graph_config.hpp"

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "io/yaml_params.hpp"
#include "rovar/error.hpp"
#include "rovar/graph/factor_builder.hpp"

namespace rovar::graph {
namespace {

using Field = io::ParamField<SmootherOptions>;

const std::vector<Field>& WindowFields() {
  using P = SmootherOptions;
  static const std::vector<Field> fields = {
      io::RealField("lag_s", &P::lag_s),
      io::IntegerField("max_nodes", &P::max_nodes),
      io::RealField("init_yaw_sigma_rad", &P::init_yaw_sigma_rad),
      io::RealField("init_max_s", &P::init_max_s),
      io::IntegerField("init_max_iterations", &P::init_max_iterations),
      io::IntegerField("max_iterations", &P::max_iterations),
      io::RealField("function_tolerance", &P::function_tolerance),
      io::FlagField("carry_trust_region", &P::carry_trust_region),
      io::RealField("max_solve_time_s", &P::max_solve_time_s),
      io::FlagField("newest_covariance", &P::newest_covariance),
      io::RealField("covariance_scale", &P::covariance_scale),
      io::RealField("max_output_sigma_m", &P::max_output_sigma_m),
  };
  return fields;
}

const std::vector<Field>& BatchFields() {
  using P = SmootherOptions;
  static const std::vector<Field> fields = {
      io::IntegerField("max_iterations", &P::batch_max_iterations),
      io::FlagField("covariances", &P::batch_covariances),
      io::IntegerField("threads", &P::batch_threads),
      io::RealField("function_tolerance", &P::batch_function_tolerance),
      io::FlagField("carry_trust_region", &P::batch_carry_trust_region),
      io::IntegerField("max_retunes", &P::batch_max_retunes),
  };
  return fields;
}

struct NodeSettings {
  double fill_rate_hz = 5.0;
  double horizon_s = 30.0;
  double vo_gap_s = 0.5;
  double vo_gap_intervals = 5.0;
  double first_position_sigma_m = 5.0;
  double first_yaw_sigma_rad = 3.0;
  double no_vo_sigma_mps = 1.5;
  double height_walk_sigma_m = 0.5;
  double height_floor_m = 0.0;
};

const std::vector<io::ParamField<NodeSettings>>& NodeFields() {
  using P = NodeSettings;
  static const std::vector<io::ParamField<P>> fields = {
      io::RealField("fill_rate_hz", &P::fill_rate_hz),
      io::RealField("horizon_s", &P::horizon_s),
      io::RealField("vo_gap_s", &P::vo_gap_s),
      io::RealField("vo_gap_intervals", &P::vo_gap_intervals),
      io::RealField("first_position_sigma_m", &P::first_position_sigma_m),
      io::RealField("first_yaw_sigma_rad", &P::first_yaw_sigma_rad),
      io::RealField("no_vo_sigma_mps", &P::no_vo_sigma_mps),
      io::RealField("height_walk_sigma_m", &P::height_walk_sigma_m),
      io::RealField("height_floor_m", &P::height_floor_m),
  };
  return fields;
}

void RequireMap(const std::string& path, const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) io::FailAtYaml(path, node.Mark(), key, "expected a map");
}

}  // namespace

bool GraphConfig::IsValid(std::string* error) const {
  if (mode != "batch" && mode != "online") {
    if (error) *error = "GraphConfig: mode must be batch or online";
    return false;
  }
  if (!(fill_rate_hz >= 0.0)) {
    if (error) *error = "GraphConfig: fill_rate_hz must be >= 0";
    return false;
  }
  if (!(horizon_s > 0.0) || horizon_s > 86400.0) {
    if (error) *error = "GraphConfig: horizon_s must be in (0, 86400]";
    return false;
  }
  if (!(vo_gap_s > 0.0) || !(vo_gap_intervals > 0.0) || !std::isfinite(vo_gap_s) ||
      !std::isfinite(vo_gap_intervals)) {
    if (error) *error = "GraphConfig: vo_gap_s and vo_gap_intervals must be finite and > 0";
    return false;
  }
  return smoother.IsValid(error);
}

GraphConfig LoadGraphConfig(const std::string& path) {
  const YAML::Node root = io::LoadYamlMap(path, "tracker settings");
  GraphConfig config;
  config.factors.factors.clear();
  std::set<std::string> seen;
  for (const auto& item : root) {
    const std::string key = item.first.Scalar();
    if (!seen.insert(key).second) io::FailAtYaml(path, item.first.Mark(), key, "duplicate key");
    const YAML::Node& value = item.second;
    if (key == "mode") {
      if (!value.IsScalar() || (value.Scalar() != "batch" && value.Scalar() != "online")) {
        io::FailAtYaml(path, value.Mark(), key, "expected batch | online");
      }
      config.mode = value.Scalar();
    } else if (key == "window") {
      RequireMap(path, value, key);
      io::ReadParamFields(path, value, WindowFields(), &config.smoother);
    } else if (key == "batch") {
      RequireMap(path, value, key);
      io::ReadParamFields(path, value, BatchFields(), &config.smoother);
    } else if (key == "nodes") {
      RequireMap(path, value, key);
      NodeSettings nodes;
      io::ReadParamFields(path, value, NodeFields(), &nodes);
      config.fill_rate_hz = nodes.fill_rate_hz;
      config.horizon_s = nodes.horizon_s;
      config.vo_gap_s = nodes.vo_gap_s;
      config.vo_gap_intervals = nodes.vo_gap_intervals;
      config.smoother.first_position_sigma_m = nodes.first_position_sigma_m;
      config.smoother.first_yaw_sigma_rad = nodes.first_yaw_sigma_rad;
      config.smoother.no_vo_sigma_mps = nodes.no_vo_sigma_mps;
      config.smoother.height_walk_sigma_m = nodes.height_walk_sigma_m;
      config.smoother.height_floor_m = nodes.height_floor_m;
    } else if (key == "factors") {
      RequireMap(path, value, key);
      for (const auto& factor : value) {
        const std::string name = factor.first.Scalar();
        const YAML::Node& params = factor.second;
        std::map<std::string, std::string> values;
        if (!params.IsNull()) {
          RequireMap(path, params, "factors." + name);
          for (const auto& p : params) {
            if (!p.second.IsScalar()) {
              io::FailAtYaml(path, p.second.Mark(), "factors." + name + "." + p.first.Scalar(),
                             "expected a scalar");
            }
            values[p.first.Scalar()] = p.second.Scalar();
          }
        }
        for (const auto& [existing, unused] : config.factors.factors) {
          if (existing == name)
            io::FailAtYaml(path, factor.first.Mark(), "factors." + name, "duplicate factor");
          // The motion-model fallback asks whether the imu factor covered the interval.
          if (existing == "constant_velocity" && name == "imu") {
            io::FailAtYaml(path, factor.first.Mark(), "factors." + name,
                           "must be listed before constant_velocity");
          }
        }
        FactorParams fp(path, name, values);
        // Validate now (unknown type, bad or unknown params), with the file's location.
        try {
          MakeFactorBuilder(name, fp);
        } catch (const DataError& e) {
          if (e.file().empty())
            io::FailAtYaml(path, factor.first.Mark(), "factors." + name, e.what());
          throw;
        }
        config.factors.factors.emplace_back(name, FactorParams(path, name, values));
      }
    } else {
      io::FailAtYaml(path, item.first.Mark(), key, "unknown key");
    }
  }
  for (const char* required : {"window", "batch", "nodes", "factors"}) {
    if (seen.count(required) == 0) throw DataError(path, 0, 0, required, "missing key");
  }
  std::string error;
  if (!config.IsValid(&error)) throw DataError(path, 0, 0, "", error);
  return config;
}

}  // namespace rovar::graph
