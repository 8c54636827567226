// The rovar-graph configuration (config/tracker.yaml, graph::LoadGraphConfig): strict
// errors that name the file and the key, and smoothers built from one config in
// parallel threads. The committed file against the defaults, on a recording:
// smoother_test.cpp.
#include "rovar/graph/graph_config.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <thread>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/graph/smoother.hpp"
#include "testing/expect_yaml_error.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::graph {
namespace {

void ExpectConfigError(const std::string& yaml, const std::string& field, const std::string& text) {
  testing::ExpectYamlError(
      yaml, [](const std::string& path) { LoadGraphConfig(path); }, field, text);
}

TEST(GraphConfig, StrictErrorsNameTheKey) {
  const std::string base =
      "mode: batch\nwindow: {lag_s: 2, max_nodes: 31, init_yaw_sigma_rad: 0.1, init_max_s: 30, "
      "init_max_iterations: 10, "
      "max_iterations: 10, function_tolerance: 1e-5, carry_trust_region: true, "
      "max_solve_time_s: 0, newest_covariance: true, covariance_scale: 5.5, "
      "max_output_sigma_m: 5}\nbatch: {max_iterations: 50, covariances: false, threads: 1, "
      "function_tolerance: 1e-8, carry_trust_region: true, max_retunes: 10}\n"
      "nodes: {fill_rate_hz: 5, horizon_s: 30, vo_gap_s: 0.5, vo_gap_intervals: 5, "
      "first_position_sigma_m: 5, first_yaw_sigma_rad: 3, "
      "no_vo_sigma_mps: 1.5, height_walk_sigma_m: 0.5, height_floor_m: 0}\n";
  testing::TempDir dir;
  testing::WriteFile(dir.File("ok.yaml"),
                     base + "factors: {uwb_range: {sigma_m: 0.2}, vo_motion: {}}\n");
  EXPECT_EQ(LoadGraphConfig(dir.File("ok.yaml")).factors.factors.size(), 2u);
  ExpectConfigError(base + "factors: {uwb_range: {sigma: 0.2}}\n", "factors.uwb_range.sigma",
                    "unknown key");
  ExpectConfigError(base + "factors: {uwb_range: {sigma_m: -1}}\n", "factors.uwb_range.sigma_m",
                    "> 0");
  ExpectConfigError(base + "factors: {uwb_range: {loss: tukey}}\n", "factors.uwb_range.loss",
                    "huber");
  ExpectConfigError(base + "factors: {uwb_range: {noise_model: laplace}}\n",
                    "factors.uwb_range.noise_model",
                    "fixed | auto | gaussian | student_t | max_mixture");
  ExpectConfigError(base + "factors: {uwb_range: {components: 2.5}}\n",
                    "factors.uwb_range.components", "an integer in [1, 8]");
  ExpectConfigError(base + "factors: {wheel_odometry: {}}\n", "factors.wheel_odometry",
                    "unknown factor type");
  ExpectConfigError(base + "factors: {}\nspeed: 3\n", "speed", "unknown key");
  ExpectConfigError(base, "factors", "missing key");
  std::string bad_gap = base;
  bad_gap.replace(bad_gap.find("vo_gap_intervals: 5"), 19, "vo_gap_intervals: 0");
  ExpectConfigError(bad_gap + "factors: {}\n", "", "vo_gap_s and vo_gap_intervals");
  std::string bad_lag = base;
  bad_lag.replace(bad_lag.find("lag_s: 2"), 8, "lag_s: x");
  ExpectConfigError(bad_lag + "factors: {}\n", "lag_s", "expected a number");
  std::string bad_tolerance = base;
  bad_tolerance.replace(bad_tolerance.find("function_tolerance: 1e-8"), 24,
                        "function_tolerance: 0");
  ExpectConfigError(bad_tolerance + "factors: {}\n", "", "batch_function_tolerance");
  std::string bad_window_tolerance = base;
  bad_window_tolerance.replace(bad_window_tolerance.find("function_tolerance: 1e-5"), 24,
                               "function_tolerance: 1");
  ExpectConfigError(bad_window_tolerance + "factors: {}\n", "", "function_tolerance must be");
  std::string bad_carry = base;
  bad_carry.replace(bad_carry.find("carry_trust_region: true"), 24, "carry_trust_region: 1e4");
  ExpectConfigError(bad_carry + "factors: {}\n", "carry_trust_region", "expected true or false");
}

// The batch builds its agents' smoothers from one config in parallel threads: building
// reads the params (and records the keys read) without writing the shared config (a
// shared record once raced: a crash on a 3-agent recording; ASan sees the race).
TEST(GraphConfig, SmoothersBuildFromOneConfigInParallelThreads) {
  const FactorConfig config = FactorConfig::Default();
  const std::map<std::string, factors::TagMount> mounts = {{"a0", factors::TagMount{}}};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 50; ++i) BatchSmoother batch(SmootherOptions{}, config, mounts);
    });
  }
  for (std::thread& t : threads) t.join();
  BatchSmoother after(SmootherOptions{}, config, mounts);  // the config is as it was
}

}  // namespace
}  // namespace rovar::graph
