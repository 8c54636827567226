// The factor layer holds factors and their measurement structs only: a header in
// factors/ includes the factor layer, the public types and the vo features a
// measurement is made from, never the graph (its builders, gates and their state live
// in src/graph/builders/) or anything above it.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace rovar::factors {
namespace {

// The "..." include of a line ("" for none).
std::string QuotedInclude(const std::string& line) {
  size_t at = line.find_first_not_of(" \t");
  if (at == std::string::npos || line[at] != '#') return "";
  at = line.find_first_not_of(" \t", at + 1);
  if (at == std::string::npos || line.compare(at, 7, "include") != 0) return "";
  at = line.find_first_not_of(" \t", at + 7);
  if (at == std::string::npos || line[at] != '"') return "";
  const size_t end = line.find('"', at + 1);
  return end == std::string::npos ? "" : line.substr(at + 1, end - at - 1);
}

// factors/NAME, rovar/NAME.hpp (the public types), rovar/vo/...
bool Allowed(const std::string& path) {
  const auto under = [&](const std::string& folder) {
    return path.rfind(folder, 0) == 0 && path.size() > folder.size();
  };
  const std::string rest = path.substr(std::min(path.size(), path.find('/') + 1));
  if (under("factors/")) return rest.find('/') == std::string::npos;
  if (under("rovar/vo/")) return true;
  if (!under("rovar/") || rest.find('/') != std::string::npos) return false;
  return rest.size() > 4 && rest.compare(rest.size() - 4, 4, ".hpp") == 0 &&
         rest.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") == rest.size() - 4;
}

// The project includes of `text` that a factor header may not make.
std::vector<std::string> UpwardIncludes(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const std::string path = QuotedInclude(line);
    if (!path.empty() && !Allowed(path)) out.push_back(path);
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
  EXPECT_EQ(UpwardIncludes("#include \"factors/sub/x.hpp\"\n#include \"rovar/Types.hpp\"\n"),
            (std::vector<std::string>{"factors/sub/x.hpp", "rovar/Types.hpp"}));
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
