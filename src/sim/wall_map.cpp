// The environment's walls voxelised into an octomap::OcTree, with a voxel -> wall index,
// and line-of-sight queries by ray casting (octomap's 3-D DDA, computeRayKeys).
//
// Voxelisation: a wall is a vertical slab centred on its segment a-b. A voxel is part of
// it when its centre lies within half_width of the segment in x-y, with
// half_width = max(thickness / 2, 0.75 * resolution) so that even a thin diagonal wall is
// a gap-free band at least one voxel thick, and its centre height lies within
// [resolution / 2, height - resolution / 2] (the floor is z = 0). Voxels are set to the
// clamping maximum log-odds with lazy evaluation, then updateInnerOccupancy() runs once;
// nothing is pruned, so every occupied voxel is a leaf at full depth. A voxel shared by
// two walls (corners, T-junctions) keeps the first wall in file order.
//
// Ray queries: the segment is clipped to the padded bounding box of the walls (outside it
// there is nothing to hit, and this keeps far-away points within the key range), the keys
// it traverses are looked up in the voxel -> wall index, which holds exactly the occupied
// voxels of the tree (after a cheap test against the walls' x-y footprint). Walls are reported once
// each, in the order the ray first meets them. An end point mounted on a wall (an anchor on its
// surface) lies in, or next to, a voxel of that wall, and a ray arriving at a grazing angle runs
// along that wall's voxels. So a wall with any voxel on the ray within kEndClearanceM of either end
// point counts only when the segment truly crosses the wall's centre line (2-D segment
// intersection, within the wall's height): an anchor on the near face is seen, one on the far face
// is behind the wall. A straight ray crosses a straight wall at most once, so grazing hits
// elsewhere on such a wall are not a crossing either.

#include "rovar/sim/wall_map.hpp"

#include <glog/logging.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace rovar::sim {
namespace {

constexpr double kEndClearanceM = 0.15;

octomap::point3d ToPoint(const Eigen::Vector3d& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z()));
}

double SegmentPointDistance(const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b,
                            const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

double Cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

// True when the 3-D segment from-to crosses the wall's centre line strictly between its
// end points, at a height within the wall.
bool CrossesWallCentre(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const Wall& wall) {
  const Eigen::Vector2d p = from.head<2>();
  const Eigen::Vector2d r = to.head<2>() - p;
  const Eigen::Vector2d q = wall.a;
  const Eigen::Vector2d s = wall.b - wall.a;
  const double denom = Cross(r, s);
  if (std::abs(denom) < 1e-12) return false;  // parallel
  const double t = Cross(q - p, s) / denom;   // along the ray
  const double u = Cross(q - p, r) / denom;   // along the wall
  constexpr double kEps = 1e-9;
  if (t <= kEps || t >= 1.0 - kEps || u < 0.0 || u > 1.0) return false;
  const double z = from.z() + t * (to.z() - from.z());
  return z >= 0.0 && z <= wall.height_m;
}

// Liang-Barsky clipping of from + t (to - from), t in [0, 1], to an axis-aligned box.
bool ClipToBox(const Eigen::Vector3d& lo,
               const Eigen::Vector3d& hi,
               Eigen::Vector3d* from,
               Eigen::Vector3d* to) {
  const Eigen::Vector3d d = *to - *from;
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if ((*from)[i] < lo[i] || (*from)[i] > hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - (*from)[i]) / d[i];
    double tb = (hi[i] - (*from)[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  const Eigen::Vector3d start = *from;
  *from = start + t0 * d;
  *to = start + t1 * d;
  return true;
}

}  // namespace

struct WallMap::Impl {
  std::unique_ptr<octomap::OcTree> tree;
  std::unordered_map<octomap::OcTreeKey, int, octomap::OcTreeKey::KeyHash> wall_of_key;
  std::vector<Wall> walls;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  size_t occupied_voxels = 0;
  // Footprint of the walls in x-y (1 = some wall voxel in that column): a cheap first
  // test per traversed key, so that the hash is only asked about wall columns.
  int kx0 = 0, ky0 = 0, nx = 0, ny = 0;
  std::vector<uint8_t> footprint;

  bool InFootprint(const octomap::OcTreeKey& key) const {
    const int ix = static_cast<int>(key[0]) - kx0, iy = static_cast<int>(key[1]) - ky0;
    return ix >= 0 && iy >= 0 && ix < nx && iy < ny &&
           footprint[static_cast<size_t>(iy) * static_cast<size_t>(nx) + static_cast<size_t>(ix)] !=
               0;
  }
};

WallMap::WallMap(const Environment& environment) : impl_(std::make_unique<Impl>()) {
  const double res = environment.resolution_m;
  CHECK_GT(res, 0.0) << "environment " << environment.name << ": resolution_m must be positive";
  impl_->tree = std::make_unique<octomap::OcTree>(res);
  impl_->walls = environment.walls;
  octomap::OcTree& tree = *impl_->tree;
  const float occupied_log_odds = tree.getClampingThresMaxLog();

  // Reserve the voxel index (a slight overestimate) so that it never rehashes.
  double expected_voxels = 0.0;
  for (const Wall& wall : impl_->walls) {
    const double half_width = std::max(0.5 * wall.thickness_m, 0.75 * res);
    expected_voxels += ((wall.b - wall.a).norm() / res + 2.0 * half_width / res + 2.0) *
                       (2.0 * half_width / res + 2.0) * (wall.height_m / res + 1.0);
  }
  impl_->wall_of_key.reserve(static_cast<size_t>(expected_voxels));
  impl_->lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  impl_->hi = -impl_->lo;
  for (size_t w = 0; w < impl_->walls.size(); ++w) {
    const Wall& wall = impl_->walls[w];
    CHECK_GT(wall.height_m, 0.0);
    const double half_width = std::max(0.5 * wall.thickness_m, 0.75 * res);
    const Eigen::Vector2d lo_xy = wall.a.cwiseMin(wall.b).array() - half_width;
    const Eigen::Vector2d hi_xy = wall.a.cwiseMax(wall.b).array() + half_width;
    impl_->lo = impl_->lo.cwiseMin(Eigen::Vector3d(lo_xy.x(), lo_xy.y(), 0.0));
    impl_->hi = impl_->hi.cwiseMax(Eigen::Vector3d(hi_xy.x(), hi_xy.y(), wall.height_m));

    const octomap::key_type kx0 = tree.coordToKey(lo_xy.x()), kx1 = tree.coordToKey(hi_xy.x());
    const octomap::key_type ky0 = tree.coordToKey(lo_xy.y()), ky1 = tree.coordToKey(hi_xy.y());
    const octomap::key_type kz0 = tree.coordToKey(0.5 * res);
    const octomap::key_type kz1 = tree.coordToKey(std::max(0.5 * res, wall.height_m - 0.5 * res));
    for (octomap::key_type kx = kx0; kx <= kx1; ++kx) {
      for (octomap::key_type ky = ky0; ky <= ky1; ++ky) {
        const Eigen::Vector2d c(tree.keyToCoord(kx), tree.keyToCoord(ky));
        if (SegmentPointDistance(wall.a, wall.b, c) > half_width) continue;
        for (octomap::key_type kz = kz0; kz <= kz1; ++kz) {
          const octomap::OcTreeKey key(kx, ky, kz);
          if (impl_->wall_of_key.emplace(key, static_cast<int>(w)).second) {
            tree.setNodeValue(key, occupied_log_odds, /*lazy_eval=*/true);
          }
        }
      }
    }
  }
  tree.updateInnerOccupancy();
  if (impl_->walls.empty()) {
    impl_->lo.setZero();
    impl_->hi.setZero();
  } else {
    const Eigen::Vector3d pad = Eigen::Vector3d::Constant(2.0 * res);
    impl_->lo -= pad;
    impl_->hi += pad;
    const octomap::OcTreeKey lo_key = tree.coordToKey(ToPoint(impl_->lo));
    const octomap::OcTreeKey hi_key = tree.coordToKey(ToPoint(impl_->hi));
    impl_->kx0 = lo_key[0];
    impl_->ky0 = lo_key[1];
    impl_->nx = static_cast<int>(hi_key[0]) - impl_->kx0 + 1;
    impl_->ny = static_cast<int>(hi_key[1]) - impl_->ky0 + 1;
    impl_->footprint.assign(static_cast<size_t>(impl_->nx) * static_cast<size_t>(impl_->ny), 0);
    for (const auto& [key, wall] : impl_->wall_of_key) {
      const size_t ix = static_cast<size_t>(static_cast<int>(key[0]) - impl_->kx0);
      const size_t iy = static_cast<size_t>(static_cast<int>(key[1]) - impl_->ky0);
      impl_->footprint[iy * static_cast<size_t>(impl_->nx) + ix] = 1;
    }
  }
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) {
      impl_->occupied_voxels += size_t{1} << (3 * (tree.getTreeDepth() - it.getDepth()));
    }
  }
  CHECK_EQ(impl_->occupied_voxels, impl_->wall_of_key.size())
      << "voxel index and OcTree disagree for environment " << environment.name;
}

WallMap::~WallMap() = default;

size_t WallMap::NumOccupiedVoxels() const { return impl_->occupied_voxels; }

LinkGeometry WallMap::Link(const Eigen::Vector3d& p_w_from, const Eigen::Vector3d& p_w_to) const {
  LinkGeometry link;
  link.distance_m = (p_w_to - p_w_from).norm();
  if (impl_->walls.empty() || link.distance_m < 1e-9) return link;

  Eigen::Vector3d from = p_w_from, to = p_w_to;
  if (!ClipToBox(impl_->lo, impl_->hi, &from, &to)) return link;

  const octomap::OcTree& tree = *impl_->tree;
  // KeyRay preallocates a large buffer; keep one per thread.
  thread_local octomap::KeyRay ray;
  ray.reset();
  octomap::OcTreeKey end_key;
  const bool ok = tree.computeRayKeys(ToPoint(from), ToPoint(to), ray) &&
                  tree.coordToKeyChecked(ToPoint(to), end_key);
  CHECK(ok) << "ray outside the OcTree key range after clipping";
  if (ray.size() == 0) {
    ray.addKey(end_key);  // both ends in one voxel
  } else if (!(*(ray.end() - 1) == end_key)) {
    ray.addKey(end_key);  // computeRayKeys leaves the end voxel out
  }

  // Walls in the order the ray first meets them; near_end: some voxel of it lies within
  // kEndClearanceM of an end point, so the wall counts only if the ray crosses it.
  struct Hit {
    int wall;
    bool near_end;
  };
  std::vector<Hit> hits;
  for (const octomap::OcTreeKey& key : ray) {
    if (!impl_->InFootprint(key)) continue;
    const auto it = impl_->wall_of_key.find(key);
    if (it == impl_->wall_of_key.end()) continue;
    const int w = it->second;
    const octomap::point3d c = tree.keyToCoord(key);
    const Eigen::Vector3d centre(c.x(), c.y(), c.z());
    const bool near_end =
        (centre - p_w_from).norm() < kEndClearanceM || (centre - p_w_to).norm() < kEndClearanceM;
    auto hit = std::find_if(hits.begin(), hits.end(), [w](const Hit& h) { return h.wall == w; });
    if (hit == hits.end()) {
      hits.push_back({w, near_end});
    } else {
      hit->near_end = hit->near_end || near_end;
    }
  }
  std::vector<int> walls_in_order;
  for (const Hit& hit : hits) {
    if (hit.near_end &&
        !CrossesWallCentre(p_w_from, p_w_to, impl_->walls[static_cast<size_t>(hit.wall)])) {
      continue;  // grazes the wall an end point is mounted on
    }
    walls_in_order.push_back(hit.wall);
  }

  link.walls_crossed = static_cast<int>(walls_in_order.size());
  link.nlos = link.walls_crossed > 0;
  link.materials.reserve(walls_in_order.size());
  for (int w : walls_in_order)
    link.materials.push_back(impl_->walls[static_cast<size_t>(w)].material);
  return link;
}

}  // namespace rovar::sim
