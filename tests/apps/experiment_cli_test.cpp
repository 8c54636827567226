// rovar experiment: the quick paper suite end to end, and its errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "testing/run_rovar.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

using Result = testing::RovarResult;
using testing::RunRovar;

TEST(ExperimentCli, QuickPaperSuiteWritesTheReports) {
  testing::TempDir tmp;
  const std::string out = tmp.File("exp");
  const Result r =
      RunRovar("experiment --suite paper --quick --methods rf,vo,rovar-graph --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("[8/8]"), std::string::npos) << "progress per recording: " << r.output;
  EXPECT_NE(r.output.find("left"), std::string::npos) << r.output;
  const std::string md = testing::ReadFile(out + "/report.md");
  const std::string html = testing::ReadFile(out + "/report.html");
  for (const char* condition : {"trained/favorable/walk", "unseen/practical/run"}) {
    EXPECT_NE(md.find(condition), std::string::npos) << condition;
    EXPECT_NE(html.find(condition), std::string::npos) << condition;
  }
  EXPECT_NE(md.find("cdf_unseen_practical.svg"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos) << "the plots are inlined";
  EXPECT_EQ(html.find("src=\""), std::string::npos) << "self-contained: no linked files";
  EXPECT_TRUE(std::filesystem::exists(out + "/cdf_trained_practical.svg"));
  // table.csv: a header and 8 conditions x 3 trackers.
  const std::string csv = testing::ReadFile(out + "/table.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 8 * 3) << csv;
  EXPECT_TRUE(std::filesystem::exists(out + "/tracks"));
  // The other figures: trajectories (Fig. 11), multi-agent (Fig. 13); with libtorch the
  // attention (Fig. 8) and the setting ablations (Fig. 14; the trained variants and the
  // training-size curve are the full suite's).
  for (const char* figure :
       {"trajectory_0.svg", "trajectory_1.svg", "multi_2_distance.svg", "multi_3_angle.svg"}) {
    EXPECT_NE(md.find(figure), std::string::npos) << figure;
    EXPECT_TRUE(std::filesystem::exists(out + "/" + figure)) << figure;
  }
  EXPECT_NE(md.find("| rovar-graph |"), std::string::npos) << "the multi-agent table";
  if (md.find("need libtorch") == std::string::npos) {
    EXPECT_NE(md.find("attention.svg"), std::string::npos);
    EXPECT_NE(md.find("bright, NLoS >= 80% (RF weak)"), std::string::npos);
    EXPECT_NE(md.find("ablations.svg"), std::string::npos);
    EXPECT_NE(md.find("the full suite only"), std::string::npos);
  }

  // Table 3 and Fig. 12.
  EXPECT_NE(md.find("| vo (ORB stereo front end per frame, 900 features) |"), std::string::npos);
  EXPECT_NE(md.find("frontend.svg"), std::string::npos);
  // The real-data section, where the datasets are (CI has them).
  if (std::filesystem::exists(testing::SourcePath("../shared/data/cucudasluv+UWB-dataset"))) {
    EXPECT_NE(md.find("## Real data"), std::string::npos);
    EXPECT_NE(md.find("| cucudasluv | LOS/Trajectory_A/Case_1 | LS (dataset) |"), std::string::npos)
        << "the authors' baseline next to ours";
    EXPECT_NE(md.find("| isas | ISAS-Walk1 | device (dataset) |"), std::string::npos);
    EXPECT_NE(md.find("| librsf | - | rovar-graph |"), std::string::npos);
    EXPECT_NE(md.find("| west->east | rule@6dB |"), std::string::npos) << "the NLoS table";
  }

  // The same command gives the same numbers.
  const std::string again = tmp.File("again");
  ASSERT_EQ(RunRovar("experiment --quick --methods rf,vo,rovar-graph --out " + again).status, 0);
  EXPECT_EQ(testing::ReadFile(again + "/table.csv"), csv);
}

TEST(ExperimentCli, BadSuiteOrTrackerIsOneClearLine) {
  testing::TempDir tmp;
  Result r = RunRovar("experiment --suite nope --out " + tmp.File("x"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("paper"), std::string::npos) << r.output;
  r = RunRovar("experiment --quick --methods rf,nope --out " + tmp.File("x"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("nope"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace rovar
