#pragma once
// Visual odometry alone, the paper's VO baseline. The VO features' body-frame motion
// (vo::ComputeVoFeatures between consecutive VO samples) is chained from the start (never
// across a re-initialisation: while the VO is lost or re-initialises, the pose holds), and the
// chained trajectory is put into the world frame by an SE(2) fit to GT over the first stretch of
// the recording ("aligned at the start").

#include <string>

#include "rovar/recording.hpp"
#include "rovar/trajectory.hpp"
#include "rovar/vo/vo_features.hpp"

namespace rovar::baselines {

struct VoOnlyOptions {
  // The start alignment uses the first align_s seconds of GT, extended until the agent
  // has moved at least align_min_path_m (a standing start gives no heading).
  double align_s = 2.0;
  double align_min_path_m = 2.0;
  vo::VoFeatureOptions features;

  bool IsValid(std::string* error) const;
};

// One trajectory per agent with VO, at the VO rate, z = the tag height (0 if unknown).
// Throws DataError when vo.csv or gt.csv is missing, or VO and GT do not overlap.
Trajectories VoOnly(const Recording& recording, const VoOnlyOptions& options = {});

}  // namespace rovar::baselines
