#pragma once
// DW1000-like two-way-ranging channel model: range error, received and first-path power,
// and the CIR power C and preamble accumulation count N that give back the received
// power through P_rx = 10 log10(C 2^17 / N^2) - A. Its parameters are fitted to real
// DW1000 data (`rovar calibrate`, src/sim/calibration.cpp) and stored in
// config/sim/uwb_model.yaml.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "rovar/sim/wall_map.hpp"

namespace rovar::sim {

struct MaterialParams {
  double attenuation_db = 3.0;  // extra path loss per wall crossed
  double bias_scale = 1.0;      // multiplies the per-wall NLoS range bias
};

struct UwbModelParams {
  double prf_mhz = 64.0;
  // Range error in LoS: Gaussian, metres.
  double los_bias_m = 0.05;
  double los_sigma_m = 0.05;
  // NLoS: positive excess-delay bias per wall crossed, drawn log-normally, scaled by the
  // material; spread grows with the number of walls.
  double nlos_bias_per_wall_m = 0.3;
  double nlos_bias_log_sigma = 0.5;
  double nlos_sigma_per_wall_m = 0.15;
  // Received power: log-distance path loss, rx = p0 - 10 n log10(d / 1 m) - walls + noise.
  double p0_dbm = -60.0;
  double path_loss_exponent = 2.0;
  double power_sigma_db = 1.5;
  // Received minus first-path power, dB: LoS and per wall (NLoS), Gaussian.
  double los_rx_minus_fp_db = 2.0;
  double los_rx_minus_fp_sigma_db = 1.0;
  double nlos_rx_minus_fp_per_wall_db = 6.0;
  double nlos_rx_minus_fp_sigma_db = 3.0;
  // Preamble accumulation count N (RXPACC): Gaussian around the mean, clamped.
  double preamble_count_mean = 1000.0;
  double preamble_count_sigma = 20.0;
  // Link budget, which decides drop-outs: the physical path loss with exponent
  // link_path_loss_exponent (free space ~2) from the same p0, less the walls. The reported
  // rx power above uses the fitted path_loss_exponent instead, which is flatter on real
  // DW1000 data (n ~1.2: the chip's power estimate compresses strong signals), and would
  // make every wall cost far too much range if it also set the reach.
  double link_path_loss_exponent = 2.0;
  // Receiver sensitivity: no range when the link budget falls under it.
  double sensitivity_dbm = -103.0;
  std::map<std::string, MaterialParams> materials;

  bool IsValid(std::string* error) const;
  bool operator==(const UwbModelParams& other) const;
};

// Strict YAML load/save (unknown or missing key is an error naming file and key).
UwbModelParams LoadUwbModelParams(const std::string& path);
void SaveUwbModelParams(const UwbModelParams& params, const std::string& path);

struct UwbObservation {
  double range_m = 0.0;
  double cir_power = 0.0;
  double preamble_count = 0.0;
  double rx_power_dbm = 0.0;
  double fp_power_dbm = 0.0;
};

// The memory of one link's range error (a tag-anchor pair): the standard normal draws of
// its LoS error, of each wall's excess (by the wall's order along the link) and of the
// NLoS spread, each a first-order Gauss-Markov process of time constant tau, so that
// the errors of one link are correlated over time as real ranges are (multipath that
// changes as the tag moves: every real recording's range errors are, 0.2-0.9 at 0.5 s)
// while each range's distribution stays the channel model's. tau = 0: white, each range
// its own draws (the channel without memory, draw for draw).
class RangeErrorMemory {
 public:
  explicit RangeErrorMemory(double time_constant_s = 0.0);
  // The draw of process `index` at t_ns (times increase over the calls):
  // z = rho z_before + sqrt(1 - rho^2) w, rho = exp(-dt / tau), w ~ N(0, 1) from the
  // generator (one draw per call, as without memory).
  double Next(size_t index, int64_t t_ns, double w);

 private:
  double time_constant_s_;
  struct Process {
    int64_t t_ns = 0;
    double z = 0.0;
    bool started = false;
  };
  std::vector<Process> processes_;
};

class UwbChannelModel {
 public:
  explicit UwbChannelModel(UwbModelParams params);

  // Samples one range over the link; nullopt when the received power is under the
  // sensitivity (the exchange fails, no range). Throws DataError for a material that the
  // parameters do not know.
  // With `memory`, the range error's draws come from the link's memory at t_ns.
  std::optional<UwbObservation> Sample(const LinkGeometry& link,
                                       std::mt19937_64& rng,
                                       RangeErrorMemory* memory = nullptr,
                                       int64_t t_ns = 0) const;

  // Mean reported received power (no noise) over the link, dBm.
  double MeanRxPowerDbm(const LinkGeometry& link) const;
  // Mean link budget (no noise), dBm: the exchange fails when it is under sensitivity_dbm.
  double MeanLinkPowerDbm(const LinkGeometry& link) const;

  const UwbModelParams& params() const { return params_; }

 private:
  UwbModelParams params_;
};

}  // namespace rovar::sim
