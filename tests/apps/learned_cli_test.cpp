// rovar train, the learned trackers and attention through the command line.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "testing/run_rovar.hpp"
#include "testing/temp_dir.hpp"

namespace rovar {
namespace {

using Result = testing::RovarResult;
using testing::RunRovar;

bool TorchBuiltIn() {
  return RunRovar("version").output.find("libtorch: not built in") == std::string::npos;
}

TEST(LearnedCli, BadTrainFlagsAreOneClearLine) {
  testing::TempDir tmp;
  Result r = RunRovar("train --model nope --out " + tmp.File("m.pt"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("rovar or bb"), std::string::npos) << r.output;
  if (!TorchBuiltIn()) {
    r = RunRovar("train --quick --out " + tmp.File("m.pt"));
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("ROVAR_WITH_TORCH"), std::string::npos) << r.output;
    return;
  }
  r = RunRovar("train --quick --fraction 0 --out " + tmp.File("m.pt"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("--fraction"), std::string::npos) << r.output;
}

TEST(LearnedCli, TrainTrackAndAttention) {
  if (!TorchBuiltIn()) GTEST_SKIP() << "built without libtorch";
  testing::TempDir tmp;
  const std::string model = tmp.File("fusion.pt");
  Result r = RunRovar("train --quick --out " + model);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("epoch 5/5"), std::string::npos) << r.output;  // the progress bar
  EXPECT_TRUE(std::filesystem::exists(model));

  const std::string rec = tmp.File("rec");
  ASSERT_EQ(RunRovar("simulate --env config/environments/office-1.yaml --conditions practical "
                     "--seed 9 --out " +
                     rec)
                .status,
            0);
  r = RunRovar("track --method rovar --net " + model + " --data " + rec + " --out " +
               tmp.File("est"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("est/a0.tum")));
  EXPECT_NE(r.output.find("rovar online"), std::string::npos) << r.output;
  r = RunRovar("track --method rovar-net --net " + model + " --selector none --data " + rec +
               " --out " + tmp.File("est2"));
  EXPECT_EQ(r.status, 1) << "the model was trained with the selector: " << r.output;
  EXPECT_NE(r.output.find("--selector"), std::string::npos) << r.output;

  r = RunRovar("attention --net " + model + " --data " + rec + " --csv " + tmp.File("a.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("dim (VO weak)"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(tmp.File("a.csv")));
}

}  // namespace
}  // namespace rovar
