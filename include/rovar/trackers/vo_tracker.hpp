#pragma once
// `vo`: the VO baseline (rovar::baselines::VoOnly) as a registered tracker.

#include <string>

#include "rovar/baselines/vo_only.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar {

class VoTracker : public Tracker {
 public:
  explicit VoTracker(baselines::VoOnlyOptions options = {});
  std::string Name() const override { return "vo"; }
  Trajectories Track(const Recording& recording) override;

 private:
  baselines::VoOnlyOptions options_;
};

}  // namespace rovar
