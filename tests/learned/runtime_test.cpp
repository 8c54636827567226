#include "rovar/learned/runtime.hpp"

#include <gtest/gtest.h>

namespace rovar::learned {
namespace {

TEST(LearnedRuntime, ReportsWhetherTorchIsBuiltIn) {
  const RuntimeInfo info = Runtime();
  EXPECT_EQ(info.available, ROVAR_WITH_TORCH == 1);
  EXPECT_EQ(info.torch_version.empty(), !info.available);
}

TEST(LearnedRuntime, ConfigureSeedsOrExplains) {
  RuntimeOptions options;
  options.seed = 7;
  options.threads = 1;
  std::string error;
  const bool ok = Configure(options, &error);
  EXPECT_EQ(ok, ROVAR_WITH_TORCH == 1) << error;
  if (ok) {
    EXPECT_EQ(Runtime().threads, 1);
  } else {
    EXPECT_NE(error.find("ROVAR_WITH_TORCH"), std::string::npos) << error;
  }
}

TEST(LearnedRuntime, RejectsNegativeThreads) {
  RuntimeOptions options;
  options.threads = -1;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_FALSE(Configure(options, &error));
  EXPECT_NE(error.find("threads"), std::string::npos);
}

}  // namespace
}  // namespace rovar::learned
