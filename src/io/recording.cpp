// Small members of the recording types (include/rovar/recording.hpp) and the DW1000
// received-power formula.

#include "rovar/recording.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "rovar/error.hpp"

namespace rovar {

bool RecordingMeta::operator==(const RecordingMeta& other) const {
  auto zones_equal = [](const LightingZone& a, const LightingZone& b) {
    return a.name == b.name && a.min_xy == b.min_xy && a.max_xy == b.max_xy &&
           a.lighting == b.lighting;
  };
  return format_version == other.format_version && source == other.source &&
         environment == other.environment && environment_set == other.environment_set &&
         conditions == other.conditions && motion == other.motion && seed == other.seed &&
         uwb_rate_hz == other.uwb_rate_hz && vo_rate_hz == other.vo_rate_hz &&
         gt_rate_hz == other.gt_rate_hz && prf_mhz == other.prf_mhz &&
         tag_height_m == other.tag_height_m && tag_height_sigma_m == other.tag_height_sigma_m &&
         p_b_tag == other.p_b_tag && nlos_anchors == other.nlos_anchors && agents == other.agents &&
         std::equal(lighting_zones.begin(), lighting_zones.end(), other.lighting_zones.begin(),
                    other.lighting_zones.end(), zones_equal);
}

std::vector<std::string> Recording::Agents() const {
  std::vector<std::string> out;
  for (const std::string& agent : meta.agents) {
    if (std::find(out.begin(), out.end(), agent) == out.end()) out.push_back(agent);
  }
  std::set<std::string> others;
  auto add = [&](const std::string& agent) {
    if (std::find(out.begin(), out.end(), agent) == out.end()) others.insert(agent);
  };
  for (const auto& r : uwb) add(r.agent);
  for (const auto& s : vo) add(s.agent);
  for (const auto& s : imu) add(s.agent);
  for (const auto& r : inter_agent) add(r.agent), add(r.peer);
  for (const auto& s : gt) add(s.agent);
  for (const auto& r : uwb_truth) add(r.agent);
  out.insert(out.end(), others.begin(), others.end());
  return out;
}

const Anchor* Recording::FindAnchor(const std::string& id) const {
  for (const Anchor& anchor : anchors) {
    if (anchor.id == id) return &anchor;
  }
  return nullptr;
}

int ReadReport::TotalSkipped() const {
  int total = 0;
  for (const auto& [file, count] : rows_skipped) total += count;
  return total;
}

double RxPowerConstantA(double prf_mhz) {
  if (prf_mhz == 64.0) return 121.74;
  if (prf_mhz == 16.0) return 113.77;
  throw DataError("unsupported PRF " + std::to_string(prf_mhz) + " MHz (expected 16 or 64)");
}

double RxPowerDbm(double cir_power, double preamble_count, double prf_mhz) {
  if (!(cir_power > 0.0) || !(preamble_count > 0.0) || !std::isfinite(cir_power) ||
      !std::isfinite(preamble_count)) {
    throw DataError("rx power needs positive, finite CIR power C and preamble count N (got C=" +
                    std::to_string(cir_power) + ", N=" + std::to_string(preamble_count) + ")");
  }
  // 10 log10(C 2^17 / N^2), in the log domain so that no finite input overflows.
  return 10.0 *
             (std::log10(cir_power) + 17.0 * std::log10(2.0) - 2.0 * std::log10(preamble_count)) -
         RxPowerConstantA(prf_mhz);
}

}  // namespace rovar
