#include "io/world/cell_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "io/world/world.hpp"

namespace darwin::io {

namespace {

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", std::abs(x) < 1e-15 ? 0.0 : x);
  return b;
}

std::string vec(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

std::string quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

std::string pose(const Eigen::Isometry3d& x) {
  return "pos=\"" + vec(x.translation()) + "\" quat=\"" + quat(x.linear())
         + "\"";
}

std::string rgba(const Eigen::Vector3d& rgb) {
  return num(rgb.x() / 255) + " " + num(rgb.y() / 255) + " "
         + num(rgb.z() / 255) + " 1";
}

// Where link i's capsule ends: the next joint's origin (or the flange).
Eigen::Vector3d link_end(const serial_chain& c, std::size_t i) {
  if (i + 1 < c.dof())
    return c.joints()[i + 1].X_prev_joint.translation();
  return c.tip_offset().translation();
}

// The contact classes: the robot's geoms (type 2) touch the world's
// (table, objects: type 1), never each other.
constexpr const char* robot_contact = "contype=\"2\" conaffinity=\"1\"";
constexpr const char* world_contact = "contype=\"1\" conaffinity=\"3\"";

void write_box(std::ostringstream& x, const Eigen::Vector3d& centre,
               const Eigen::Vector3d& half, const std::string& extra) {
  x << "<geom type=\"box\" pos=\"" << vec(centre) << "\" size=\"" << vec(half)
    << "\" " << extra << "/>\n";
}

// The chamfer a holder's cavities `depth` deep get.
double chamfer_of(const physics_options& o, double depth) {
  return std::clamp(o.chamfer_m, 0.0, depth / 3);
}

// One layer of a holder between heights z0 and z1, cut into boxes around
// its cavities of footprint `cavity` (a grid of the cavities' edges, runs
// along x merged).
void write_layer(std::ostringstream& x, const object_model& m,
                 const Eigen::Vector2d& cavity, double z0, double z1,
                 const std::string& extra) {
  if (z1 - z0 < 1e-9)
    return;
  const Eigen::Vector3d half = m.size / 2;
  std::set<double> xs{-half.x(), half.x()}, ys{-half.y(), half.y()};
  for (const auto& h : m.holes) {
    for (double s : {-1.0, 1.0}) {
      xs.insert(std::clamp(h.x() + s * cavity.x() / 2, -half.x(), half.x()));
      ys.insert(std::clamp(h.y() + s * cavity.y() / 2, -half.y(), half.y()));
    }
  }
  const std::vector<double> gx(xs.begin(), xs.end()), gy(ys.begin(), ys.end());
  auto in_hole = [&](double px, double py) {
    for (const auto& h : m.holes)
      if (std::abs(px - h.x()) < cavity.x() / 2
          && std::abs(py - h.y()) < cavity.y() / 2)
        return true;
    return false;
  };
  const double zc = (z0 + z1) / 2;
  for (std::size_t j = 0; j + 1 < gy.size(); ++j) {
    const double y0 = gy[j], y1 = gy[j + 1];
    if (y1 - y0 < 1e-9)
      continue;
    std::size_t i = 0;
    while (i + 1 < gx.size()) {
      if (in_hole((gx[i] + gx[i + 1]) / 2, (y0 + y1) / 2)) {
        ++i;
        continue;
      }
      std::size_t k = i + 1;
      while (k + 1 < gx.size()
             && !in_hole((gx[k] + gx[k + 1]) / 2, (y0 + y1) / 2))
        ++k;
      const double x0 = gx[i], x1 = gx[k];
      if (x1 - x0 > 1e-9)
        write_box(x, {(x0 + x1) / 2, (y0 + y1) / 2, zc},
                  {(x1 - x0) / 2, (y1 - y0) / 2, (z1 - z0) / 2}, extra);
      i = k;
    }
  }
}

// A holder's geoms in its frame: a solid below its cavities, the walls
// around them, and at each entry a 45-degree chamfer o.chamfer_m wide: the
// top layer's cavity wider by it on each side, the slope a square prism
// turned 45 degrees along each edge (its upper inner face the slope, the
// rest inside the walls).
void write_holder(std::ostringstream& x, const object_model& m,
                  const Eigen::Vector3d& cavity, const physics_options& o,
                  const std::string& extra) {
  const Eigen::Vector3d half = m.size / 2;
  const double depth = std::min(cavity.z(), m.size.z() * 0.9);
  const double floor_z = m.size.z() - depth;
  const double top = m.size.z();
  const double c = chamfer_of(o, depth);
  const std::string slope = extra + " mass=\"0\"";
  write_box(x, {0, 0, floor_z / 2}, {half.x(), half.y(), floor_z / 2}, extra);
  const Eigen::Vector2d hole = cavity.head<2>();
  write_layer(x, m, hole, floor_z, top - c, extra);
  if (c <= 0)
    return;
  write_layer(x, m, hole + Eigen::Vector2d::Constant(2 * c), top - c, top,
              extra);
  const double h = c / std::sqrt(2.0);
  for (const auto& e : m.holes)
    for (int a = 0; a < 2; ++a)
      for (double side : {-1.0, 1.0}) {
        // The edge at side * cavity/2 along axis a, running along the other.
        Eigen::Vector3d centre{e.x(), e.y(), top - c};
        centre[a] += side * (hole[a] / 2 + c);
        Eigen::Vector3d size{h, h, h};
        size[1 - a] = hole[1 - a] / 2 + c;
        x << "<geom type=\"box\" pos=\"" << vec(centre) << "\" size=\""
          << vec(size) << "\" axisangle=\"" << (a == 0 ? "0 1 0 " : "1 0 0 ")
          << num(M_PI / 4) << "\" " << slope << "/>\n";
      }
}

} // namespace

robot_bodies resolved_bodies(const robot_config& r) {
  robot_bodies b = r.bodies;
  const auto& c = r.chain;
  const std::size_t n = c.dof();
  if (b.radius_m.size() != n) {
    b.radius_m.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      b.radius_m[i] = link_end(c, i).norm() > 1e-6
                        ? std::clamp(0.16 * link_end(c, i).norm(), 0.012, 0.1)
                        : 0;
    // A link without length: its neighbour's radius.
    for (std::size_t i = 0; i < n; ++i)
      if (b.radius_m[i] == 0)
        for (std::size_t d = 1; d < n && b.radius_m[i] == 0; ++d) {
          if (i >= d && b.radius_m[i - d] > 0)
            b.radius_m[i] = b.radius_m[i - d];
          else if (i + d < n && b.radius_m[i + d] > 0)
            b.radius_m[i] = b.radius_m[i + d];
        }
    for (auto& x : b.radius_m)
      if (x == 0)
        x = 0.03;
  }
  if (b.mass_kg.size() != n) {
    b.mass_kg.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const double rr = b.radius_m[i], len = link_end(c, i).norm();
      const double v = M_PI * rr * rr * len + 4.0 / 3.0 * M_PI * rr * rr * rr;
      b.mass_kg[i] = 1200.0 * v;
    }
    if (b.source.empty())
      b.source = "estimated: capsules at 1200 kg/m^3";
  }
  return b;
}

Eigen::Vector3d hole_cavity(const world& w, const physics_options& o) {
  const object_model* part = nullptr;
  for (const auto& [k, m] : w.models())
    if (m.holes.empty()
        && (part == nullptr || m.size.prod() < part->size.prod()))
      part = &m;
  if (part == nullptr)
    return {0.02 + o.clearance_m, 0.006 + o.clearance_m, 0.012};
  return {part->size.x() + o.clearance_m, part->size.y() + o.clearance_m,
          part->insert_depth};
}

double modelled_robot_mass(const world& w) {
  const auto b = resolved_bodies(w.robot());
  double m = b.base_mass_kg;
  for (double x : b.mass_kg)
    m += x;
  const hand_masses h;
  return m + h.palm_kg + 2 * h.finger_kg;
}

std::string write_cell_mjcf(const world& w, const physics_options& o) {
  const auto& r = w.robot();
  const auto& c = r.chain;
  const auto b = resolved_bodies(r);
  const auto& hand = w.hand();
  const auto& table = w.table();
  const hand_masses hm;
  std::ostringstream x;
  x << "<mujoco model=\"darwin cell: " << r.name << "\">\n"
    << "<compiler angle=\"radian\" inertiafromgeom=\"true\"/>\n"
    << "<option timestep=\"" << num(o.timestep_s)
    << "\" gravity=\"0 0 -9.81\" cone=\"elliptic\" impratio=\""
    << num(o.impratio) << "\" noslip_iterations=\"" << o.noslip_iterations
    << "\"/>\n"
    << "<size nconmax=\"400\" njmax=\"1200\"/>\n"
    << "<statistic extent=\"2\" center=\"0.6 0 0.3\"/>\n"
    << "<visual><global offwidth=\"640\" offheight=\"480\"/>"
       "<map znear=\"0.01\" zfar=\"50\"/>"
       "<quality shadowsize=\"0\"/>"
       "<headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.3 0.3 0.3\" "
       "specular=\"0 0 0\"/></visual>\n"
    << "<default><geom solref=\"0.002 1\" solimp=\"0.99 0.999 0.0005\" "
       "condim=\"4\" friction=\"0.8 0.005 0.0001\"/></default>\n"
    << "<worldbody>\n"
    << "<light directional=\"true\" pos=\"0.3 0.2 3\" dir=\"-0.3 -0.2 -1\" "
       "diffuse=\"0.65 0.65 0.65\" specular=\"0 0 0\" castshadow=\"false\"/>\n"
    << "<camera name=\"view\" pos=\"0 0 2\" fovy=\"45\"/>\n";
  // The table: a slab whose top is the table plane.
  const Eigen::Vector2d mid = (table.min_xy + table.max_xy) / 2;
  const Eigen::Vector2d half_xy = (table.max_xy - table.min_xy) / 2;
  write_box(x, {mid.x(), mid.y(), table.z_m - 0.02},
            {half_xy.x(), half_xy.y(), 0.02},
            std::string("name=\"table\" rgba=\"") + rgba({175, 150, 110})
              + "\" " + world_contact);
  // The arm: one body per joint, nested, each with its capsule.
  for (std::size_t i = 0; i < c.dof(); ++i) {
    const auto& j = c.joints()[i];
    x << "<body name=\"arm/" << i << "\" " << pose(j.X_prev_joint) << ">\n"
      << "<joint name=\"" << j.name << "\" type=\""
      << (j.kind == chain_joint::revolute ? "hinge" : "slide") << "\" axis=\""
      << vec(j.axis) << "\" limited=\"true\" range=\"" << num(j.lower) << " "
      << num(j.upper) << "\"/>\n";
    const Eigen::Vector3d end = link_end(c, i);
    const std::string common = std::string("mass=\"") + num(b.mass_kg[i])
                               + "\" rgba=\"0.93 0.55 0.15 1\" "
                               + robot_contact;
    if (end.norm() > 1e-6)
      x << "<geom type=\"capsule\" fromto=\"0 0 0 " << vec(end) << "\" size=\""
        << num(b.radius_m[i]) << "\" " << common << "/>\n";
    else
      x << "<geom type=\"sphere\" size=\"" << num(b.radius_m[i]) << "\" "
        << common << "/>\n";
  }
  // The flange and the gripper: a palm, two fingers on slide joints along
  // the flange's y, their pads around the tool point.
  const double L = hand.finger_length_m;
  const pad_geometry pads = pads_of(hand);
  const double pad_top = pads.top_m, pad_bottom = pads.bottom_m;
  const double pad_t = pads.thickness_m, pad_w = pads.width_m;
  x << "<body name=\"flange\" " << pose(c.tip_offset()) << ">\n"
    << "<site name=\"tool\" pos=\"0 0 " << num(L) << "\" size=\"0.002\"/>\n";
  if (L >= 0.06)
    write_box(x, {0, 0, 0.02}, {0.03, 0.05, 0.02},
              std::string("mass=\"") + num(hm.palm_kg)
                + "\" rgba=\"0.3 0.3 0.32 1\" " + robot_contact);
  else
    x << "<geom type=\"sphere\" size=\"0.01\" mass=\"" << num(hm.palm_kg)
      << "\" contype=\"0\" conaffinity=\"0\" rgba=\"0.3 0.3 0.32 1\"/>\n";
  for (int side : {1, -1}) {
    const char* name = side > 0 ? "finger/l" : "finger/r";
    x << "<body name=\"" << name << "\">\n"
      << "<joint name=\"" << name << "\" type=\"slide\" axis=\"0 " << side
      << " 0\" limited=\"true\" range=\"0 " << num(hand.max_opening_m / 2)
      << "\" damping=\"60\" armature=\"0.1\"/>\n";
    // The pad (the only part of a finger that touches) and its beam.
    write_box(x, {0, side * pad_t / 2, (pad_top + pad_bottom) / 2},
              {pad_w / 2, pad_t / 2, (pad_bottom - pad_top) / 2},
              std::string("name=\"pad/") + (side > 0 ? "l" : "r") + "\" mass=\""
                + num(hm.finger_kg) + "\" friction=\"1.2 0.01 0.0001\" "
                + "rgba=\"" + num(pads.grey) + " " + num(pads.grey) + " "
                + num(pads.grey) + " 1\" " + robot_contact);
    if (L >= 0.06)
      write_box(x, {0, side * pad_t / 2, (0.04 + pad_top) / 2},
                {0.006, pad_t / 2 * 0.8, (pad_top - 0.04) / 2},
                "mass=\"0\" contype=\"0\" conaffinity=\"0\" "
                "rgba=\"0.25 0.25 0.27 1\"");
    x << "</body>\n";
  }
  x << "</body>\n";
  for (std::size_t i = 0; i < c.dof(); ++i)
    x << "</body>\n";
  // The objects: free bodies, frames at their footprint's centre.
  const Eigen::Vector3d cavity = hole_cavity(w, o);
  for (const auto& ob : w.objects()) {
    const auto& m = w.model(ob.kind);
    x << "<body name=\"obj/" << ob.id << "\" " << pose(ob.pose) << ">\n"
      << "<freejoint/>\n";
    // Each geom's mass: the model's, spread by volume (inertia follows).
    double volume = m.size.prod();
    if (!m.holes.empty()) {
      // The cavities, their top layer wider by the chamfer (the chamfer's
      // slopes are massless).
      const double depth = std::min(cavity.z(), m.size.z() * 0.9);
      const double ch = chamfer_of(o, depth);
      volume -= static_cast<double>(m.holes.size())
                * (cavity.x() * cavity.y() * (depth - ch)
                   + (cavity.x() + 2 * ch) * (cavity.y() + 2 * ch) * ch);
    }
    const std::string extra = std::string("density=\"")
                              + num(m.mass_kg / volume) + "\" friction=\""
                              + num(m.friction) + " 0.005 0.0001\" rgba=\""
                              + rgba(m.colour) + "\" " + world_contact;
    if (m.holes.empty())
      write_box(x, {0, 0, m.size.z() / 2}, m.size / 2, extra);
    else
      write_holder(x, m, cavity, o, extra);
    x << "</body>\n";
  }
  x << "</worldbody>\n<actuator>\n";
  for (const auto& j : c.joints())
    x << "<motor name=\"" << j.name << "\" joint=\"" << j.name
      << "\" gear=\"1\"/>\n";
  const double kp = o.grip_force_n / 0.002;
  for (const char* f : {"finger/l", "finger/r"})
    x << "<position name=\"" << f << "\" joint=\"" << f << "\" kp=\"" << num(kp)
      << "\" forcelimited=\"true\" forcerange=\"" << num(-o.grip_force_n) << " "
      << num(o.grip_force_n) << "\"/>\n";
  // The fingers move together (one motor and a rack, as the parallel
  // grippers of these arms): a part closed on is centred between the pads,
  // where two free fingers left it wherever the first one pushed it
  // (0.35 mm off across, measured, against the table's friction).
  x << "</actuator>\n<equality><joint joint1=\"finger/l\" "
       "joint2=\"finger/r\" polycoef=\"0 1 0 0 0\" solref=\"0.004 1\"/>"
       "</equality>\n</mujoco>\n";
  return x.str();
}

} // namespace darwin::io
