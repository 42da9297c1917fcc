/// @file
/// What the live view publishes, from the services' messages
/// (actors/view.hpp): Foxglove's SceneUpdate and FrameTransforms, the goal,
/// the services.

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "actors/cell_messages.hpp"
#include "actors/view.hpp"

namespace darwin::view_detail {

using json = nlohmann::json;

namespace {

json xyz(double x, double y, double z) {
  return {{"x", x}, {"y", y}, {"z", z}};
}
json xyz(const vec3& v) {
  return xyz(v.x, v.y, v.z);
}

json pose_json(const vec3& p, const Eigen::Quaterniond& q) {
  return {
    {"position", xyz(p)},
    {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}

json pose_json(const pose6d& p) {
  return pose_json(p.p, Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz));
}

json colour(double r, double g, double b, double a = 1) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}

Eigen::Vector3d eig(const vec3& v) {
  return {v.x, v.y, v.z};
}
vec3 v3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

json entity(const std::string& id, int64_t ns) {
  return {{"timestamp", stamp_json(ns)},
          {"frame_id", "base"},
          {"id", id},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}},
          {"frame_locked", false},
          {"metadata", json::array()},
          {"arrows", json::array()},
          {"cubes", json::array()},
          {"spheres", json::array()},
          {"cylinders", json::array()},
          {"lines", json::array()},
          {"triangles", json::array()},
          {"texts", json::array()},
          {"models", json::array()}};
}

json cube(const pose6d& pose, const vec3& size, const json& c) {
  return {{"pose", pose_json(pose)}, {"size", xyz(size)}, {"color", c}};
}

// A box's twelve edges (a line list) in its own frame, centred.
json wire_box(const vec3& size) {
  json pts = json::array();
  const double hx = size.x / 2, hy = size.y / 2, hz = size.z / 2;
  auto corner = [&](int i) {
    return xyz(i & 1 ? hx : -hx, i & 2 ? hy : -hy, i & 4 ? hz : -hz);
  };
  for (int i = 0; i < 8; ++i)
    for (int bit : {1, 2, 4})
      if (!(i & bit)) {
        pts.push_back(corner(i));
        pts.push_back(corner(i | bit));
      }
  return pts;
}

// The pose of a box whose frame sits at its footprint's centre, as a pose
// at its middle (Foxglove's cubes are centred).
pose6d centred(const pose6d& footprint, double height) {
  const Eigen::Isometry3d x = from_pose(footprint);
  pose6d out = footprint;
  out.p = v3(x * Eigen::Vector3d(0, 0, height / 2));
  return out;
}

} // namespace

json stamp_json(int64_t ns) {
  return {{"sec", ns / 1000000000}, {"nsec", ns % 1000000000}};
}

json scene_update(const cell_snapshot& s, const std::vector<capsule>& links,
                  const std::vector<object_pose>* seen) {
  const int64_t ns = s.stamp_ns;
  json entities = json::array();
  // The table top.
  {
    auto e = entity("table", ns);
    const vec3 mid{(s.table_min.x + s.table_max.x) / 2,
                   (s.table_min.y + s.table_max.y) / 2, s.table_z - 0.01};
    e["cubes"].push_back(
      cube({mid, 1, 0, 0, 0},
           {s.table_max.x - s.table_min.x, s.table_max.y - s.table_min.y, 0.02},
           colour(0.69, 0.59, 0.43)));
    entities.push_back(std::move(e));
  }
  // The arm: a cylinder per link and a ball at each joint.
  {
    auto e = entity("robot", ns);
    for (const auto& l : links) {
      const Eigen::Vector3d a = eig(l.from), b = eig(l.to);
      const double len = (b - a).norm();
      e["spheres"].push_back(
        {{"pose", pose_json(l.from, Eigen::Quaterniond::Identity())},
         {"size", xyz(2 * l.radius, 2 * l.radius, 2 * l.radius)},
         {"color", colour(0.93, 0.55, 0.15)}});
      if (len < 1e-6)
        continue;
      const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(
        Eigen::Vector3d::UnitZ(), (b - a) / len);
      e["cylinders"].push_back({{"pose", pose_json(v3((a + b) / 2), q)},
                                {"size", xyz(2 * l.radius, 2 * l.radius, len)},
                                {"bottom_scale", 1},
                                {"top_scale", 1},
                                {"color", colour(0.93, 0.55, 0.15)}});
    }
    // The gripper: two fingers across the tool's y, open as it reads.
    const Eigen::Isometry3d tool = from_pose(s.tool);
    const Eigen::Quaterniond qt(tool.linear());
    for (int side : {1, -1}) {
      const Eigen::Vector3d c =
        tool * Eigen::Vector3d(0, side * (s.gripper_m / 2 + 0.004), -0.02);
      e["cubes"].push_back({{"pose", pose_json(v3(c), qt)},
                            {"size", xyz(0.018, 0.008, 0.05)},
                            {"color", colour(0.2, 0.2, 0.2)}});
    }
    entities.push_back(std::move(e));
  }
  // The objects where the world has them.
  for (const auto& o : s.objects) {
    auto e = entity("object/" + o.id, ns);
    e["cubes"].push_back(
      cube(centred(o.pose, o.size.z), o.size,
           colour(o.colour.x / 255, o.colour.y / 255, o.colour.z / 255)));
    e["metadata"].push_back({{"key", "held_by"}, {"value", o.held_by}});
    e["metadata"].push_back({{"key", "kind"}, {"value", o.kind}});
    entities.push_back(std::move(e));
  }
  // What vision estimated: a wire box of the same kind's size.
  if (seen) {
    for (const auto& v : *seen) {
      vec3 size{0.03, 0.03, 0.03};
      for (const auto& o : s.objects)
        if (o.kind == v.object_class)
          size = o.size;
      auto e = entity("seen/" + v.object_id, ns);
      const pose6d c = centred(v.X_world_object, size.z);
      e["lines"].push_back({{"type", 2},
                            {"pose", pose_json(c)},
                            {"thickness", 2},
                            {"scale_invariant", true},
                            {"points", wire_box(size)},
                            {"color", colour(0.1, 0.8, 1.0)},
                            {"colors", json::array()},
                            {"indices", json::array()}});
      e["texts"].push_back({{"pose", pose_json(c)},
                            {"billboard", true},
                            {"font_size", 12},
                            {"scale_invariant", true},
                            {"color", colour(0.1, 0.8, 1.0)},
                            {"text", v.object_id}});
      entities.push_back(std::move(e));
    }
  }
  // The camera's frustum, 0.3 m deep.
  if (s.camera_fx > 0) {
    auto e = entity("camera", ns);
    const double d = 0.3, w = s.camera_width / (2 * s.camera_fx) * d,
                 h = s.camera_height / (2 * s.camera_fy) * d;
    json pts = json::array();
    const json apex = xyz(0, 0, 0);
    const json c[4] = {xyz(-w, -h, d), xyz(w, -h, d), xyz(w, h, d),
                       xyz(-w, h, d)};
    for (int i = 0; i < 4; ++i) {
      pts.push_back(apex);
      pts.push_back(c[i]);
      pts.push_back(c[i]);
      pts.push_back(c[(i + 1) % 4]);
    }
    e["lines"].push_back({{"type", 2},
                          {"pose", pose_json(s.camera_pose)},
                          {"thickness", 1.5},
                          {"scale_invariant", true},
                          {"points", pts},
                          {"color", colour(0.9, 0.9, 0.3)},
                          {"colors", json::array()},
                          {"indices", json::array()}});
    entities.push_back(std::move(e));
  }
  return {{"deletions", json::array()}, {"entities", std::move(entities)}};
}

json frame_transforms(const cell_snapshot& s) {
  json tfs = json::array();
  auto tf = [&](const std::string& child, const pose6d& p) {
    tfs.push_back(
      {{"timestamp", stamp_json(s.stamp_ns)},
       {"parent_frame_id", "base"},
       {"child_frame_id", child},
       {"translation", xyz(p.p)},
       {"rotation", {{"x", p.qx}, {"y", p.qy}, {"z", p.qz}, {"w", p.qw}}}});
  };
  tf("tool", s.tool);
  if (s.camera_fx > 0)
    tf("camera", s.camera_pose);
  for (const auto& o : s.objects)
    tf(o.id, o.pose);
  return {{"transforms", std::move(tfs)}};
}

json services_json(const node_report& r) {
  json out = json::array();
  for (const auto& c : r.children)
    out.push_back(
      {{"node", r.node},
       {"name", c.name},
       {"state", c.escalated ? "escalated" : (c.alive ? "up" : "restarting")},
       {"restarts", c.restarts},
       {"last_failure", c.last_failure}});
  return {{"node", r.node}, {"services", std::move(out)}};
}

json peers_json(const std::vector<peer_status>& peers) {
  json out = json::array();
  for (const auto& p : peers)
    out.push_back({{"node", p.node},
                   {"address", p.host + ":" + std::to_string(p.port)},
                   {"state", p.state},
                   {"services", p.services},
                   {"losses", p.losses},
                   {"reason", p.reason}});
  return out;
}

} // namespace darwin::view_detail
