// DW1000-like two-way-ranging channel model (DESIGN.md "Simulator"; paper Sec. 4.2.1).
// For one link of true distance d (m) crossing walls w_1..w_k (k = walls crossed):
//
// Range (m):
//   r = d + e0 + sum_i b_i + s,  e0 ~ N(los_bias_m, los_sigma_m); r <= 0 is not reported
//   (as a DW1000 reports no range; readers take ranges > 0 only)
//   b_i = nlos_bias_per_wall_m * bias_scale(w_i) * exp(nlos_bias_log_sigma * n_i)
//         (log-normal, median nlos_bias_per_wall_m * bias_scale, always positive)
//   s ~ N(0, nlos_sigma_per_wall_m * sqrt(k))        (only when k > 0)
// so a LoS link (k = 0) is Gaussian and every wall adds a positive excess delay.
// With a link's RangeErrorMemory (SimOptions::range_error_time_constant_s), the standard
// normals behind e0, each n_i and s are Gauss-Markov processes of that link over time:
// each range keeps this distribution, consecutive ranges of the link correlate.
//
// Received power (dBm):
//   rx = p0_dbm - 10 n log10(max(d, 0.5)) - sum_i attenuation_db(w_i) + N(0, power_sigma_db)
// Link budget (dBm), with the same noise draw:
//   link = p0_dbm - 10 n_link log10(max(d, 0.5)) - sum_i attenuation_db(w_i) + noise
// Under sensitivity_dbm the exchange fails: Sample returns nullopt, no range. n (fitted)
// describes the power the DW1000 reports, which compresses strong signals; n_link (~2)
// the physical loss that decides the reach.
//
// First-path power: fp = rx - Pd with
//   LoS:  Pd = max(0, N(los_rx_minus_fp_db, los_rx_minus_fp_sigma_db))
//   NLoS: Pd = max(0, N(los_rx_minus_fp_db + k nlos_rx_minus_fp_per_wall_db,
//                       nlos_rx_minus_fp_sigma_db))
//
// Register values: N = round(N(preamble_count_mean, preamble_count_sigma)) clamped to
// mean +- 3 sigma and to [16, 4096] (DW1000 preamble lengths), and
//   C = 10^((rx + A) / 10) N^2 / 2^17
// which inverts the user manual's P_rx = 10 log10(C 2^17 / N^2) - A exactly (A = 121.74
// at 64 MHz PRF, 113.77 at 16 MHz).
//
// A link flagged NLoS that crosses no listed wall (an obstruction the map does not
// know) counts as one wall of bias_scale 1 and no extra attenuation.
//
// Every draw of one Sample call is made, in a fixed order, before the sensitivity test,
// so a call uses the same amount of randomness whether or not the exchange succeeds.

#include "rovar/sim/uwb_model.hpp"

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "io/yaml_params.hpp"
#include "rovar/error.hpp"
#include "rovar/recording.hpp"

namespace rovar::sim {
namespace {

// Every scalar parameter, in file order (load, save and == go through this table).
const std::vector<io::ParamField<UwbModelParams>>& Fields() {
  using P = UwbModelParams;
  static const std::vector<io::ParamField<P>> fields = {
      io::RealField("prf_mhz", &P::prf_mhz, "DW1000 pulse repetition frequency, 16 or 64 MHz"),
      io::RealField("los_bias_m", &P::los_bias_m, "LoS range error mean, m"),
      io::RealField("los_sigma_m", &P::los_sigma_m, "LoS range error std, m"),
      io::RealField("nlos_bias_per_wall_m", &P::nlos_bias_per_wall_m,
                    "median NLoS excess range per wall (bias_scale 1), m"),
      io::RealField("nlos_bias_log_sigma", &P::nlos_bias_log_sigma,
                    "log-normal sigma of the per-wall excess"),
      io::RealField("nlos_sigma_per_wall_m", &P::nlos_sigma_per_wall_m,
                    "extra Gaussian spread, times sqrt(walls), m"),
      io::RealField("p0_dbm", &P::p0_dbm, "LoS received power at 1 m, dBm"),
      io::RealField("path_loss_exponent", &P::path_loss_exponent, "n in p0 - 10 n log10(d / 1 m)"),
      io::RealField("power_sigma_db", &P::power_sigma_db, "received power noise std, dB"),
      io::RealField("los_rx_minus_fp_db", &P::los_rx_minus_fp_db,
                    "LoS received minus first-path power, mean, dB"),
      io::RealField("los_rx_minus_fp_sigma_db", &P::los_rx_minus_fp_sigma_db,
                    "LoS received minus first-path power, std, dB"),
      io::RealField("nlos_rx_minus_fp_per_wall_db", &P::nlos_rx_minus_fp_per_wall_db,
                    "extra received minus first-path power per wall, dB"),
      io::RealField("nlos_rx_minus_fp_sigma_db", &P::nlos_rx_minus_fp_sigma_db,
                    "NLoS received minus first-path power, std, dB"),
      io::RealField("preamble_count_mean", &P::preamble_count_mean,
                    "preamble accumulation count N (RXPACC), mean"),
      io::RealField("preamble_count_sigma", &P::preamble_count_sigma,
                    "preamble accumulation count N, std"),
      io::RealField("link_path_loss_exponent", &P::link_path_loss_exponent,
                    "physical path-loss exponent of the link budget (drop-outs)"),
      io::RealField("sensitivity_dbm", &P::sensitivity_dbm,
                    "no range when the link budget is under this, dBm"),
  };
  return fields;
}

constexpr const char* kMaterialKeys[] = {"attenuation_db", "bias_scale"};

constexpr double kMinDistanceM = 0.5;  // path loss is flat inside this (near field)
constexpr double kMinPreamble = 16.0;  // plausible RXPACC range
constexpr double kMaxPreamble = 4096.0;

bool ValidMaterialName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

MaterialParams ReadMaterial(const std::string& path,
                            const YAML::Node& node,
                            const std::string& name) {
  const std::string prefix = "materials." + name;
  if (!node.IsMap())
    io::FailAtYaml(path, node.Mark(), prefix, "expected a map with attenuation_db and bias_scale");
  MaterialParams material;
  std::set<std::string> seen;
  for (const auto& item : node) {
    const std::string key = item.first.Scalar();
    const std::string field = prefix + "." + key;
    if (key != kMaterialKeys[0] && key != kMaterialKeys[1]) {
      io::FailAtYaml(path, item.first.Mark(), field, "unknown key");
    }
    if (!seen.insert(key).second) io::FailAtYaml(path, item.first.Mark(), field, "duplicate key");
    const double value = io::YamlNumber(path, item.second, field);
    (key == kMaterialKeys[0] ? material.attenuation_db : material.bias_scale) = value;
  }
  for (const char* key : kMaterialKeys) {
    if (seen.count(key) == 0) io::FailAtYaml(path, node.Mark(), prefix + "." + key, "missing key");
  }
  return material;
}

}  // namespace

bool UwbModelParams::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  for (const io::ParamField<UwbModelParams>& field : Fields()) {
    if (!std::isfinite(this->*field.real)) return fail(std::string(field.name) + " must be finite");
  }
  if (prf_mhz != 16.0 && prf_mhz != 64.0) return fail("prf_mhz must be 16 or 64");
  if (los_sigma_m < 0.0) return fail("los_sigma_m must be >= 0");
  if (nlos_bias_per_wall_m < 0.0) return fail("nlos_bias_per_wall_m must be >= 0");
  if (nlos_bias_log_sigma < 0.0) return fail("nlos_bias_log_sigma must be >= 0");
  if (nlos_sigma_per_wall_m < 0.0) return fail("nlos_sigma_per_wall_m must be >= 0");
  if (path_loss_exponent <= 0.0) return fail("path_loss_exponent must be > 0");
  if (link_path_loss_exponent <= 0.0) return fail("link_path_loss_exponent must be > 0");
  if (power_sigma_db < 0.0) return fail("power_sigma_db must be >= 0");
  if (los_rx_minus_fp_db < 0.0) return fail("los_rx_minus_fp_db must be >= 0");
  if (los_rx_minus_fp_sigma_db < 0.0) return fail("los_rx_minus_fp_sigma_db must be >= 0");
  if (nlos_rx_minus_fp_per_wall_db < 0.0) return fail("nlos_rx_minus_fp_per_wall_db must be >= 0");
  if (nlos_rx_minus_fp_sigma_db < 0.0) return fail("nlos_rx_minus_fp_sigma_db must be >= 0");
  if (preamble_count_mean < kMinPreamble || preamble_count_mean > kMaxPreamble) {
    return fail("preamble_count_mean must be in [16, 4096]");
  }
  if (preamble_count_sigma < 0.0) return fail("preamble_count_sigma must be >= 0");
  if (sensitivity_dbm >= p0_dbm) return fail("sensitivity_dbm must be < p0_dbm");
  for (const auto& [name, material] : materials) {
    if (!ValidMaterialName(name)) {
      return fail("material name '" + name + "' must be non-empty [a-z0-9_]");
    }
    if (!std::isfinite(material.attenuation_db) || material.attenuation_db < 0.0) {
      return fail("materials." + name + ".attenuation_db must be finite and >= 0");
    }
    if (!std::isfinite(material.bias_scale) || material.bias_scale < 0.0) {
      return fail("materials." + name + ".bias_scale must be finite and >= 0");
    }
  }
  return true;
}

bool UwbModelParams::operator==(const UwbModelParams& other) const {
  if (!io::SameParamFields(*this, other, Fields())) return false;
  if (materials.size() != other.materials.size()) return false;
  for (const auto& [name, material] : materials) {
    const auto it = other.materials.find(name);
    if (it == other.materials.end()) return false;
    if (material.attenuation_db != it->second.attenuation_db ||
        material.bias_scale != it->second.bias_scale) {
      return false;
    }
  }
  return true;
}

UwbModelParams LoadUwbModelParams(const std::string& path) {
  const YAML::Node root = io::LoadYamlMap(path, "UWB model parameters");
  UwbModelParams params;
  bool have_materials = false;
  const auto read_materials = [&](const std::string& key, const YAML::Node& node) {
    if (key != "materials") return false;
    have_materials = true;
    if (!node.IsMap()) {
      io::FailAtYaml(path, node.Mark(), key, "expected a map from material name to parameters");
    }
    for (const auto& material : node) {
      const std::string name = material.first.Scalar();
      if (!ValidMaterialName(name)) {
        io::FailAtYaml(path, material.first.Mark(), "materials." + name,
                       "material names are non-empty [a-z0-9_]");
      }
      if (params.materials.count(name) != 0) {
        io::FailAtYaml(path, material.first.Mark(), "materials." + name, "duplicate material");
      }
      params.materials[name] = ReadMaterial(path, material.second, name);
    }
    return true;
  };
  io::ReadParamFields(path, root, Fields(), &params, read_materials);
  if (!have_materials) throw DataError(path, 0, 0, "materials", "missing key");
  std::string error;
  if (!params.IsValid(&error)) throw DataError(path, 0, 0, "", error);
  return params;
}

void SaveUwbModelParams(const UwbModelParams& params, const std::string& path) {
  std::string error;
  CHECK(params.IsValid(&error)) << "SaveUwbModelParams: " << error;
  std::ostringstream out;
  out << "# UWB channel model (rovar::sim::UwbModelParams, equations in src/sim/uwb_model.cpp).\n";
  io::WriteParamFields(params, Fields(), out);
  out << "# Per wall crossed: extra path loss (dB) and the scale of the NLoS range excess.\n";
  out << "materials:\n";
  for (const auto& [name, material] : params.materials) {
    out << "  " << name << ": {attenuation_db: " << io::ExactText(material.attenuation_db)
        << ", bias_scale: " << io::ExactText(material.bias_scale) << "}\n";
  }
  io::WriteTextFile(path, out.str());
}

UwbChannelModel::UwbChannelModel(UwbModelParams params) : params_(std::move(params)) {
  std::string error;
  CHECK(params_.IsValid(&error)) << "UwbModelParams: " << error;
}

namespace {

struct Obstruction {
  double bias_scale;
  double attenuation_db;
};

std::vector<Obstruction> Obstructions(const UwbModelParams& params, const LinkGeometry& link) {
  CHECK_EQ(link.materials.size(), static_cast<size_t>(link.walls_crossed))
      << "LinkGeometry: one material per wall crossed";
  std::vector<Obstruction> out;
  out.reserve(link.materials.size());
  for (const std::string& name : link.materials) {
    const auto it = params.materials.find(name);
    if (it == params.materials.end()) {
      std::string known;
      for (const auto& [material, unused] : params.materials) {
        (void)unused;
        known += (known.empty() ? "" : ", ") + material;
      }
      throw DataError("", 0, 0, "material",
                      "unknown wall material '" + name +
                          "' (the UWB model knows: " + (known.empty() ? "none" : known) + ")");
    }
    out.push_back({it->second.bias_scale, it->second.attenuation_db});
  }
  if (link.nlos && out.empty()) out.push_back({1.0, 0.0});
  return out;
}

// Mean power with path-loss exponent n over the link, dBm.
double MeanPower(const UwbModelParams& p,
                 double n,
                 double distance_m,
                 const std::vector<Obstruction>& walls) {
  double rx = p.p0_dbm - 10.0 * n * std::log10(std::max(distance_m, kMinDistanceM));
  for (const Obstruction& wall : walls) rx -= wall.attenuation_db;
  return rx;
}

}  // namespace

double UwbChannelModel::MeanRxPowerDbm(const LinkGeometry& link) const {
  return MeanPower(params_, params_.path_loss_exponent, link.distance_m,
                   Obstructions(params_, link));
}

double UwbChannelModel::MeanLinkPowerDbm(const LinkGeometry& link) const {
  return MeanPower(params_, params_.link_path_loss_exponent, link.distance_m,
                   Obstructions(params_, link));
}

RangeErrorMemory::RangeErrorMemory(double time_constant_s) : time_constant_s_(time_constant_s) {
  CHECK(time_constant_s >= 0.0) << "RangeErrorMemory: negative time constant";
}

double RangeErrorMemory::Next(size_t index, int64_t t_ns, double w) {
  if (processes_.size() <= index) processes_.resize(index + 1);
  Process& p = processes_[index];
  if (!p.started || time_constant_s_ <= 0.0) {
    p = {t_ns, w, true};
    return w;
  }
  const double dt_s = std::max(0.0, static_cast<double>(t_ns - p.t_ns) * 1e-9);
  const double rho = std::exp(-dt_s / time_constant_s_);
  p = {t_ns, rho * p.z + std::sqrt(1.0 - rho * rho) * w, true};
  return p.z;
}

std::optional<UwbObservation> UwbChannelModel::Sample(const LinkGeometry& link,
                                                      std::mt19937_64& rng,
                                                      RangeErrorMemory* memory,
                                                      int64_t t_ns) const {
  CHECK(std::isfinite(link.distance_m) && link.distance_m >= 0.0)
      << "UwbChannelModel::Sample: bad link distance " << link.distance_m;
  const UwbModelParams& p = params_;
  const std::vector<Obstruction> walls = Obstructions(p, link);
  const double k = static_cast<double>(walls.size());
  std::normal_distribution<double> normal(0.0, 1.0);

  // Range: LoS Gaussian plus a positive log-normal excess per wall and a spread. The
  // memory's processes: 0 the LoS error, 1 the spread, 2 + i wall i's excess.
  const auto draw = [&](size_t index) {
    const double w = normal(rng);
    return memory ? memory->Next(index, t_ns, w) : w;
  };
  double error_m = p.los_bias_m + p.los_sigma_m * draw(0);
  for (size_t i = 0; i < walls.size(); ++i) {
    error_m += p.nlos_bias_per_wall_m * walls[i].bias_scale *
               std::exp(p.nlos_bias_log_sigma * draw(2 + i));
  }
  if (!walls.empty()) error_m += p.nlos_sigma_per_wall_m * std::sqrt(k) * draw(1);

  // Powers.
  const double power_noise_db = p.power_sigma_db * normal(rng);
  const double rx_dbm = MeanPower(p, p.path_loss_exponent, link.distance_m, walls) + power_noise_db;
  const double link_dbm =
      MeanPower(p, p.link_path_loss_exponent, link.distance_m, walls) + power_noise_db;
  const double pd_mean = walls.empty() ? p.los_rx_minus_fp_db
                                       : p.los_rx_minus_fp_db + k * p.nlos_rx_minus_fp_per_wall_db;
  const double pd_sigma = walls.empty() ? p.los_rx_minus_fp_sigma_db : p.nlos_rx_minus_fp_sigma_db;
  const double pd_db = std::max(0.0, pd_mean + pd_sigma * normal(rng));

  // Register values C and N consistent with rx through the user manual's formula.
  const double n_lo =
      std::round(std::max(kMinPreamble, p.preamble_count_mean - 3.0 * p.preamble_count_sigma));
  const double n_hi =
      std::round(std::min(kMaxPreamble, p.preamble_count_mean + 3.0 * p.preamble_count_sigma));
  const double preamble = std::clamp(
      std::round(p.preamble_count_mean + p.preamble_count_sigma * normal(rng)), n_lo, n_hi);

  if (link_dbm < p.sensitivity_dbm || !(link.distance_m + error_m > 0.0)) return std::nullopt;

  UwbObservation obs;
  obs.range_m = link.distance_m + error_m;
  obs.preamble_count = preamble;
  obs.cir_power = std::pow(10.0, (rx_dbm + RxPowerConstantA(p.prf_mhz)) / 10.0) * preamble *
                  preamble / 131072.0;
  obs.rx_power_dbm = rx_dbm;
  obs.fp_power_dbm = rx_dbm - pd_db;
  return obs;
}

}  // namespace rovar::sim
