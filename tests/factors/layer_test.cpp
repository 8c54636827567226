// The factor layer holds factors and their measurement structs only: a header in
// factors/ includes the factor layer, the public types and the vo features a
// measurement is made from, never the graph (its builders, gates and their state live
// in src/graph/builders/) or anything above it.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace rovar::factors {
namespace {

// The project includes of `text` that a factor header may not make.
std::vector<std::string> UpwardIncludes(const std::string& text) {
  static const std::regex include(R"re(^\s*#\s*include\s*"([^"]+)")re");
  static const std::regex allowed(R"re(^(factors/[^/]+|rovar/[a-z_]+\.hpp|rovar/vo/.+)$)re");
  std::vector<std::string> out;
  std::istringstream lines(text);
  std::smatch m;
  for (std::string line; std::getline(lines, line);) {
    if (std::regex_search(line, m, include) && !std::regex_match(m[1].str(), allowed)) {
      out.push_back(m[1].str());
    }
  }
  return out;
}

TEST(FactorLayer, TheCheckCatchesAnIncludeOfTheGraph) {
  EXPECT_TRUE(UpwardIncludes("#include \"factors/pose2.hpp\"\n#include \"rovar/types.hpp\"\n"
                             "#include \"rovar/vo/vo_features.hpp\"\n#include <ceres/jet.h>\n")
                  .empty());
  EXPECT_EQ(UpwardIncludes("#include \"rovar/graph/node_input.hpp\"\n"),
            std::vector<std::string>{"rovar/graph/node_input.hpp"});
  EXPECT_EQ(UpwardIncludes("  #  include \"graph/graph_core.hpp\"\n"),
            std::vector<std::string>{"graph/graph_core.hpp"});
  EXPECT_EQ(UpwardIncludes("#include \"rovar/sim/imu_model.hpp\"\n"),
            std::vector<std::string>{"rovar/sim/imu_model.hpp"});
}

TEST(FactorLayer, NoFactorHeaderIncludesTheGraphOrAbove) {
  int headers = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(ROVAR_SOURCE_DIR) / "factors")) {
    if (entry.path().extension() != ".hpp") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_TRUE(UpwardIncludes(text.str()).empty())
        << entry.path() << " includes " << UpwardIncludes(text.str()).front();
    ++headers;
  }
  EXPECT_GE(headers, 10);
}

}  // namespace
}  // namespace rovar::factors
