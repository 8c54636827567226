#pragma once
// A simulated indoor environment (config/environments/NAME.yaml): floor plan with walls
// and their materials, rooms with lighting and texture, UWB anchors, walking paths, and
// the changes that make "practical" conditions (a dim zone, anchors moved into NLoS).
//
// Loading is strict (STYLE.md section 5): unknown, missing or ill-typed keys throw
// rovar::DataError naming the file and the key.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "rovar/types.hpp"

namespace rovar::sim {

// A vertical wall segment from floor to height_m, `thickness_m` thick, centred on a-b.
struct Wall {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  double height_m = 2.7;
  double thickness_m = 0.12;
  std::string material;  // a key of UwbModelParams::materials (e.g. drywall, concrete, glass)
};

// An axis-aligned room (or open area) with its lighting (0 dark .. 1 bright, under
// favorable conditions) and visual texture (0 blank walls .. 1 rich texture).
struct Room {
  std::string name;
  Eigen::Vector2d min_xy = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_xy = Eigen::Vector2d::Zero();
  double lighting = 1.0;
  double texture = 0.7;
};

// A region dimmed under practical conditions.
struct DimZone {
  std::string name;
  Eigen::Vector2d min_xy = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_xy = Eigen::Vector2d::Zero();
  double lighting = 0.2;
};

// Under practical conditions, anchor `anchor` is moved to `p_w_anchor` (behind walls).
struct AnchorMove {
  std::string anchor;
  Eigen::Vector3d p_w_anchor = Eigen::Vector3d::Zero();
};

// A path the agents follow: a polyline through waypoints (corners are rounded by the
// motion model), open or closed.
struct Path {
  std::string name;
  std::vector<Eigen::Vector2d> waypoints;
  bool closed = false;
};

// The anchors an environment may have: the 3 a planar fix takes to the 64 the trackers
// are tested with (tests/trackers/registry_test.cpp).
inline constexpr int kMinAnchors = 3;
inline constexpr int kMaxAnchors = 64;

struct Environment {
  std::string name;
  std::string set;             // "trained" | "unseen"
  std::string file;            // the YAML it was loaded from
  double resolution_m = 0.05;  // OctoMap voxel size
  double ceiling_m = 2.8;
  double tag_height_m = 1.2;  // agent's UWB tag height above the floor
  std::vector<Wall> walls;
  std::vector<Room> rooms;
  std::vector<Anchor> anchors;         // favorable positions
  std::vector<DimZone> dim_zones;      // practical only
  std::vector<AnchorMove> nlos_moves;  // practical only
  std::vector<Path> paths;

  // Floor area covered by rooms, m^2.
  double AreaM2() const;
  // The room containing (x, y), or nullptr when outside every room.
  const Room* RoomAt(const Eigen::Vector2d& p_w) const;
  // Anchors for the given conditions ("favorable" | "practical").
  std::vector<Anchor> AnchorsFor(const std::string& conditions) const;
  // Lighting at (x, y) for the given conditions (room lighting, dimmed in dim zones).
  double LightingAt(const Eigen::Vector2d& p_w, const std::string& conditions) const;
  double TextureAt(const Eigen::Vector2d& p_w) const;
  const Path* FindPath(const std::string& name) const;
};

// Loads and validates an environment file; throws DataError.
Environment LoadEnvironment(const std::string& path);

}  // namespace rovar::sim
