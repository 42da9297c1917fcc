#include "io/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "io/files/atomic_file.hpp"
#include "io/robot/posture.hpp"
#include "io/robot/servo.hpp"
#include "io/units.hpp"
#include "io/vision/render.hpp"

namespace darwin::io {

using json = nlohmann::json;

namespace {

Eigen::Isometry3d on_table(double x, double y, double z, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d{x, y, z};
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix();
  return p;
}

Eigen::Vector3d vec3(const json& j, const std::string& what) {
  auto v = j.get<std::vector<double>>();
  if (v.size() != 3)
    throw std::invalid_argument(what + " takes 3 numbers");
  return {v[0], v[1], v[2]};
}

Eigen::Vector2d vec2(const json& j, const std::string& what) {
  auto v = j.get<std::vector<double>>();
  if (v.size() != 2)
    throw std::invalid_argument(what + " takes 2 numbers");
  return {v[0], v[1]};
}

// A scene document's table (defaults: the industrial cell's).
table_model table_of(const json& doc) {
  table_model table;
  if (!doc.contains("table"))
    return table;
  const auto& t = doc.at("table");
  table.z_m = t.value("z_m", table.z_m);
  if (t.contains("min_xy_m"))
    table.min_xy = vec2(t.at("min_xy_m"), "table: min_xy_m");
  if (t.contains("max_xy_m"))
    table.max_xy = vec2(t.at("max_xy_m"), "table: max_xy_m");
  if ((table.max_xy.array() <= table.min_xy.array()).any())
    throw std::invalid_argument("table: max_xy_m must exceed min_xy_m");
  return table;
}

json read_scene(const std::string& path) {
  try {
    return json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw std::runtime_error("scene '" + path + "': not valid JSON (" + e.what()
                             + ")");
  }
}

} // namespace

world::world(robot_config robot, std::map<std::string, object_model> models,
             insertion_tolerance tol, hand_model hand, table_model table)
  : robot_(std::move(robot))
  , models_(std::move(models))
  , tol_(tol)
  , q_(robot_.rest)
  , opening_(hand.max_opening_m)
  , hand_(std::move(hand))
  , table_(std::move(table)) {
  if (!(hand_.finger_length_m >= 0))
    throw world_error("the finger length must be >= 0 m");
  if (!(hand_.max_opening_m > 0))
    throw world_error("the hand's opening must be > 0 m");
  if (hand_.joints.size() != hand_.closed_rad.size())
    throw world_error("the hand has " + std::to_string(hand_.joints.size())
                      + " finger joints but "
                      + std::to_string(hand_.closed_rad.size())
                      + " closed angles");
}

void world::set_joints(const Eigen::VectorXd& q) {
  if (q.size() != static_cast<Eigen::Index>(robot_.chain.dof()))
    throw world_error("robot " + robot_.name + " has "
                      + std::to_string(robot_.chain.dof()) + " joints, not "
                      + std::to_string(q.size()));
  if (!robot_.chain.within_limits(q))
    throw world_error("joint values outside the URDF limits of " + robot_.name);
  const Eigen::Vector3d before = tool().translation();
  q_ = q;
  carry();
  sweep(before, tool().translation());
}

Eigen::Isometry3d world::flange() const {
  return robot_.chain.forward(q_);
}

pad_geometry pads_of(const hand_model& hand) {
  // A long hand (the TX90L's 15 cm fingers) has 4 cm pads ending 5 mm past
  // the tool point; a short one, 4 cm around it.
  const double L = hand.finger_length_m;
  pad_geometry p;
  p.top_m = L >= 0.06 ? L - 0.035 : L - 0.02;
  p.bottom_m = L >= 0.06 ? L + 0.005 : L + 0.02;
  return p;
}

Eigen::Isometry3d world::tool() const {
  Eigen::Isometry3d t = flange();
  t.translation() += hand_.finger_length_m * t.linear().col(2);
  return t;
}

void world::sweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector2d step = (to - from).head<2>();
  if (step.norm() < 1e-9)
    return;
  for (auto& o : objects_) {
    if (!o.held_by.empty())
      continue;
    const auto& m = model(o.kind);
    // The fingertips (a finger_radius_m ball) against the object's box.
    const Eigen::Vector3d p = o.pose.inverse() * to;
    const Eigen::Vector3d half = m.size / 2;
    if (p.z() > m.size.z() || p.z() < -finger_radius_m)
      continue;
    if (std::abs(p.x()) > half.x() + finger_radius_m
        || std::abs(p.y()) > half.y() + finger_radius_m)
      continue;
    // Inside: the object slides with the fingers (moved, not rotated).
    const Eigen::Vector3d d{step.x(), step.y(), 0};
    o.pose.translation() += d;
    for (auto& x : objects_)
      if (x.held_by == o.id)
        x.pose.translation() += d;
  }
}

void world::carry() {
  if (held_.empty())
    return;
  auto& o = mutable_object(held_);
  o.pose = tool() * tool_to_held_;
  // Fuses inserted in a held object move with it.
  for (auto& x : objects_)
    if (x.held_by == o.id && x.hole >= 0) {
      const auto& m = model(o.kind);
      Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
      p.translation() = m.holes[static_cast<std::size_t>(x.hole)]
                        - Eigen::Vector3d{0, 0, model(x.kind).insert_depth};
      x.pose = o.pose * p;
    }
}

void world::add_object(const std::string& id, const std::string& kind,
                       const Eigen::Isometry3d& pose) {
  model(kind);
  for (const auto& o : objects_)
    if (o.id == id)
      throw world_error("object '" + id + "' is already in the cell");
  objects_.push_back({id, kind, pose, "", -1});
}

void world::remove_object(const std::string& id) {
  const auto& o = object(id);
  if (o.held_by == "gripper")
    throw world_error("'" + id + "' is in the gripper: release it first");
  for (const auto& x : objects_)
    if (x.held_by == id)
      throw world_error("'" + id + "' holds '" + x.id + "': remove it first");
  objects_.erase(
    std::find_if(objects_.begin(), objects_.end(),
                 [&](const world_object& x) { return x.id == id; }));
}

std::string world::put_object(const std::string& kind, double x, double y,
                              double yaw) {
  const auto& m = model(kind);
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw))
    throw world_error("put " + kind + ": the place must be finite numbers");
  if (x < table_.min_xy.x() || x > table_.max_xy.x() || y < table_.min_xy.y()
      || y > table_.max_xy.y())
    throw world_error(
      "put " + kind + ": (" + std::to_string(x * 1e3).substr(0, 7) + ", "
      + std::to_string(y * 1e3).substr(0, 7) + ") mm is off the table");
  // Footprints as circles around their frames: a conservative overlap test.
  const double r = 0.5 * m.size.head<2>().norm();
  for (const auto& o : objects_) {
    const double ro = 0.5 * model(o.kind).size.head<2>().norm();
    const Eigen::Vector2d d =
      o.pose.translation().head<2>() - Eigen::Vector2d{x, y};
    if (o.held_by.empty() && d.norm() < r + ro)
      throw world_error("put " + kind + ": the place meets '" + o.id + "' ("
                        + std::to_string(d.norm() * 1e3).substr(0, 5)
                        + " mm between their centres)");
  }
  std::string id;
  for (int n = 1;; ++n) {
    id = kind + "#" + std::to_string(n);
    if (std::none_of(objects_.begin(), objects_.end(),
                     [&](const world_object& o) { return o.id == id; }))
      break;
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d{x, y, table_.z_m};
  pose.linear() =
    Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  add_object(id, kind, pose);
  return id;
}

const world_object& world::object(const std::string& id) const {
  for (const auto& o : objects_)
    if (o.id == id)
      return o;
  throw world_error("no object '" + id + "' in the cell");
}

world_object& world::mutable_object(const std::string& id) {
  return const_cast<world_object&>(object(id));
}

const object_model& world::model(const std::string& kind) const {
  auto i = models_.find(kind);
  if (i == models_.end())
    throw world_error("no object model '" + kind + "'");
  return i->second;
}

Eigen::Vector3d world::point(const world_object& o,
                             const Eigen::Vector3d& p) const {
  return o.pose * p;
}

gripper_reading world::gripper() const {
  gripper_reading g;
  g.opening_m = opening_;
  g.holding = !held_.empty();
  g.object = held_;
  // Stall current while squeezing an object, a trickle otherwise.
  g.current_a = g.holding ? hand_.holding_current_a : hand_.empty_current_a;
  // Every finger joint as far along towards closed as the opening allows.
  const double closure =
    std::clamp(1.0 - opening_ / hand_.max_opening_m, 0.0, 1.0);
  for (double c : hand_.closed_rad)
    g.joints_rad.push_back(closure * c);
  return g;
}

gripper_reading world::close_gripper() {
  if (held_.empty()) {
    const Eigen::Vector3d tip = tool().translation();
    const world_object* best = nullptr;
    double best_d = grasp_radius_m;
    for (const auto& o : objects_) {
      if (!o.held_by.empty())
        continue;
      const auto& m = model(o.kind);
      const double width = std::min(m.size.x(), m.size.y());
      if (width > hand_.max_opening_m)
        continue;
      const double d = (point(o, m.grasp) - tip).norm();
      if (d <= best_d) {
        best_d = d;
        best = &o;
      }
    }
    if (best != nullptr && grasp_slip_ > 0
        && std::uniform_real_distribution<double>(0, 1)(fault_rng_)
             < grasp_slip_) {
      ++slips_; // it slips out of the fingers: they close on nothing
      best = nullptr;
    }
    if (best != nullptr) {
      held_ = best->id;
      auto& o = mutable_object(held_);
      o.held_by = "gripper";
      tool_to_held_ = tool().inverse() * o.pose;
      // The two fingers close together (one motor, a rack): they centre
      // what they squeeze along their closing direction, the tool's y.
      if (hand_.kind == "two_finger")
        tool_to_held_.translation().y() = 0;
      o.pose = tool() * tool_to_held_;
      const auto& m = model(o.kind);
      opening_ = std::min(m.size.x(), m.size.y());
      return gripper();
    }
  }
  if (held_.empty())
    opening_ = 0;
  return gripper();
}

void world::set_faults(const faults& f) {
  if (!(f.grasp_slip >= 0 && f.grasp_slip <= 1))
    throw world_error("the grasp slip must be a probability from 0 to 1, not "
                      + std::to_string(f.grasp_slip));
  for (const auto& id : f.missing)
    remove_object(id);
  faults_ = f;
  grasp_slip_ = f.grasp_slip;
  fault_rng_.seed(f.seed);
  slips_ = 0;
  for (const auto& id : f.out_of_reach) {
    const world_object o = object(id);
    if (!o.held_by.empty() || o.hole >= 0)
      throw world_error("'" + id + "' cannot be moved out of reach: it is "
                        + (o.hole >= 0 ? "inserted" : "held"));
    // The far edge: the task box's face farther from the base along x.
    const double lo = robot_.workspace_min.x(), hi = robot_.workspace_max.x();
    const double past =
      0.005 + 0.02 * std::uniform_real_distribution<double>(0, 1)(fault_rng_);
    const double x = std::abs(hi) >= std::abs(lo) ? hi + past : lo - past;
    const Eigen::Matrix3d r = o.pose.linear();
    const double yaw = std::atan2(r(1, 0), r(0, 0));
    remove_object(id);
    const auto again = put_object(o.kind, x, o.pose.translation().y(), yaw);
    if (again != id)
      throw world_error("'" + id + "' moved out of reach came back as '" + again
                        + "'");
  }
}

release_outcome world::open_gripper() {
  release_outcome out;
  opening_ = hand_.max_opening_m;
  last_release_ = out;
  if (held_.empty())
    return out;
  auto& o = mutable_object(held_);
  held_.clear();
  o.held_by.clear();
  out.object = o.id;
  const auto& m = model(o.kind);
  nearest_hole(*this, o, true, out);
  const bool fits =
    !out.holder.empty() && out.sideways_error_m <= tol_.sideways_m
    && out.height_m >= -m.insert_depth && out.height_m <= tol_.approach_m
    && out.angle_rad <= tol_.angle_rad && m.holes.empty();
  if (fits) {
    const auto& h = object(out.holder);
    o.held_by = h.id;
    o.hole = out.hole;
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translation() = model(h.kind).holes[static_cast<std::size_t>(out.hole)]
                      - Eigen::Vector3d{0, 0, m.insert_depth};
    // The hole guides the fuse: it ends on the hole's axis, yaw kept.
    const double yaw =
      std::atan2(o.pose.linear()(1, 0), o.pose.linear()(0, 0))
      - std::atan2(h.pose.linear()(1, 0), h.pose.linear()(0, 0));
    p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix();
    o.pose = h.pose * p;
    out.what = release_outcome::kind::inserted;
    last_release_ = out;
    return out;
  }
  // Dropped: it lands upright on the table below, yaw kept.
  const double yaw = std::atan2(o.pose.linear()(1, 0), o.pose.linear()(0, 0));
  o.pose = on_table(o.pose.translation().x(), o.pose.translation().y(),
                    table_.z_m, yaw);
  out.what = release_outcome::kind::dropped;
  last_release_ = out;
  return out;
}

void nearest_hole(const cell& c, const world_object& part, bool free_only,
                  release_outcome& out) {
  // The part's tip is the centre of its bottom face; its axis is its z.
  const Eigen::Vector3d tip = part.pose.translation();
  const Eigen::Vector3d axis = part.pose.linear().col(2);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& h : c.objects()) {
    if (h.id == part.id)
      continue;
    const auto& hm = c.model(h.kind);
    for (std::size_t k = 0; k < hm.holes.size(); ++k) {
      bool taken = false;
      for (const auto& x : c.objects())
        taken = taken
                || (x.id != part.id && x.held_by == h.id
                    && x.hole == static_cast<int>(k));
      if (free_only && taken)
        continue;
      const Eigen::Vector3d entry = h.pose * hm.holes[k];
      const Eigen::Vector3d hole_axis = h.pose.linear().col(2);
      const Eigen::Vector3d d = tip - entry;
      const double height = d.dot(hole_axis);
      const double side = (d - height * hole_axis).norm();
      if (side >= best)
        continue;
      best = side;
      out.holder = h.id;
      out.hole = static_cast<int>(k);
      out.sideways_error_m = side;
      out.height_m = height;
      out.angle_rad = std::acos(std::clamp(axis.dot(hole_axis), -1.0, 1.0));
    }
  }
}

struct world::motion {
  motion(world& w, const timed_trajectory& t)
    : tr(t)
    , s(w) {}
  timed_trajectory tr;
  servo s;
  std::size_t next = 0; ///< the next point to command
  double clock = 0;     ///< the servo's time already on the cell's clock
};

void world::begin(const timed_trajectory& tr) {
  motion_ = std::make_shared<motion>(*this, tr);
  motion_->clock = tr.t.empty() ? 0.0 : tr.t.front();
  max_track_ = 0;
}

bool world::advance(double until_s) {
  if (!motion_)
    return true;
  auto& m = *motion_;
  auto account = [&] {
    if (m.next == 0)
      return; // nothing commanded yet
    time_s_ += m.s.time() - m.clock;
    m.clock = m.s.time();
    max_track_ = m.s.max_tracking_rad();
  };
  try {
    for (; m.next < m.tr.t.size() && m.tr.t[m.next] <= until_s + 1e-12;
         ++m.next)
      m.s.command(m.tr.t[m.next], m.tr.q[m.next]);
  } catch (const world_error&) {
    account();
    motion_.reset();
    throw;
  }
  const bool over = m.next == m.tr.t.size();
  if (over)
    m.s.settle();
  account();
  if (over)
    motion_.reset();
  return over;
}

void world::halt() {
  motion_.reset();
}

rgbd_frame world::grab(const camera& c, const render_options& o) const {
  return render(*this, c, o);
}

void world::push(const std::string& id, const Eigen::Vector2d& d) {
  auto& o = mutable_object(id);
  if (o.held_by == "gripper")
    throw world_error("'" + id + "' is in the gripper: it cannot be pushed");
  if (!o.held_by.empty())
    throw world_error("'" + id + "' is inserted in '" + o.held_by + "': push '"
                      + o.held_by + "' instead");
  const Eigen::Vector3d step{d.x(), d.y(), 0};
  o.pose.translation() += step;
  for (auto& x : objects_)
    if (x.held_by == id)
      x.pose.translation() += step;
}

std::map<std::string, object_model>
load_object_models(const std::string& path) {
  std::map<std::string, object_model> out;
  try {
    auto doc = json::parse(read_file(path));
    for (const auto& [kind, j] : doc.at("models").items()) {
      object_model m;
      m.kind = kind;
      m.size = vec3(j.at("size_m"), kind + ": size_m");
      m.colour = vec3(j.at("colour"), kind + ": colour");
      m.symmetric = j.value("symmetric", false);
      if (j.contains("grasp_m"))
        m.grasp = vec3(j.at("grasp_m"), kind + ": grasp_m");
      else
        m.grasp = {0, 0, m.size.z() / 2};
      for (const auto& h : j.value("holes_m", json::array()))
        m.holes.push_back(vec3(h, kind + ": holes_m"));
      m.insert_depth = j.value("insert_depth_m", m.insert_depth);
      m.speed = j.value("speed", m.speed);
      m.mass_kg = j.value("mass_kg", 1200.0 * m.size.prod());
      m.friction = j.value("friction", m.friction);
      if (!(m.mass_kg > 0) || !(m.friction > 0))
        throw std::invalid_argument(kind
                                    + ": mass_kg and friction must be "
                                      "positive");
      if (!(m.speed > 0 && m.speed <= 1))
        throw std::invalid_argument(kind + ": speed must be in (0, 1]");
      if ((m.size.array() <= 0).any())
        throw std::invalid_argument(kind + ": sizes must be positive");
      out[kind] = m;
    }
  } catch (const json::exception& e) {
    throw std::runtime_error("object models '" + path + "': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("object models '" + path + "': " + e.what());
  }
  return out;
}

std::string scene_path(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos
      || name_or_path.find(".json") != std::string::npos)
    return name_or_path;
  return config_directory() + "/scenes/" + name_or_path + ".json";
}

world load_scene(const std::string& name_or_path, unsigned seed) {
  const auto path = scene_path(name_or_path);
  const json doc = read_scene(path);
  try {
    auto dir = std::filesystem::path(path).parent_path();
    auto models =
      load_object_models((dir / doc.value("models", "objects.json")).string());
    insertion_tolerance tol;
    if (doc.contains("insertion")) {
      const auto& t = doc.at("insertion");
      tol.sideways_m = t.value("sideways_m", tol.sideways_m);
      tol.approach_m = t.value("approach_m", tol.approach_m);
      tol.angle_rad = t.value("angle_deg", tol.angle_rad / deg) * deg;
    }
    hand_model hand;
    if (doc.contains("gripper")) {
      const auto& g = doc.at("gripper");
      hand.kind = g.value("kind", hand.kind);
      if (hand.kind != "two_finger" && hand.kind != "icub_hand")
        throw std::invalid_argument("gripper kind '" + hand.kind
                                    + "' is neither two_finger nor icub_hand");
      hand.finger_length_m = g.value("finger_length_m", 0.0);
      hand.max_opening_m = g.value("max_opening_m", hand.max_opening_m);
      hand.holding_current_a =
        g.value("holding_current_a", hand.holding_current_a);
      hand.empty_current_a = g.value("empty_current_a", hand.empty_current_a);
      hand.joints = g.value("joints", hand.joints);
      for (double a : g.value("closed_deg", std::vector<double>{}))
        hand.closed_rad.push_back(a * deg);
    }
    const table_model table = table_of(doc);
    world w(load_robot(doc.at("robot").get<std::string>()), models, tol, hand,
            table);
    std::mt19937 rng(seed);
    double xy = 0, yaw_deg = 0;
    if (seed != 0 && doc.contains("perturb")) {
      xy = doc.at("perturb").value("xy_m", 0.0);
      yaw_deg = doc.at("perturb").value("yaw_deg", 0.0);
    }
    std::uniform_real_distribution<double> u(-1, 1);
    for (const auto& o : doc.at("objects")) {
      auto at = vec3(o.at("xyz_m"), "xyz_m");
      const double yaw = (o.value("yaw_deg", 0.0) + yaw_deg * u(rng)) * deg;
      const double dx = xy * u(rng), dy = xy * u(rng);
      w.add_object(o.at("id").get<std::string>(),
                   o.at("kind").get<std::string>(),
                   on_table(at.x() + dx, at.y() + dy, at.z(), yaw));
    }
    return w;
  } catch (const json::exception& e) {
    throw std::runtime_error("scene '" + path + "': " + e.what());
  } catch (const world_error& e) {
    throw std::runtime_error("scene '" + path + "': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("scene '" + path + "': " + e.what());
  }
}

table_model load_table(const std::string& name_or_path) {
  const auto path = scene_path(name_or_path);
  const json doc = read_scene(path);
  try {
    return table_of(doc);
  } catch (const std::exception& e) {
    throw std::runtime_error("scene '" + path + "': " + e.what());
  }
}

std::string scene_robot(const std::string& name_or_path) {
  const auto path = scene_path(name_or_path);
  const json doc = read_scene(path);
  if (!doc.contains("robot") || !doc["robot"].is_string())
    throw std::runtime_error("scene '" + path + "': needs \"robot\": NAME");
  return doc["robot"].get<std::string>();
}

} // namespace darwin::io
