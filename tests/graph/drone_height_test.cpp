// A drone's height as a state on real flights: the odometry's height change between
// nodes (the vo_height factor) against the height left free, and the floor under it.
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

// RCV sequence 6: a drone 0.1-1.9 m high, no odometry, over four anchors at 0.6-1.1 m
// (near one tilted plane). Online, its free height fell into the image under the
// anchors, below the floor (median z -0.5 m, 2-D median 0.180 m); held above the floor
// (nodes.height_floor_m 0) it is 0.132 m. Without a floor: height_floor_m far below.
TEST(DroneHeight, StaysAboveTheFloorOverNearPlanarAnchors) {
  const char* kRun = "cjhhalla+RCV_uwb_dataset/sequence6";
  if (!testing::SharedDataAvailable(kRun)) GTEST_SKIP() << kRun << " absent";
  const Recording rec = io::ImportRcv(testing::SharedDataPath(kRun));
  ASSERT_FALSE(rec.meta.tag_height_m.has_value());
  const std::vector<NodeInput> inputs = BuildNodeInputs(rec);
  const std::vector<GtSample> gt = eval::GtOfAgent(rec, rec.Agents().front());
  struct Run {
    double median_m = 0.0;
    double lowest_z_m = 1e9;
    int floor_factors = 0;
  };
  const auto online = [&](double floor_m) {
    SmootherOptions options;
    options.height_floor_m = floor_m;
    WindowSmoother window(options, FactorConfig::Default(), TagMounts(rec.meta, rec.Agents()));
    Run run;
    std::vector<double> errors;
    for (const NodeInput& input : inputs) {
      const std::optional<NodeEstimate> e = window.Update(input);
      Eigen::Vector2d p;
      std::optional<double> z;
      if (!e || !eval::InterpolateGt(gt, e->t_ns, 0.1, &p, &z)) continue;
      errors.push_back(std::hypot(e->x - p.x(), e->y - p.y()));
      run.lowest_z_m = std::min(run.lowest_z_m, e->z);
    }
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    run.median_m = errors[errors.size() / 2];
    run.floor_factors = Count(window.stats().factors, "height_floor");
    return run;
  };
  const Run floor = online(0.0), none = online(-1e3);
  std::printf("RCV 6 online: 2-D median %.3f m, lowest z %.2f m; without the floor %.3f, %.2f\n",
              floor.median_m, floor.lowest_z_m, none.median_m, none.lowest_z_m);
  EXPECT_GT(floor.lowest_z_m, -0.15);
  EXPECT_LT(none.lowest_z_m, -0.3);
  EXPECT_LT(floor.median_m, 0.85 * none.median_m);
  EXPECT_GT(floor.floor_factors, static_cast<int>(inputs.size()) / 2);
}

}  // namespace
}  // namespace rovar::graph
