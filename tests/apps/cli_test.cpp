// End-to-end tests of the rovar tool: the verbs chained as a user would, and the
// one-line errors it prints for bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "testing/run_rovar.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

using Result = testing::RovarResult;
using testing::RunRovar;

TEST(Cli, HelpListsTheVerbs) {
  const Result r = RunRovar("--help");
  EXPECT_EQ(r.status, 0);
  for (const char* verb : {"simulate", "inspect", "track", "eval", "compare", "calibrate"}) {
    EXPECT_NE(r.output.find(verb), std::string::npos) << verb;
  }
  EXPECT_EQ(RunRovar("frobnicate").status, 2);
}

TEST(Cli, SimulateInspectTrackEval) {
  testing::TempDir tmp;
  const std::string rec = tmp.File("rec");
  Result r = RunRovar(
      "simulate --env config/environments/home.yaml --conditions practical "
      "--agents 2 --seed 3 --out " +
      rec);
  ASSERT_EQ(r.status, 0) << r.output;

  r = RunRovar("inspect " + rec);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("a0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("a1"), std::string::npos) << r.output;

  r = RunRovar("track --method vo --data " + rec + " --out " + tmp.File("est"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("est/a0.tum")));
  // --recording is the same flag as --data (the factor-graph issue's spelling).
  r = RunRovar("track --method vo --recording " + rec + " --out " + tmp.File("est2"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("est2/a0.tum")));

  r = RunRovar("eval --gt " + rec + " --est " + tmp.File("est") + " --csv " + tmp.File("ate.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("median"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("ate.csv")));

  r = RunRovar("compare --data " + rec + " --out " + tmp.File("cmp"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("cmp/vo/a1.tum")));
  EXPECT_TRUE(std::filesystem::exists(tmp.File("cmp/pose_errors.csv")));

  // rf with the shipped anchor selector.
  r = RunRovar("track --method rf --selector data/models/anchor_selector.yml --data " + rec +
               " --out " + tmp.File("rf"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("rf/a1.tum")));
  EXPECT_EQ(r.output.find("not annotated"), std::string::npos) << r.output;

  // A selector with the map's wall counts, trained and used through the recording's map.
  r = RunRovar("train-selector --data " + rec + " --model logreg --map auto --out " +
               tmp.File("sel.yml"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("map"), std::string::npos) << r.output;
  r = RunRovar("track --method rf --selector " + tmp.File("sel.yml") + " --map auto --data " + rec +
               " --out " + tmp.File("rf_map"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("rf_map/a0.tum")));
  EXPECT_EQ(r.output.find("not annotated"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("not used"), std::string::npos) << r.output;
}

TEST(Cli, BadInputIsOneClearLine) {
  testing::TempDir tmp;
  Result r = RunRovar("inspect " + tmp.File("missing"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;

  r = RunRovar("simulate --env config/environments/home.yaml --agents 9 --out " + tmp.File("x"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("agents"), std::string::npos) << r.output;

  r = RunRovar("simulate --bogus 1");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("--bogus"), std::string::npos) << r.output;

  r = RunRovar("track --method nope --data " + tmp.path() + " --out " + tmp.File("o"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("vo"), std::string::npos) << r.output;
}

TEST(Cli, EmbeddedSampleIsReproducible) {
  // data/README.md gives this command; the sample must be exactly its output.
  testing::TempDir tmp;
  const Result r = RunRovar(
      "simulate --env config/environments/home.yaml --conditions practical --motion walk "
      "--agents 2 --laps 2 --seed 1 --out " +
      tmp.File("sample"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string sample = testing::SourcePath("data/sample/home-practical-walk");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(sample)) {
    const std::string name = entry.path().filename().string();
    ASSERT_TRUE(std::filesystem::exists(tmp.File("sample/" + name))) << name;
    EXPECT_EQ(testing::ReadFile(entry.path().string()),
              testing::ReadFile(tmp.File("sample/" + name)))
        << name << " differs from a fresh simulation: re-run the command in data/README.md";
    ++files;
  }
  EXPECT_GE(files, 5);
}

}  // namespace
}  // namespace rovar
