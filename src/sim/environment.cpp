// Environment files (config/environments/NAME.yaml): loading, validation and queries.
//
// Schema (every key listed is required unless marked optional; any other key is an
// error; lengths in metres, world frame x-y with z up, floor at z = 0):
//
//   name: office-1                  # non-empty string
//   set: trained                    # trained | unseen
//   resolution_m: 0.05              # optional (default 0.05), OctoMap voxel size, 0.01..0.5
//   ceiling_m: 2.8                  # > 0
//   tag_height_m: 1.2               # agent's UWB tag height, 0 < h < ceiling_m
//   rooms:                          # >= 1 axis-aligned boxes (names unique)
//     - name: corridor
//       min: [0.0, 4.0]             # [x, y], min < max on both axes
//       max: [30.0, 6.5]
//       lighting: 0.9               # 0 dark .. 1 bright (favorable conditions)
//       texture: 0.45               # 0 blank walls .. 1 rich texture
//   walls:                          # vertical slabs centred on the segment a-b
//     - a: [0.0, 0.0]               # [x, y]; |b - a| >= 0.01
//       b: [30.0, 0.0]
//       material: concrete          # drywall | glass | concrete | wood | brick | metal
//       thickness_m: 0.25           # optional (default 0.12), > 0
//       height_m: 2.8               # optional (default ceiling_m), > 0
//   anchors:                        # 5..7, ids unique, 0 < z <= ceiling_m
//     - id: A0
//       position: [0.15, 5.0, 2.4]  # [x, y, z]
//   paths:                          # >= 1 (names unique); the first is the default
//     - name: corridor
//       closed: false               # closed: the last waypoint joins the first
//       waypoints: [[1.0, 5.25], [29.0, 5.25]]   # >= 2, each inside some room,
//                                                 # consecutive ones distinct
//   practical:                      # what changes under "practical" conditions
//     dim_zones:                    # may be empty: [] (names unique)
//       - name: corridor_east
//         min: [22.0, 4.0]
//         max: [30.0, 7.0]
//         lighting: 0.15            # 0..1
//     nlos_moves:                   # may be empty: []; each anchor at most once
//       - anchor: A2                # a known anchor id
//         position: [21.0, 1.0, 2.3]
//
// Errors are rovar::DataError with the file, the 1-based line and column of the offending
// node and the key path (e.g. "rooms[2].lighting").

#include "rovar/sim/environment.hpp"

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include "rovar/error.hpp"

namespace rovar::sim {
namespace {

const std::set<std::string>& KnownMaterials() {
  static const std::set<std::string> kMaterials = {"drywall", "glass", "concrete",
                                                   "wood",    "brick", "metal"};
  return kMaterials;
}

// Strict reader over one YAML document: every access names the key path, every error
// carries the node's position.
class StrictYaml {
 public:
  explicit StrictYaml(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const YAML::Node& node,
                         const std::string& key,
                         const std::string& message) const {
    int line = 0, column = 0;
    if (node.IsDefined()) {
      const YAML::Mark mark = node.Mark();
      if (mark.line >= 0) line = mark.line + 1;
      if (mark.column >= 0) column = mark.column + 1;
    }
    throw DataError(file_, line, column, key, message);
  }

  // Checks that `node` is a map with exactly the required keys (plus any optional ones).
  void CheckMap(const YAML::Node& node,
                const std::string& path,
                const std::vector<std::string>& required,
                const std::vector<std::string>& optional = {}) const {
    if (!node.IsMap()) Fail(node, path.empty() ? "<document>" : path, "expected a map");
    std::set<std::string> seen;
    for (const auto& item : node) {
      const std::string key = item.first.Scalar();
      const bool known = std::find(required.begin(), required.end(), key) != required.end() ||
                         std::find(optional.begin(), optional.end(), key) != optional.end();
      if (!known) Fail(item.first, Join(path, key), "unknown key");
      if (!seen.insert(key).second) Fail(item.first, Join(path, key), "duplicate key");
    }
    for (const auto& key : required) {
      if (seen.count(key) == 0) Fail(node, Join(path, key), "missing required key");
    }
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string Index(const std::string& path, size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

  double Double(const YAML::Node& node, const std::string& path) const {
    double value = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
      Fail(node, path, "expected a finite number");
    }
    return value;
  }

  std::string String(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar() || node.Scalar().empty()) Fail(node, path, "expected a non-empty string");
    return node.Scalar();
  }

  bool Bool(const YAML::Node& node, const std::string& path) const {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      Fail(node, path, "expected true or false");
    }
    return value;
  }

  YAML::Node Sequence(const YAML::Node& node, const std::string& path) const {
    if (!node.IsSequence()) Fail(node, path, "expected a list");
    return node;
  }

  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const YAML::Node& node, const std::string& path) const {
    if (!node.IsSequence() || node.size() != static_cast<size_t>(N)) {
      Fail(node, path, "expected a list of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = Double(node[i], Index(path, static_cast<size_t>(i)));
    return v;
  }

  // Fraction in [0, 1].
  double Unit(const YAML::Node& node, const std::string& path) const {
    const double value = Double(node, path);
    if (value < 0.0 || value > 1.0) Fail(node, path, "expected a value in [0, 1]");
    return value;
  }

  double Positive(const YAML::Node& node, const std::string& path) const {
    const double value = Double(node, path);
    if (value <= 0.0) Fail(node, path, "expected a positive number");
    return value;
  }

 private:
  std::string file_;
};

bool Contains(const Eigen::Vector2d& min_xy,
              const Eigen::Vector2d& max_xy,
              const Eigen::Vector2d& p) {
  return p.x() >= min_xy.x() && p.x() <= max_xy.x() && p.y() >= min_xy.y() && p.y() <= max_xy.y();
}

double BoxDistance(const Eigen::Vector2d& min_xy,
                   const Eigen::Vector2d& max_xy,
                   const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = (min_xy - p).cwiseMax(p - max_xy).cwiseMax(0.0);
  return d.norm();
}

void CheckConditions(const std::string& conditions) {
  CHECK(conditions == "favorable" || conditions == "practical")
      << "conditions must be favorable or practical, got '" << conditions << "'";
}

void ParseBox(const StrictYaml& y,
              const YAML::Node& node,
              const std::string& path,
              Eigen::Vector2d* min_xy,
              Eigen::Vector2d* max_xy) {
  *min_xy = y.Vector<2>(node["min"], path + ".min");
  *max_xy = y.Vector<2>(node["max"], path + ".max");
  if (!((*min_xy).array() < (*max_xy).array()).all()) {
    y.Fail(node["max"], path + ".max", "expected max > min on both axes");
  }
}

}  // namespace

double Environment::AreaM2() const {
  double area = 0.0;
  for (const auto& room : rooms) area += (room.max_xy - room.min_xy).prod();
  return area;
}

const Room* Environment::RoomAt(const Eigen::Vector2d& p_w) const {
  for (const auto& room : rooms) {
    if (Contains(room.min_xy, room.max_xy, p_w)) return &room;
  }
  return nullptr;
}

std::vector<Anchor> Environment::AnchorsFor(const std::string& conditions) const {
  CheckConditions(conditions);
  std::vector<Anchor> out = anchors;
  if (conditions == "practical") {
    for (const auto& move : nlos_moves) {
      for (auto& anchor : out) {
        if (anchor.id == move.anchor) anchor.p_w_anchor = move.p_w_anchor;
      }
    }
  }
  return out;
}

namespace {
// The room containing p, else the nearest room (rounded corners may leave the boxes by a
// few centimetres); CHECKs that there is at least one room.
const Room& RoomOrNearest(const Environment& env, const Eigen::Vector2d& p_w) {
  CHECK(!env.rooms.empty()) << "environment " << env.name << " has no rooms";
  if (const Room* room = env.RoomAt(p_w)) return *room;
  const Room* best = &env.rooms.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& room : env.rooms) {
    const double d = BoxDistance(room.min_xy, room.max_xy, p_w);
    if (d < best_d) {
      best_d = d;
      best = &room;
    }
  }
  return *best;
}
}  // namespace

double Environment::LightingAt(const Eigen::Vector2d& p_w, const std::string& conditions) const {
  CheckConditions(conditions);
  double lighting = RoomOrNearest(*this, p_w).lighting;
  if (conditions == "practical") {
    for (const auto& zone : dim_zones) {
      if (Contains(zone.min_xy, zone.max_xy, p_w)) lighting = std::min(lighting, zone.lighting);
    }
  }
  return lighting;
}

double Environment::TextureAt(const Eigen::Vector2d& p_w) const {
  return RoomOrNearest(*this, p_w).texture;
}

const Path* Environment::FindPath(const std::string& path_name) const {
  for (const auto& path : paths) {
    if (path.name == path_name) return &path;
  }
  return nullptr;
}

Environment LoadEnvironment(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw DataError(file, 0, 0, "", "cannot open environment file");
  } catch (const YAML::Exception& e) {
    throw DataError(file, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                    e.mark.column >= 0 ? e.mark.column + 1 : 0, "", "YAML syntax: " + e.msg);
  }
  const StrictYaml y(file);
  y.CheckMap(root, "",
             {"name", "set", "ceiling_m", "tag_height_m", "rooms", "walls", "anchors", "paths",
              "practical"},
             {"resolution_m"});

  Environment env;
  env.file = file;
  env.name = y.String(root["name"], "name");
  env.set = y.String(root["set"], "set");
  if (env.set != "trained" && env.set != "unseen") {
    y.Fail(root["set"], "set", "expected trained or unseen, got '" + env.set + "'");
  }
  if (root["resolution_m"]) {
    env.resolution_m = y.Double(root["resolution_m"], "resolution_m");
    if (env.resolution_m < 0.01 || env.resolution_m > 0.5) {
      y.Fail(root["resolution_m"], "resolution_m", "expected a voxel size in [0.01, 0.5]");
    }
  }
  env.ceiling_m = y.Positive(root["ceiling_m"], "ceiling_m");
  env.tag_height_m = y.Positive(root["tag_height_m"], "tag_height_m");
  if (env.tag_height_m >= env.ceiling_m) {
    y.Fail(root["tag_height_m"], "tag_height_m", "expected a height under ceiling_m");
  }

  // Rooms.
  const YAML::Node rooms = y.Sequence(root["rooms"], "rooms");
  if (rooms.size() == 0) y.Fail(rooms, "rooms", "expected at least one room");
  std::set<std::string> room_names;
  for (size_t i = 0; i < rooms.size(); ++i) {
    const std::string path = StrictYaml::Index("rooms", i);
    const YAML::Node node = rooms[i];
    y.CheckMap(node, path, {"name", "min", "max", "lighting", "texture"});
    Room room;
    room.name = y.String(node["name"], path + ".name");
    if (!room_names.insert(room.name).second) {
      y.Fail(node["name"], path + ".name", "duplicate room name '" + room.name + "'");
    }
    ParseBox(y, node, path, &room.min_xy, &room.max_xy);
    room.lighting = y.Unit(node["lighting"], path + ".lighting");
    room.texture = y.Unit(node["texture"], path + ".texture");
    env.rooms.push_back(room);
  }

  // Walls.
  const YAML::Node walls = y.Sequence(root["walls"], "walls");
  for (size_t i = 0; i < walls.size(); ++i) {
    const std::string path = StrictYaml::Index("walls", i);
    const YAML::Node node = walls[i];
    y.CheckMap(node, path, {"a", "b", "material"}, {"thickness_m", "height_m"});
    Wall wall;
    wall.a = y.Vector<2>(node["a"], path + ".a");
    wall.b = y.Vector<2>(node["b"], path + ".b");
    if ((wall.b - wall.a).norm() < 0.01) y.Fail(node["b"], path + ".b", "wall of zero length");
    wall.material = y.String(node["material"], path + ".material");
    if (KnownMaterials().count(wall.material) == 0) {
      y.Fail(node["material"], path + ".material",
             "unknown material '" + wall.material +
                 "' (expected drywall, glass, concrete, wood, brick or metal)");
    }
    wall.thickness_m =
        node["thickness_m"] ? y.Positive(node["thickness_m"], path + ".thickness_m") : 0.12;
    wall.height_m =
        node["height_m"] ? y.Positive(node["height_m"], path + ".height_m") : env.ceiling_m;
    env.walls.push_back(wall);
  }

  // Anchors.
  const YAML::Node anchors = y.Sequence(root["anchors"], "anchors");
  if (anchors.size() < kMinAnchors || anchors.size() > kMaxAnchors) {
    y.Fail(anchors, "anchors",
           "expected " + std::to_string(kMinAnchors) + " to " + std::to_string(kMaxAnchors) +
               " anchors, got " + std::to_string(anchors.size()));
  }
  std::set<std::string> anchor_ids;
  auto check_anchor_z = [&](const YAML::Node& node, const std::string& path, double z) {
    if (z <= 0.0 || z > env.ceiling_m) y.Fail(node, path, "expected 0 < z <= ceiling_m");
  };
  for (size_t i = 0; i < anchors.size(); ++i) {
    const std::string path = StrictYaml::Index("anchors", i);
    const YAML::Node node = anchors[i];
    y.CheckMap(node, path, {"id", "position"});
    Anchor anchor;
    anchor.id = y.String(node["id"], path + ".id");
    if (!anchor_ids.insert(anchor.id).second) {
      y.Fail(node["id"], path + ".id", "duplicate anchor id '" + anchor.id + "'");
    }
    anchor.p_w_anchor = y.Vector<3>(node["position"], path + ".position");
    check_anchor_z(node["position"], path + ".position", anchor.p_w_anchor.z());
    env.anchors.push_back(anchor);
  }

  // Paths.
  const YAML::Node paths = y.Sequence(root["paths"], "paths");
  if (paths.size() == 0) y.Fail(paths, "paths", "expected at least one path");
  std::set<std::string> path_names;
  for (size_t i = 0; i < paths.size(); ++i) {
    const std::string path = StrictYaml::Index("paths", i);
    const YAML::Node node = paths[i];
    y.CheckMap(node, path, {"name", "closed", "waypoints"});
    Path p;
    p.name = y.String(node["name"], path + ".name");
    if (!path_names.insert(p.name).second) {
      y.Fail(node["name"], path + ".name", "duplicate path name '" + p.name + "'");
    }
    p.closed = y.Bool(node["closed"], path + ".closed");
    const YAML::Node waypoints = y.Sequence(node["waypoints"], path + ".waypoints");
    if (waypoints.size() < 2 || (p.closed && waypoints.size() < 3)) {
      y.Fail(waypoints, path + ".waypoints",
             p.closed ? "expected at least 3 waypoints on a closed path"
                      : "expected at least 2 waypoints");
    }
    for (size_t j = 0; j < waypoints.size(); ++j) {
      const std::string wpath = StrictYaml::Index(path + ".waypoints", j);
      const Eigen::Vector2d w = y.Vector<2>(waypoints[j], wpath);
      if (env.RoomAt(w) == nullptr) y.Fail(waypoints[j], wpath, "waypoint outside every room");
      if (!p.waypoints.empty() && (w - p.waypoints.back()).norm() < 0.01) {
        y.Fail(waypoints[j], wpath, "waypoint repeats the previous one");
      }
      p.waypoints.push_back(w);
    }
    if (p.closed && (p.waypoints.front() - p.waypoints.back()).norm() < 0.01) {
      y.Fail(waypoints, path + ".waypoints",
             "closed path: do not repeat the first waypoint at the end");
    }
    env.paths.push_back(p);
  }

  // Practical conditions.
  const YAML::Node practical = root["practical"];
  y.CheckMap(practical, "practical", {"dim_zones", "nlos_moves"});
  const YAML::Node zones = y.Sequence(practical["dim_zones"], "practical.dim_zones");
  std::set<std::string> zone_names;
  for (size_t i = 0; i < zones.size(); ++i) {
    const std::string path = StrictYaml::Index("practical.dim_zones", i);
    const YAML::Node node = zones[i];
    y.CheckMap(node, path, {"name", "min", "max", "lighting"});
    DimZone zone;
    zone.name = y.String(node["name"], path + ".name");
    if (!zone_names.insert(zone.name).second) {
      y.Fail(node["name"], path + ".name", "duplicate dim zone name '" + zone.name + "'");
    }
    ParseBox(y, node, path, &zone.min_xy, &zone.max_xy);
    zone.lighting = y.Unit(node["lighting"], path + ".lighting");
    env.dim_zones.push_back(zone);
  }
  const YAML::Node moves = y.Sequence(practical["nlos_moves"], "practical.nlos_moves");
  std::set<std::string> moved;
  for (size_t i = 0; i < moves.size(); ++i) {
    const std::string path = StrictYaml::Index("practical.nlos_moves", i);
    const YAML::Node node = moves[i];
    y.CheckMap(node, path, {"anchor", "position"});
    AnchorMove move;
    move.anchor = y.String(node["anchor"], path + ".anchor");
    if (anchor_ids.count(move.anchor) == 0) {
      y.Fail(node["anchor"], path + ".anchor", "unknown anchor '" + move.anchor + "'");
    }
    if (!moved.insert(move.anchor).second) {
      y.Fail(node["anchor"], path + ".anchor", "anchor '" + move.anchor + "' moved twice");
    }
    move.p_w_anchor = y.Vector<3>(node["position"], path + ".position");
    check_anchor_z(node["position"], path + ".position", move.p_w_anchor.z());
    env.nlos_moves.push_back(move);
  }
  return env;
}

}  // namespace rovar::sim
