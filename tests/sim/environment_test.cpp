#include "rovar/sim/environment.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <set>
#include <string>

#include "rovar/error.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::sim {
namespace {

using rovar::testing::SourcePath;
using rovar::testing::TempDir;
using rovar::testing::WriteFile;

const char* const kEnvironments[] = {"office-1", "office-2", "home", "office-3"};

Environment LoadShipped(const std::string& name) {
  return LoadEnvironment(SourcePath("config/environments/" + name + ".yaml"));
}

// A small valid environment; the strictness tests break one thing at a time.
const std::string kValid = R"(name: tiny
set: trained
ceiling_m: 2.8
tag_height_m: 1.2
rooms:
  - {name: west, min: [0.0, 0.0], max: [5.0, 4.0], lighting: 0.9, texture: 0.6}
  - {name: east, min: [5.0, 0.0], max: [10.0, 4.0], lighting: 0.5, texture: 0.2}
walls:
  - {a: [5.0, 0.0], b: [5.0, 1.5], material: drywall}
  - {a: [5.0, 2.5], b: [5.0, 4.0], material: glass, thickness_m: 0.05, height_m: 2.5}
anchors:
  - {id: A0, position: [0.1, 0.1, 2.4]}
  - {id: A1, position: [9.9, 0.1, 2.4]}
  - {id: A2, position: [9.9, 3.9, 2.4]}
  - {id: A3, position: [0.1, 3.9, 2.4]}
  - {id: A4, position: [5.0, 3.9, 2.2]}
paths:
  - name: straight
    closed: false
    waypoints: [[1.0, 2.0], [9.0, 2.0]]
  - name: loop
    closed: true
    waypoints: [[1.0, 1.0], [4.0, 1.0], [4.0, 3.0]]
practical:
  dim_zones:
    - {name: dark, min: [0.0, 0.0], max: [2.0, 4.0], lighting: 0.1}
  nlos_moves:
    - {anchor: A1, position: [9.0, 3.0, 2.3]}
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not in the YAML";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

// Loads `yaml` from a temp file and returns the DataError's message ("" if none).
struct LoadFailure {
  std::string what;
  std::string field;
  int line = 0;
  std::string file;
};
LoadFailure LoadExpectingError(const std::string& yaml) {
  TempDir dir;
  const std::string file = dir.File("env.yaml");
  WriteFile(file, yaml);
  LoadFailure failure;
  try {
    LoadEnvironment(file);
    ADD_FAILURE() << "no error for:\n" << yaml;
  } catch (const DataError& e) {
    failure.what = e.what();
    failure.field = e.field();
    failure.line = e.line();
    failure.file = e.file();
    EXPECT_EQ(e.file(), file);
    EXPECT_NE(failure.what.find(file), std::string::npos) << failure.what;
  }
  return failure;
}

TEST(EnvironmentTest, LoadsTheValidExample) {
  TempDir dir;
  WriteFile(dir.File("env.yaml"), kValid);
  const Environment env = LoadEnvironment(dir.File("env.yaml"));
  EXPECT_EQ(env.name, "tiny");
  EXPECT_EQ(env.set, "trained");
  EXPECT_EQ(env.file, dir.File("env.yaml"));
  EXPECT_DOUBLE_EQ(env.resolution_m, 0.05);  // default
  ASSERT_EQ(env.rooms.size(), 2u);
  ASSERT_EQ(env.walls.size(), 2u);
  EXPECT_DOUBLE_EQ(env.walls[0].thickness_m, 0.12);  // default
  EXPECT_DOUBLE_EQ(env.walls[0].height_m, 2.8);      // default: the ceiling
  EXPECT_DOUBLE_EQ(env.walls[1].thickness_m, 0.05);
  EXPECT_DOUBLE_EQ(env.walls[1].height_m, 2.5);
  EXPECT_EQ(env.walls[1].material, "glass");
  ASSERT_EQ(env.anchors.size(), 5u);
  EXPECT_EQ(env.anchors[4].id, "A4");
  EXPECT_DOUBLE_EQ(env.anchors[4].p_w_anchor.z(), 2.2);
  ASSERT_EQ(env.paths.size(), 2u);
  EXPECT_FALSE(env.paths[0].closed);
  EXPECT_TRUE(env.paths[1].closed);
  EXPECT_EQ(env.paths[1].waypoints.size(), 3u);
  ASSERT_EQ(env.dim_zones.size(), 1u);
  ASSERT_EQ(env.nlos_moves.size(), 1u);

  EXPECT_DOUBLE_EQ(env.AreaM2(), 40.0);
  ASSERT_NE(env.RoomAt({7.0, 1.0}), nullptr);
  EXPECT_EQ(env.RoomAt({7.0, 1.0})->name, "east");
  EXPECT_EQ(env.RoomAt({11.0, 1.0}), nullptr);
  EXPECT_DOUBLE_EQ(env.LightingAt({1.0, 1.0}, "favorable"), 0.9);
  EXPECT_DOUBLE_EQ(env.LightingAt({1.0, 1.0}, "practical"), 0.1);  // dim zone
  EXPECT_DOUBLE_EQ(env.LightingAt({3.0, 1.0}, "practical"), 0.9);  // outside it
  EXPECT_DOUBLE_EQ(env.LightingAt({7.0, 1.0}, "practical"), 0.5);
  EXPECT_DOUBLE_EQ(env.TextureAt({7.0, 1.0}), 0.2);
  EXPECT_DOUBLE_EQ(env.TextureAt({10.5, 1.0}), 0.2);  // outside: the nearest room
  EXPECT_EQ(env.FindPath("loop"), &env.paths[1]);
  EXPECT_EQ(env.FindPath("nope"), nullptr);

  const std::vector<Anchor> favorable = env.AnchorsFor("favorable");
  const std::vector<Anchor> practical = env.AnchorsFor("practical");
  ASSERT_EQ(favorable.size(), 5u);
  ASSERT_EQ(practical.size(), 5u);
  EXPECT_TRUE(favorable[1].p_w_anchor.isApprox(Eigen::Vector3d(9.9, 0.1, 2.4)));
  EXPECT_TRUE(practical[1].p_w_anchor.isApprox(Eigen::Vector3d(9.0, 3.0, 2.3)));
  EXPECT_TRUE(practical[0].p_w_anchor.isApprox(favorable[0].p_w_anchor));
}

struct BadCase {
  const char* what;
  const char* from;
  const char* to;
  const char* field;    // expected DataError::field()
  const char* message;  // expected part of what()
};

class EnvironmentStrictTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(EnvironmentStrictTest, RejectsWithFileKeyAndLine) {
  const BadCase& c = GetParam();
  const LoadFailure failure = LoadExpectingError(Replace(kValid, c.from, c.to));
  EXPECT_EQ(failure.field, c.field) << failure.what;
  EXPECT_NE(failure.what.find(c.message), std::string::npos) << failure.what;
  EXPECT_GT(failure.line, 0) << failure.what;
}

INSTANTIATE_TEST_SUITE_P(
    BadFiles,
    EnvironmentStrictTest,
    ::testing::Values(
        BadCase{"unknown top key", "ceiling_m: 2.8", "ceiling_m: 2.8\nfloor: 1", "floor",
                "unknown key"},
        BadCase{"unknown nested key", "lighting: 0.9, texture: 0.6}",
                "lighting: 0.9, texture: 0.6, colour: red}", "rooms[0].colour", "unknown key"},
        BadCase{"missing key", "tag_height_m: 1.2\n", "", "tag_height_m", "missing"},
        BadCase{"missing nested key", "{id: A2, position: [9.9, 3.9, 2.4]}", "{id: A2}",
                "anchors[2].position", "missing"},
        BadCase{"ill-typed number", "lighting: 0.9", "lighting: bright", "rooms[0].lighting",
                "number"},
        BadCase{"ill-typed bool", "closed: false", "closed: maybe", "paths[0].closed",
                "true or false"},
        BadCase{"vector size", "position: [0.1, 0.1, 2.4]", "position: [0.1, 0.1]",
                "anchors[0].position", "3 numbers"},
        BadCase{"lighting range", "lighting: 0.9", "lighting: 1.5", "rooms[0].lighting", "[0, 1]"},
        BadCase{"texture range", "texture: 0.2", "texture: -0.1", "rooms[1].texture", "[0, 1]"},
        BadCase{"room box", "min: [5.0, 0.0], max: [10.0, 4.0]", "min: [5.0, 0.0], max: [5.0, 4.0]",
                "rooms[1].max", "max > min"},
        BadCase{"zero-length wall", "{a: [5.0, 0.0], b: [5.0, 1.5]",
                "{a: [5.0, 0.0], b: [5.0, 0.0]", "walls[0].b", "zero length"},
        BadCase{"unknown material", "material: drywall", "material: cardboard", "walls[0].material",
                "unknown material"},
        BadCase{"negative thickness", "thickness_m: 0.05", "thickness_m: -0.05",
                "walls[1].thickness_m", "positive"},
        BadCase{"too few anchors",
                "  - {id: A2, position: [9.9, 3.9, 2.4]}\n  - {id: A3, position: [0.1, 3.9, 2.4]}\n"
                "  - {id: A4, position: [5.0, 3.9, 2.2]}\n",
                "", "anchors", "3 to 64"},
        BadCase{"duplicate anchor", "{id: A4,", "{id: A3,", "anchors[4].id", "duplicate"},
        BadCase{"anchor above ceiling", "[5.0, 3.9, 2.2]", "[5.0, 3.9, 3.2]", "anchors[4].position",
                "ceiling"},
        BadCase{"one waypoint", "waypoints: [[1.0, 2.0], [9.0, 2.0]]", "waypoints: [[1.0, 2.0]]",
                "paths[0].waypoints", "at least 2"},
        BadCase{"waypoint outside", "[9.0, 2.0]]", "[12.0, 2.0]]", "paths[0].waypoints[1]",
                "outside every room"},
        BadCase{"repeated waypoint", "[[1.0, 2.0], [9.0, 2.0]]", "[[1.0, 2.0], [1.0, 2.0]]",
                "paths[0].waypoints[1]", "repeats"},
        BadCase{"duplicate path", "name: loop", "name: straight", "paths[1].name", "duplicate"},
        BadCase{"unknown set", "set: trained", "set: seen", "set", "trained or unseen"},
        BadCase{"unknown moved anchor", "anchor: A1,", "anchor: A9,",
                "practical.nlos_moves[0].anchor", "unknown anchor"},
        BadCase{"dim zone lighting", "lighting: 0.1}", "lighting: 2}",
                "practical.dim_zones[0].lighting", "[0, 1]"},
        BadCase{"tag above ceiling", "tag_height_m: 1.2", "tag_height_m: 3.0", "tag_height_m",
                "under ceiling"},
        BadCase{"resolution", "ceiling_m: 2.8", "ceiling_m: 2.8\nresolution_m: 2.0", "resolution_m",
                "voxel size"},
        BadCase{"not a list",
                "walls:\n  - {a: [5.0, 0.0], b: [5.0, 1.5], material: drywall}\n"
                "  - {a: [5.0, 2.5], b: [5.0, 4.0], material: glass, thickness_m: 0.05, "
                "height_m: 2.5}\n",
                "walls: 3\n", "walls", "list"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      std::string name;
      for (const char* c = info.param.what; *c != '\0'; ++c) {
        name += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
      }
      return name + "_" + std::to_string(info.index);
    });

// Any anchor count from 3 to 64, at any height up to the ceiling.
TEST(EnvironmentTest, TakesThreeToSixtyFourAnchors) {
  const std::string five =
      "  - {id: A0, position: [0.1, 0.1, 2.4]}\n  - {id: A1, position: [9.9, 0.1, 2.4]}\n"
      "  - {id: A2, position: [9.9, 3.9, 2.4]}\n  - {id: A3, position: [0.1, 3.9, 2.4]}\n"
      "  - {id: A4, position: [5.0, 3.9, 2.2]}\n";
  const auto with_anchors = [&](int n) {
    std::string lines;
    for (int k = 0; k < n; ++k) {
      lines += "  - {id: A" + std::to_string(k) + ", position: [" + std::to_string(0.1 + k % 8) +
               ", " + std::to_string(0.1 + 0.5 * (k / 8)) + ", " +
               std::to_string(0.3 + 0.3 * (k % 9)) + "]}\n";
    }
    return Replace(kValid, five, lines);
  };
  for (int n : {3, 64}) {
    TempDir dir;
    WriteFile(dir.File("env.yaml"), with_anchors(n));
    const Environment env = LoadEnvironment(dir.File("env.yaml"));
    EXPECT_EQ(env.anchors.size(), static_cast<size_t>(n));
    EXPECT_DOUBLE_EQ(env.anchors.back().p_w_anchor.z(), 0.3 + 0.3 * ((n - 1) % 9));
  }
  const LoadFailure failure = LoadExpectingError(with_anchors(65));
  EXPECT_EQ(failure.field, "anchors") << failure.what;
  EXPECT_NE(failure.what.find("3 to 64 anchors, got 65"), std::string::npos) << failure.what;
}

TEST(EnvironmentTest, YamlSyntaxErrorNamesLine) {
  const LoadFailure failure = LoadExpectingError(Replace(kValid, "rooms:", "rooms: [\n"));
  EXPECT_NE(failure.what.find("YAML syntax"), std::string::npos) << failure.what;
  EXPECT_GT(failure.line, 0);
}

TEST(EnvironmentTest, MissingFileIsADataError) {
  EXPECT_THROW(LoadEnvironment("/nonexistent/env.yaml"), DataError);
}

// The four shipped environments satisfy the design brief (issue 2).
TEST(EnvironmentTest, ShippedEnvironmentsMeetTheBrief) {
  std::set<std::string> names;
  std::set<double> areas;
  for (const char* name : kEnvironments) {
    SCOPED_TRACE(name);
    const Environment env = LoadShipped(name);
    names.insert(env.name);
    EXPECT_EQ(env.name, name);
    const bool trained = std::string(name) == "office-1" || std::string(name) == "office-2";
    EXPECT_EQ(env.set, trained ? "trained" : "unseen");
    EXPECT_GE(env.AreaM2(), 30.0);
    EXPECT_LE(env.AreaM2(), 450.0);
    areas.insert(env.AreaM2());
    EXPECT_GE(env.anchors.size(), 5u);
    EXPECT_LE(env.anchors.size(), 7u);
    for (const std::string conditions : {"favorable", "practical"}) {
      for (const Anchor& a : env.AnchorsFor(conditions)) {
        EXPECT_GE(a.p_w_anchor.z(), 2.0) << a.id;
        EXPECT_LE(a.p_w_anchor.z(), 2.6) << a.id;
      }
    }
    EXPECT_GE(env.paths.size(), 2u);
    EXPECT_LE(env.paths.size(), 3u);
    // A straight corridor (2 waypoints) and at least one route with many corners.
    size_t most_waypoints = 0;
    bool has_straight = false;
    for (const Path& p : env.paths) {
      most_waypoints = std::max(most_waypoints, p.waypoints.size());
      has_straight = has_straight || (!p.closed && p.waypoints.size() == 2);
    }
    EXPECT_TRUE(has_straight);
    EXPECT_GE(most_waypoints, 5u);
    EXPECT_GE(env.dim_zones.size(), 1u);
    for (const DimZone& z : env.dim_zones) {
      EXPECT_GE(z.lighting, 0.1);
      EXPECT_LE(z.lighting, 0.25);
    }
    EXPECT_GE(env.nlos_moves.size(), 2u);
    EXPECT_LE(env.nlos_moves.size(), 3u);
    // Materials: the home is wood/brick/drywall, the offices drywall/glass/concrete
    // (office-2 also has a metal-clad server room).
    std::set<std::string> materials;
    for (const Wall& w : env.walls) materials.insert(w.material);
    if (std::string(name) == "home") {
      EXPECT_EQ(materials.count("glass") + materials.count("concrete"), 0u);
      EXPECT_EQ(materials.count("brick"), 1u);
      EXPECT_EQ(materials.count("wood"), 1u);
    } else {
      EXPECT_EQ(materials.count("wood") + materials.count("brick"), 0u);
      EXPECT_EQ(materials.count("concrete"), 1u);
      EXPECT_EQ(materials.count("glass"), 1u);
    }
  }
  EXPECT_EQ(names.size(), 4u);
  EXPECT_EQ(areas.size(), 4u);  // all different sizes
}

}  // namespace
}  // namespace rovar::sim
