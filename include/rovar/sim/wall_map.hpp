#pragma once
// The environment's walls built into an OctoMap, and line-of-sight queries by ray
// casting through it. Each occupied voxel remembers which wall it belongs to, so a ray
// reports how many walls (and which materials) it crosses. OctoMap types stay in the
// .cpp; this header is OctoMap-free.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "rovar/sim/environment.hpp"

namespace rovar::sim {

struct LinkGeometry {
  double distance_m = 0.0;
  bool nlos = false;
  int walls_crossed = 0;
  std::vector<std::string> materials;  // one per wall crossed, in ray order
};

class WallMap {
 public:
  explicit WallMap(const Environment& environment);
  ~WallMap();
  WallMap(const WallMap&) = delete;
  WallMap& operator=(const WallMap&) = delete;

  // Casts the segment from p_w_from to p_w_to (3-D, world frame) through the map.
  LinkGeometry Link(const Eigen::Vector3d& p_w_from, const Eigen::Vector3d& p_w_to) const;

  size_t NumOccupiedVoxels() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rovar::sim
