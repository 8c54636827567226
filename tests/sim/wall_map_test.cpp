#include "rovar/sim/wall_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "rovar/sim/environment.hpp"
#include "rovar/sim/motion.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::sim {
namespace {

Wall MakeWall(Eigen::Vector2d a,
              Eigen::Vector2d b,
              const std::string& material,
              double thickness = 0.12,
              double height = 2.8) {
  Wall w;
  w.a = a;
  w.b = b;
  w.material = material;
  w.thickness_m = thickness;
  w.height_m = height;
  return w;
}

Environment MakeEnvironment(std::vector<Wall> walls) {
  Environment env;
  env.name = "hand-made";
  env.walls = std::move(walls);
  return env;
}

void ExpectSymmetric(const WallMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const LinkGeometry ab = map.Link(a, b);
  const LinkGeometry ba = map.Link(b, a);
  EXPECT_EQ(ab.nlos, ba.nlos);
  EXPECT_EQ(ab.walls_crossed, ba.walls_crossed);
  EXPECT_DOUBLE_EQ(ab.distance_m, ba.distance_m);
  std::vector<std::string> reversed(ba.materials.rbegin(), ba.materials.rend());
  EXPECT_EQ(ab.materials, reversed);
}

TEST(WallMapTest, VoxelCountOfOneWall) {
  // Wall along y from -5 to 5, 0.12 thick, 2.8 high, 5 cm voxels: centres within 6 cm of
  // the segment: 2 columns in x, 202 rows in y (|y| <= 5.025), 56 layers in z.
  const WallMap map(MakeEnvironment({MakeWall({0, -5}, {0, 5}, "drywall")}));
  EXPECT_EQ(map.NumOccupiedVoxels(), 2u * 202u * 56u);
}

TEST(WallMapTest, SingleWallBetweenPoints) {
  const WallMap map(MakeEnvironment({MakeWall({0, -5}, {0, 5}, "drywall")}));
  const Eigen::Vector3d tag(-2.0, 0.5, 1.2), anchor(2.0, -0.3, 2.4);
  const LinkGeometry link = map.Link(tag, anchor);
  EXPECT_TRUE(link.nlos);
  EXPECT_EQ(link.walls_crossed, 1);
  ASSERT_EQ(link.materials.size(), 1u);
  EXPECT_EQ(link.materials[0], "drywall");
  EXPECT_NEAR(link.distance_m, (anchor - tag).norm(), 1e-12);
  ExpectSymmetric(map, tag, anchor);
}

TEST(WallMapTest, ParallelAndPastTheEndIsLineOfSight) {
  const WallMap map(MakeEnvironment({MakeWall({0, -5}, {0, 5}, "drywall")}));
  // Parallel to the wall, 1 m and 0.3 m off it.
  EXPECT_FALSE(map.Link({-1.0, -4.0, 1.2}, {-1.0, 4.0, 2.4}).nlos);
  EXPECT_FALSE(map.Link({0.3, -4.0, 1.2}, {0.3, 4.0, 1.2}).nlos);
  // Crossing the wall's line beyond its end.
  EXPECT_FALSE(map.Link({-2.0, 6.0, 1.2}, {2.0, 6.5, 2.4}).nlos);
  // Over a low wall.
  const WallMap low(MakeEnvironment({MakeWall({0, -5}, {0, 5}, "wood", 0.5, 0.9)}));
  EXPECT_FALSE(low.Link({-2.0, 0.0, 1.2}, {2.0, 0.0, 2.4}).nlos);
  EXPECT_TRUE(low.Link({-2.0, 0.0, 0.5}, {2.0, 0.0, 0.5}).nlos);
}

TEST(WallMapTest, TwoWallsInRayOrder) {
  const WallMap map(MakeEnvironment(
      {MakeWall({0, -5}, {0, 5}, "drywall"), MakeWall({3, -5}, {3, 5}, "concrete", 0.25)}));
  const Eigen::Vector3d a(-2.0, 0.0, 1.2), b(5.0, 1.0, 2.4);
  const LinkGeometry ab = map.Link(a, b);
  EXPECT_EQ(ab.walls_crossed, 2);
  EXPECT_EQ(ab.materials, (std::vector<std::string>{"drywall", "concrete"}));
  const LinkGeometry ba = map.Link(b, a);
  EXPECT_EQ(ba.materials, (std::vector<std::string>{"concrete", "drywall"}));
  // Between the walls: each side sees one.
  EXPECT_EQ(map.Link({1.5, 0.0, 1.2}, b).materials, std::vector<std::string>{"concrete"});
  EXPECT_EQ(map.Link({1.5, 0.0, 1.2}, a).materials, std::vector<std::string>{"drywall"});
}

TEST(WallMapTest, AnchorOnTheWallSurface) {
  const WallMap map(MakeEnvironment({MakeWall({0, -5}, {0, 5}, "concrete", 0.25)}));
  // The +x face is at x = 0.125; the anchor is mounted 2 cm off it.
  const Eigen::Vector3d anchor(0.145, 0.0, 2.4);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x_same(0.5, 8.0), y(-4.5, 4.5);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d same_side(x_same(rng), y(rng), 1.2);
    const Eigen::Vector3d other_side(-same_side.x(), same_side.y(), 1.2);
    EXPECT_FALSE(map.Link(same_side, anchor).nlos) << same_side.transpose();
    EXPECT_EQ(map.Link(other_side, anchor).walls_crossed, 1) << other_side.transpose();
    ExpectSymmetric(map, same_side, anchor);
    ExpectSymmetric(map, other_side, anchor);
  }
  // Grazing along the face it is mounted on.
  EXPECT_FALSE(map.Link({0.3, 4.0, 1.2}, anchor).nlos);
  // An anchor embedded in the wall: no crash, and it is not behind the wall from either
  // side (the ray does not cross the centre line strictly before the anchor).
  const Eigen::Vector3d inside(0.0, 0.0, 2.4);
  EXPECT_FALSE(map.Link({3.0, 1.0, 1.2}, inside).nlos);
}

TEST(WallMapTest, PointsOutsideTheMap) {
  const WallMap map(MakeEnvironment({MakeWall({0, -5}, {0, 5}, "glass", 0.05)}));
  EXPECT_EQ(map.Link({-100.0, 0.0, 1.2}, {100.0, 0.0, 1.2}).materials,
            std::vector<std::string>{"glass"});
  EXPECT_FALSE(map.Link({-100.0, 50.0, 1.2}, {100.0, 50.0, 1.2}).nlos);
  EXPECT_FALSE(map.Link({-1e5, 1e5, 1.2}, {1e5, 1e5 + 1.0, 1.2}).nlos);
  EXPECT_EQ(map.Link({-1e5, 0.0, 1.2}, {1e5, 0.0, 1.2}).walls_crossed, 1);
  // Above the walls and below the floor.
  EXPECT_FALSE(map.Link({-2.0, 0.0, 3.5}, {2.0, 0.0, 3.5}).nlos);
  EXPECT_FALSE(map.Link({-2.0, 0.0, -0.5}, {2.0, 0.0, -0.5}).nlos);
  // Zero-length link.
  EXPECT_FALSE(map.Link({1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}).nlos);
  EXPECT_DOUBLE_EQ(map.Link({1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}).distance_m, 0.0);
  // No walls at all.
  const WallMap empty(MakeEnvironment({}));
  EXPECT_EQ(empty.NumOccupiedVoxels(), 0u);
  EXPECT_FALSE(empty.Link({0, 0, 1}, {5, 5, 2}).nlos);
}

TEST(WallMapTest, ThinDiagonalWallHasNoGaps) {
  const WallMap map(MakeEnvironment({MakeWall({-3, -3}, {3, 3}, "drywall", 0.01)}));
  // Rays perpendicular to the wall at many offsets along it.
  for (int i = -40; i <= 40; ++i) {
    const double s = 0.05 * i + 0.0123;
    const Eigen::Vector3d a(s - 1.0, s + 1.0, 1.2), b(s + 1.0, s - 1.0, 1.5);
    EXPECT_EQ(map.Link(a, b).walls_crossed, 1) << "offset " << s;
  }
}

TEST(WallMapTest, CornerSharedByTwoWalls) {
  const WallMap map(MakeEnvironment(
      {MakeWall({0, 0}, {4, 0}, "drywall"), MakeWall({0, 0}, {0, 4}, "brick", 0.2)}));
  EXPECT_EQ(map.Link({2.0, -1.0, 1.2}, {2.0, 1.0, 1.2}).materials,
            std::vector<std::string>{"drywall"});
  EXPECT_EQ(map.Link({-1.0, 2.0, 1.2}, {1.0, 2.0, 1.2}).materials,
            std::vector<std::string>{"brick"});
  // Diagonally through the corner: both walls, each once.
  const LinkGeometry through = map.Link({-1.0, -1.0, 1.2}, {1.0, 1.0, 1.2});
  EXPECT_GE(through.walls_crossed, 1);
  EXPECT_LE(through.walls_crossed, 2);
  // Inside the L: LoS.
  EXPECT_FALSE(map.Link({1.0, 1.0, 1.2}, {3.0, 2.5, 2.4}).nlos);
}

// A hand-made room: 10 m x 6 m, a partition at x = 6 with a door at y 2.5-3.5.
TEST(WallMapTest, HandMadeRoomWithDoor) {
  const WallMap map(MakeEnvironment(
      {MakeWall({0, 0}, {10, 0}, "concrete", 0.25), MakeWall({10, 0}, {10, 6}, "concrete", 0.25),
       MakeWall({10, 6}, {0, 6}, "concrete", 0.25), MakeWall({0, 6}, {0, 0}, "concrete", 0.25),
       MakeWall({6, 0}, {6, 2.5}, "drywall"), MakeWall({6, 3.5}, {6, 6}, "glass", 0.05)}));
  const Eigen::Vector3d anchor_west(0.15, 3.0, 2.4);  // on the west wall
  const Eigen::Vector3d anchor_east(9.85, 1.0, 2.4);  // on the east wall
  // Through the door: LoS.
  EXPECT_FALSE(map.Link({3.0, 3.0, 1.2}, {9.0, 3.0, 2.4}).nlos);
  // Through the drywall and the glass.
  EXPECT_EQ(map.Link({3.0, 1.0, 1.2}, anchor_east).materials, std::vector<std::string>{"drywall"});
  EXPECT_EQ(map.Link({9.0, 5.0, 1.2}, {3.0, 5.0, 1.2}).materials,
            std::vector<std::string>{"glass"});
  // Mounted anchors on the exterior walls are visible from inside.
  EXPECT_FALSE(map.Link({3.0, 1.0, 1.2}, anchor_west).nlos);
  EXPECT_FALSE(map.Link({8.0, 5.0, 1.2}, anchor_east).nlos);
  // From outside the building: through the exterior wall.
  EXPECT_EQ(map.Link({-3.0, 3.0, 1.2}, {3.0, 3.0, 1.2}).materials,
            std::vector<std::string>{"concrete"});
  EXPECT_EQ(map.Link({-3.0, 1.0, 1.2}, {8.0, 1.0, 1.2}).materials,
            (std::vector<std::string>{"concrete", "drywall"}));
}

// The shipped environments: the first path sees every favorable anchor almost always; the
// anchors moved under practical conditions are behind 1-3 walls most of the time; no path
// scrapes a wall.
TEST(WallMapTest, ShippedEnvironmentsLinkDesign) {
  for (const char* name : {"office-1", "office-2", "home", "office-3"}) {
    SCOPED_TRACE(name);
    const Environment env = LoadEnvironment(
        rovar::testing::SourcePath(std::string("config/environments/") + name + ".yaml"));
    const WallMap map(env);
    std::mt19937_64 rng(3);
    const AgentMotion motion(env.paths.front(), MotionOptions{}, rng);

    int samples = 0, los_favorable = 0;
    std::map<std::string, int> moved_behind_walls;
    const std::vector<Anchor> practical = env.AnchorsFor("practical");
    for (int64_t t = motion.start_ns(); t <= motion.end_ns(); t += 200'000'000) {
      const MotionState s = motion.At(t);
      const Eigen::Vector3d tag(s.x, s.y, env.tag_height_m);
      ++samples;
      bool all_los = true;
      for (const Anchor& a : env.anchors) all_los = all_los && !map.Link(tag, a.p_w_anchor).nlos;
      los_favorable += all_los ? 1 : 0;
      for (const AnchorMove& move : env.nlos_moves) {
        const int walls = map.Link(tag, move.p_w_anchor).walls_crossed;
        if (walls >= 1 && walls <= 3) ++moved_behind_walls[move.anchor];
      }
    }
    const double favorable_share = static_cast<double>(los_favorable) / samples;
    EXPECT_GE(favorable_share, 0.95);
    for (const AnchorMove& move : env.nlos_moves) {
      EXPECT_GE(static_cast<double>(moved_behind_walls[move.anchor]) / samples, 0.6) << move.anchor;
    }

    // Every path keeps at least 0.3 m from every wall taller than the tag.
    for (const Path& path : env.paths) {
      std::mt19937_64 path_rng(5);
      const AgentMotion m(path, MotionOptions{}, path_rng);
      double min_clearance = 1e9;
      for (int64_t t = m.start_ns(); t <= m.end_ns(); t += 50'000'000) {
        const MotionState s = m.At(t);
        for (const Wall& w : env.walls) {
          if (w.height_m < env.tag_height_m) continue;
          const Eigen::Vector2d p(s.x, s.y);
          const Eigen::Vector2d ab = w.b - w.a;
          const double f = std::clamp((p - w.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
          min_clearance = std::min(min_clearance, (w.a + f * ab - p).norm() - 0.5 * w.thickness_m);
        }
      }
      EXPECT_GE(min_clearance, 0.3) << path.name;
    }
  }
}

}  // namespace
}  // namespace rovar::sim
