#pragma once
// The table that maps the factor names of config/tracker.yaml (factors: NAME: {...})
// to their builders. A research factor type is one header in factors/ (its functor and
// its FactorBuilder), its test, and one line here; the smoothers never change for it.

#include <memory>
#include <string>
#include <vector>

#include "factors/constant_velocity_factor.hpp"
#include "factors/factor_builder.hpp"
#include "factors/imu_builder.hpp"
#include "factors/inter_agent_range_factor.hpp"
#include "factors/learned_prior_factor.hpp"
#include "factors/uwb_range_factor.hpp"
#include "factors/vo_motion_factor.hpp"
#include "rovar/error.hpp"

namespace rovar::factors {

inline const std::vector<FactorType>& FactorTypes() {
  static const std::vector<FactorType> types = {
      {"uwb_range", "UWB range to an anchor: gated, weighted (a_rf), robust, optional bias",
       MakeBuilder<UwbRangeBuilder>},
      {"vo_motion", "VO body-frame motion between nodes, by keypoint count, never across a reset",
       MakeBuilder<VoMotionBuilder>},
      {"learned_prior", "the learned fusion's absolute (x, y) prior with its covariance",
       MakeBuilder<LearnedPriorBuilder>},
      {"inter_agent_range", "UWB range between two agents' tags",
       MakeBuilder<InterAgentRangeBuilder>},
      {"constant_velocity", "white-acceleration prior over three nodes where odometry is missing",
       MakeBuilder<ConstantVelocityBuilder>},
      {"imu", "IMU preintegration between nodes (tilt, velocity, bias states; bias walks)",
       MakeBuilder<ImuBuilder>},
  };
  return types;
}

// The builder of factor type `name` with its params (every param key must be used).
// Throws DataError for an unknown name (listing the known ones) or bad params.
inline std::unique_ptr<FactorBuilder> MakeFactorBuilder(const std::string& name,
                                                        const FactorParams& params) {
  std::string known;
  for (const FactorType& type : FactorTypes()) {
    if (name == type.name) {
      // Read from a copy: reading records the keys used, and the batch makes its agents'
      // builders from one config in parallel threads (a shared record raced: a crash).
      const FactorParams own = params;
      std::unique_ptr<FactorBuilder> builder = type.make(own);
      own.CheckAllUsed();
      return builder;
    }
    known += (known.empty() ? "" : ", ") + std::string(type.name);
  }
  throw DataError("unknown factor type '" + name + "' (known: " + known + ")");
}

}  // namespace rovar::factors
