// The table that maps the factor names of config/tracker.yaml (factors: NAME: {...})
// to their builders. A research factor type adds one line here; the smoothers never
// change for it.

#include <memory>
#include <string>
#include <vector>

#include "graph/builders/constant_velocity_builder.hpp"
#include "graph/builders/imu_builder.hpp"
#include "graph/builders/inter_agent_range_builder.hpp"
#include "graph/builders/learned_prior_builder.hpp"
#include "graph/builders/uwb_range_builder.hpp"
#include "graph/builders/vo_motion_builder.hpp"
#include "rovar/error.hpp"
#include "rovar/graph/factor_builder.hpp"

namespace rovar::graph {

const std::vector<FactorType>& FactorTypes() {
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

std::unique_ptr<FactorBuilder> MakeFactorBuilder(const std::string& name,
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

}  // namespace rovar::graph
