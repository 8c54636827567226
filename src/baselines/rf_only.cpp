#include "rovar/baselines/rf_only.hpp"

#include <glog/logging.h>

#include <cmath>
#include <utility>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"

namespace rovar::baselines {
namespace {

constexpr double kMinHeadingSpeedMps = 0.2;
constexpr double kOracleGtMaxGapS = 0.1;

}  // namespace

bool RfOnlyOptions::IsValid(std::string* error) const {
  if (!multilateration.IsValid(error) || !epochs.IsValid(error)) return false;
  const char* why = nullptr;
  if (oracle_k < 0) {
    why = "oracle_k must be >= 0";
  } else if (!std::isfinite(range_bias_m)) {
    why = "range_bias_m must be finite";
  } else {
    for (const auto& [anchor, bias] : anchor_range_bias_m) {
      if (!std::isfinite(bias)) {
        if (error) *error = "RfOnlyOptions: anchor_range_bias_m[" + anchor + "] must be finite";
        return false;
      }
    }
    return true;
  }
  if (error) *error = std::string("RfOnlyOptions: ") + why;
  return false;
}

Trajectories RfOnly(const Recording& recording,
                    const RfOnlyOptions& options,
                    RfOnlyReport* report) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  if (recording.uwb.empty()) throw DataError("rf: the recording has no uwb.csv ranges");
  if (options.oracle_k > 0 && recording.gt.empty()) {
    throw DataError("rf: the oracle anchor selection needs gt.csv, which the recording lacks");
  }
  rf::MultilaterationOptions multilateration = options.multilateration;
  if (!multilateration.tag_height_m) multilateration.tag_height_m = recording.meta.tag_height_m;

  RfOnlyReport local;
  RfOnlyReport& out_report = report ? *report : local;
  out_report = RfOnlyReport{};
  Trajectories out;
  for (const std::string& agent : recording.Agents()) {
    const std::vector<rf::RangeEpoch> epochs = rf::GroupEpochs(recording, agent, options.epochs);
    if (epochs.empty()) continue;
    const std::vector<GtSample> gt =
        options.oracle_k > 0 ? eval::GtOfAgent(recording, agent) : std::vector<GtSample>{};
    Trajectory& trajectory = out[agent];
    trajectory.agent = agent;
    rf::MotionPropagator propagator(options.epochs);
    double yaw = 0.0;
    for (const rf::RangeEpoch& epoch : epochs) {
      std::vector<rf::AnchorReading> readings =
          rf::BuildAnchorReadings(recording, epoch, propagator.Offsets(epoch));
      for (rf::AnchorReading& reading : readings) {
        reading.range.range_m -= options.range_bias_m;
        const auto bias = options.anchor_range_bias_m.find(reading.range.anchor);
        if (bias != options.anchor_range_bias_m.end()) reading.range.range_m -= bias->second;
      }
      if (options.select && options.oracle_k == 0) {
        rf::AnnotateReadings(&readings, multilateration, options.wall_map);
      }
      rf::AnchorSelectionFn select = options.select;
      if (options.oracle_k > 0) {
        Eigen::Vector2d p_gt;
        std::optional<double> z_gt;
        if (eval::InterpolateGt(gt, epoch.t_ns, kOracleGtMaxGapS, &p_gt, &z_gt)) {
          select = rf::SelectBestKByGt(p_gt, options.oracle_k, multilateration);
        } else {
          select = nullptr;
          ++out_report.oracle_without_gt;
        }
      }
      const rf::RfFeatures features =
          rf::ComputeRfFeatures(epoch.t_ns, agent, readings, select, multilateration);
      ++out_report.epochs;
      out_report.ranges_superseded += static_cast<int>(epoch.superseded.size());
      if (!features.ok()) {
        ++out_report.failed[rf::ToString(features.status)];
        continue;
      }
      if (!trajectory.points.empty() && epoch.t_ns <= trajectory.points.back().t_ns) {
        ++out_report.failed["duplicate_time"];
        continue;
      }
      const Eigen::Vector3d p(features.x_u, features.y_u, features.z_u);
      propagator.AddFix(epoch.t_ns, p);
      if (options.yaw_from_motion) {
        const std::optional<Eigen::Vector3d> v = propagator.Velocity(epoch.t_ns);
        if (v && v->head<2>().norm() >= kMinHeadingSpeedMps) yaw = std::atan2(v->y(), v->x());
      }
      TrajectoryPoint point = MakePlanarPoint(epoch.t_ns, p.x(), p.y(), p.z(), yaw);
      point.cov_xy = features.cov_xy;
      trajectory.points.push_back(std::move(point));
      ++out_report.fixes;
    }
  }
  LOG(INFO) << "rf: " << out_report.fixes << " fixes from " << out_report.epochs << " epochs, "
            << out.size() << " agents, " << out_report.ranges_superseded
            << " ranges superseded by a later one to the same anchor";
  return out;
}

}  // namespace rovar::baselines
