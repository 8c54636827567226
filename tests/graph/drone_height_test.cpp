// A drone's height as a state on a real flight: the odometry's height change between
// nodes (the vo_height factor) against the height left free.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rovar/eval/metrics.hpp"
#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/smoother.hpp"
#include "rovar/io/importers.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::graph {
namespace {

int Count(const std::map<std::string, int>& counts, const std::string& type) {
  const auto it = counts.find(type);
  return it == counts.end() ? 0 : it->second;
}

// NTU VIRAL eee_01: a drone 0.8-9 m high over three anchors at 0.8-1.4 m, its height a
// state. The lidar-inertial odometry's height change between nodes (vo_height) holds the
// height off the mirror image over the anchors' plane: the 3-D median with it and with
// the odometry's z left out.
TEST(DroneHeight, FollowsItsOdometryOnNtuViral) {
  const char* kRun = "ntdathp+slam-uwb-calibration";
  if (!testing::SharedDataAvailable(kRun) ||
      !testing::SharedDataAvailable("ntu-aris+ntuviral_gt/eee_01")) {
    GTEST_SKIP() << kRun << " absent";
  }
  io::ImportOptions options;
  options.run = "eee_01";
  const Recording rec = io::ImportNtuviral(testing::SharedDataPath(kRun), options);
  ASSERT_FALSE(rec.meta.tag_height_m.has_value());
  Recording flat = rec;
  for (VoSample& s : flat.vo) s.z.reset();
  const auto median_3d = [](const Recording& r) {
    BatchSmoother batch(SmootherOptions{}, FactorConfig::Default(), TagMounts(r.meta, r.Agents()));
    for (const NodeInput& input : BuildNodeInputs(r)) batch.Update(input);
    const std::vector<NodeEstimate> estimates = batch.Estimate();
    EXPECT_EQ(Count(batch.stats().factors, "vo_height") > 0, r.vo.front().z.has_value());
    const std::vector<GtSample> gt = eval::GtOfAgent(r, r.Agents().front());
    std::vector<double> errors;
    for (const NodeEstimate& e : estimates) {
      Eigen::Vector2d p;
      std::optional<double> z;
      if (!eval::InterpolateGt(gt, e.t_ns, 0.1, &p, &z) || !z) continue;
      errors.push_back(std::hypot(std::hypot(e.x - p.x(), e.y - p.y()), e.z - *z));
    }
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    return errors[errors.size() / 2];
  };
  const double with_z = median_3d(rec), without_z = median_3d(flat);
  std::printf("NTU VIRAL eee_01 batch 3-D median %.3f m with the odometry's height, %.3f without\n",
              with_z, without_z);
  EXPECT_LT(with_z, 0.4);
  EXPECT_LT(with_z, 0.25 * without_z);
}

}  // namespace
}  // namespace rovar::graph
