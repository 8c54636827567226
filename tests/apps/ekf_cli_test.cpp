// End-to-end tests of the ekf tracker and `rovar tune-ekf` through the rovar tool.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "testing/run_rovar.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

using testing::RunRovar;

TEST(EkfCli, TrackTheSampleAndCompare) {
  testing::TempDir tmp;
  const std::string sample = testing::SourcePath("data/sample/home-practical-walk");
  testing::RovarResult r = RunRovar("track --list");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ekf"), std::string::npos) << r.output;

  r = RunRovar("track --method ekf --data " + sample + " --out " + tmp.File("ekf"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("ekf/a0.tum")));
  EXPECT_TRUE(std::filesystem::exists(tmp.File("ekf/a1.tum")));
  // The shipped (tuned) settings were used.
  EXPECT_NE(r.output.find("config/trackers/ekf.yaml"), std::string::npos) << r.output;

  r = RunRovar("eval --gt " + sample + " --est " + tmp.File("ekf"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("median"), std::string::npos) << r.output;

  // With the anchor selector (the rf tracker's code path) and in fix mode.
  r = RunRovar("compare --methods rf,ekf --selector data/models/anchor_selector.yml --data " +
               sample);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ekf"), std::string::npos) << r.output;

  // Bad settings are one clear line.
  testing::WriteFile(tmp.File("bad.yaml"), "update: both\n");
  r = RunRovar("track --method ekf --ekf-config " + tmp.File("bad.yaml") + " --data " + sample +
               " --out " + tmp.File("bad"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("update"), std::string::npos) << r.output;
  r = RunRovar("track --method ekf --ekf-config " + tmp.File("missing.yaml") + " --data " + sample +
               " --out " + tmp.File("bad"));
  EXPECT_EQ(r.status, 1) << r.output;
}

TEST(EkfCli, TuneEkfQuickWritesLoadableSettings) {
  testing::TempDir tmp;
  testing::RovarResult r = RunRovar("tune-ekf --quick --out " + tmp.File("ekf.yaml"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("objective"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("range_sigma_m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("round 1/1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("kept the"), std::string::npos) << r.output;
  ASSERT_TRUE(std::filesystem::exists(tmp.File("ekf.yaml")));
  // The written settings drive the tracker.
  r = RunRovar("track --method ekf --ekf-config " + tmp.File("ekf.yaml") + " --data " +
               testing::SourcePath("data/sample/home-practical-walk") + " --out " +
               tmp.File("est"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("est/a0.tum")));
}

}  // namespace
}  // namespace rovar
