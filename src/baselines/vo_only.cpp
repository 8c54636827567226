#include "rovar/baselines/vo_only.hpp"

#include <cmath>
#include <utility>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"

namespace rovar::baselines {

bool VoOnlyOptions::IsValid(std::string* error) const {
  if (!(align_s > 0.0) || !(align_min_path_m >= 0.0)) {
    if (error) *error = "VoOnlyOptions: align_s must be > 0 and align_min_path_m >= 0";
    return false;
  }
  return features.IsValid(error);
}

Trajectories VoOnly(const Recording& recording, const VoOnlyOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  if (recording.vo.empty()) throw DataError("vo: the recording has no vo.csv stream");
  if (recording.gt.empty()) {
    throw DataError("vo: the start alignment needs gt.csv, which the recording lacks");
  }
  const double z = recording.meta.tag_height_m.value_or(0.0);
  Trajectories out;
  for (const std::string& agent : recording.Agents()) {
    const std::vector<VoSample> vo = vo::VoOfAgent(recording.vo, agent);
    if (vo.size() < 2) continue;
    const std::vector<GtSample> gt = eval::GtOfAgent(recording, agent);
    if (gt.size() < 2) {
      throw DataError("vo: agent " + agent + " has VO but no GT for the start alignment");
    }

    // Chain body-frame motion in the odometry frame (origin = the first VO pose).
    std::vector<int64_t> times;
    times.reserve(vo.size());
    for (const VoSample& s : vo) times.push_back(s.t_ns);
    const std::vector<vo::VoFeatures> deltas = vo::ComputeVoFeatures(
        vo, times, vo::AtStreamRate(options.features, recording.meta.vo_rate_hz, vo));
    Trajectory chained;
    chained.agent = agent;
    double x = 0.0, y = 0.0, yaw = 0.0;
    chained.points.push_back(MakePlanarPoint(vo[0].t_ns, x, y, z, yaw));
    for (size_t i = 1; i < vo.size(); ++i) {
      const vo::VoFeatures& d = deltas[i - 1];
      const double c = std::cos(yaw), s = std::sin(yaw);
      x += c * d.dx - s * d.dy;
      y += s * d.dx + c * d.dy;
      yaw = vo::WrapAngle(yaw + d.dyaw);
      chained.points.push_back(MakePlanarPoint(vo[i].t_ns, x, y, z, yaw));
    }

    // SE(2) fit over the start: the first align_s of GT, longer until far enough.
    Trajectory start;
    start.agent = agent;
    double path_m = 0.0;
    Eigen::Vector2d last_gt = Eigen::Vector2d::Zero();
    for (const TrajectoryPoint& point : chained.points) {
      Eigen::Vector2d p_gt;
      std::optional<double> z_gt;
      if (!eval::InterpolateGt(gt, point.t_ns, 0.1, &p_gt, &z_gt)) continue;
      if (!start.points.empty()) {
        path_m += (p_gt - last_gt).norm();
        const double elapsed_s = NsToSeconds(point.t_ns - start.points.front().t_ns);
        if (elapsed_s > options.align_s && path_m >= options.align_min_path_m) break;
      }
      last_gt = p_gt;
      start.points.push_back(point);
    }
    if (start.points.size() < 2) {
      throw DataError("vo: agent " + agent + ": VO and GT do not overlap at the start");
    }
    eval::AteOptions align;
    align.alignment = eval::Alignment::kSe2;
    // An agent that never moved during the window gives no heading: translation only.
    if (path_m < 0.05) start.points.resize(1);
    Trajectory aligned = eval::ApplyAlignment(chained, eval::EstimateAlignment(start, gt, align));
    for (TrajectoryPoint& point : aligned.points) point.p_w_b.z() = z;
    out[agent] = std::move(aligned);
  }
  return out;
}

}  // namespace rovar::baselines
