// The odometry's noise scale estimated from the recording (vo_motion noise: estimated):
// on a simulated walk (its VO errors white per frame, as the noise model assumes),
// configured 10x too loose or 10x too tight, the batch finds a scale that brings the
// noise back near what the shipped model states, the window part of the way, and both
// track better than with the misstated noise kept fixed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rovar/eval/metrics.hpp"
#include "rovar/graph/graph_inputs.hpp"
#include "rovar/graph/smoother.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::graph {
namespace {

struct Outcome {
  double median_m = 0.0;
  double scale = 1.0;  // the estimated noise_scale (1 where none)
};

// The default factors with vo_motion's sigmas those of config/tracker.yaml times
// `factor`, its noise as given; batch or window.
Outcome Track(const Recording& rec, const std::string& noise, double factor, bool window) {
  FactorConfig config = FactorConfig::Default();
  config.Set("vo_motion", "noise", noise);
  const std::pair<const char*, double> sigmas[] = {{"sigma_xy_min_m", 0.003},
                                                   {"sigma_xy_per_m", 0.015},
                                                   {"sigma_yaw_min_rad", 0.001},
                                                   {"sigma_yaw_per_rad", 0.01},
                                                   {"sigma_yaw_per_m", 0.003}};
  for (const auto& [key, value] : sigmas) {
    config.Set("vo_motion", key, std::to_string(value * factor));
  }
  const auto mounts = TagMounts(rec.meta, rec.Agents());
  std::vector<NodeEstimate> estimates;
  SmootherStats stats;
  if (window) {
    WindowSmoother smoother(SmootherOptions{}, config, mounts);
    for (const NodeInput& input : BuildNodeInputs(rec)) {
      if (const auto e = smoother.Update(input)) estimates.push_back(*e);
    }
    stats = smoother.stats();
  } else {
    BatchSmoother smoother(SmootherOptions{}, config, mounts);
    for (const NodeInput& input : BuildNodeInputs(rec)) smoother.Update(input);
    estimates = smoother.Estimate();
    stats = smoother.stats();
  }
  const std::vector<GtSample> gt = eval::GtOfAgent(rec, rec.Agents().front());
  std::vector<double> errors;
  for (const NodeEstimate& e : estimates) {
    Eigen::Vector2d p;
    std::optional<double> z;
    if (eval::InterpolateGt(gt, e.t_ns, 0.1, &p, &z))
      errors.push_back(std::hypot(e.x - p.x(), e.y - p.y()));
  }
  EXPECT_GT(errors.size(), 100u);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  Outcome out{errors[errors.size() / 2]};
  const auto it = stats.tuned.find("vo_motion noise_scale");
  if (it != stats.tuned.end()) out.scale = it->second;
  return out;
}

TEST(OdometryNoise, AMisstatedOdometryNoiseIsFoundFromTheRecording) {
  const sim::Environment env =
      sim::LoadEnvironment(testing::SourcePath("config/environments/office-1.yaml"));
  sim::SimOptions options;
  options.conditions = "practical";
  options.seed = 3;
  const Recording rec = sim::Simulate(
      env, sim::LoadUwbModelParams(testing::SourcePath("config/sim/uwb_model.yaml")),
      sim::LoadVoModelParams(testing::SourcePath("config/sim/vo_model.yaml")), options);
  for (const bool window : {false, true}) {
    const char* kind = window ? "window" : "batch";
    const Outcome shipped = Track(rec, "fixed", 1.0, window);
    for (const double factor : {10.0, 0.1}) {
      const Outcome fixed = Track(rec, "fixed", factor, window);
      const Outcome estimated = Track(rec, "estimated", factor, window);
      std::printf(
          "%s, VO noise stated %gx: median fixed %.3f m, estimated %.3f (scale %.3f: %.2fx the "
          "shipped model); the shipped model fixed %.3f\n",
          kind, factor, fixed.median_m, estimated.median_m, estimated.scale,
          factor * estimated.scale, shipped.median_m);
      EXPECT_EQ(fixed.scale, 1.0);
      // The batch back within 3x of the shipped model (from 10x off); the window, whose
      // estimate follows its sums over the walk's 40 s, over a third of the way back (in
      // log units); both better than the misstated noise kept fixed.
      const double off = std::abs(std::log(factor * estimated.scale));
      EXPECT_LT(off, window ? 0.65 * std::log(10.0) : std::log(3.0)) << kind << " " << factor;
      EXPECT_LT(estimated.median_m, 0.9 * fixed.median_m) << kind << " " << factor;
    }
  }
}

}  // namespace
}  // namespace rovar::graph
