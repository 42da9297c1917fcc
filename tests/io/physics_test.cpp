// The MuJoCo cell (io/world/mujoco_cell.cpp): its model against the URDF,
// a grasp that holds by friction, a release judged by the physics, frames
// with the arm in view. The arm is moved here by a test-only solver on the
// URDF (the product moves it through the PMP); every loop is bounded by
// iterations or by simulated time.

#include <cmath>

#include <catch2/catch.hpp>

#include "io/robot/posture.hpp"
#include "io/vision/camera.hpp"
#include "io/vision/detect.hpp"
#include "io/vision/pose_error.hpp"
#include "io/vision/render.hpp"
#include "io/world/cell_model.hpp"
#include "io/world/mujoco_cell.hpp"
#include "io/world/world.hpp"

using namespace darwin;

namespace {

// The couplings' joints follow their free joints.
Eigen::VectorXd coupled(const io::robot_config& r, Eigen::VectorXd q) {
  for (const auto& c : r.pmp.tool_down) {
    double v = c.offset;
    for (const auto& [j, g] : c.terms)
      v += g * q[j];
    q[c.joint] = v;
  }
  return q;
}

// The direction the fingers close along (the flange's y) in the base
// frame's xy plane, rad.
double closing_angle(const io::robot_config& r, const Eigen::VectorXd& q) {
  const Eigen::Vector3d y = r.chain.forward(q).linear().col(1);
  return std::atan2(y.y(), y.x());
}

// A tool-down posture putting the tool point at `p` (Gauss-Newton on the
// URDF with a numeric Jacobian over the free joints), the fingers closing
// along `closing` (mod pi) by the wrist joint.
Eigen::VectorXd tool_down_at(const io::cell& w, const Eigen::Vector3d& p,
                             Eigen::VectorXd q, double closing) {
  const auto& r = w.robot();
  const double L = w.hand().finger_length_m;
  auto tool = [&](const Eigen::VectorXd& x) {
    const Eigen::Isometry3d f = r.chain.forward(coupled(r, x));
    return Eigen::Vector3d(f.translation() + L * f.linear().col(2));
  };
  std::vector<int> free;
  for (int j = 0; j < q.size(); ++j) {
    bool c = false;
    for (const auto& k : r.pmp.tool_down)
      c = c || k.joint == j;
    if (!c && j != r.pmp.wrist_joint)
      free.push_back(j);
  }
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector3d e = p - tool(q);
    if (e.norm() < 1e-9)
      break;
    Eigen::MatrixXd J(3, static_cast<Eigen::Index>(free.size()));
    for (std::size_t k = 0; k < free.size(); ++k) {
      Eigen::VectorXd d = q;
      d[free[k]] += 1e-6;
      J.col(static_cast<Eigen::Index>(k)) = (tool(d) - tool(q)) / 1e-6;
    }
    const Eigen::VectorXd dq = J.completeOrthogonalDecomposition().solve(e);
    for (std::size_t k = 0; k < free.size(); ++k)
      q[free[k]] += dq[static_cast<Eigen::Index>(k)];
  }
  q = coupled(r, q);
  const int wj = r.pmp.wrist_joint;
  for (int it = 0; it < 3 && wj >= 0; ++it) {
    Eigen::VectorXd d = q;
    d[wj] += 0.1;
    const double a0 = closing_angle(r, q);
    const double slope =
      std::remainder(closing_angle(r, d) - a0, 2 * M_PI) / 0.1;
    // The gripper is symmetric: the nearest of the two turns.
    const double turn = std::remainder(closing - a0, M_PI);
    q[wj] += turn / slope;
  }
  return q;
}

// A straight joint-space move of `seconds`, 100 points.
io::timed_trajectory move(const Eigen::VectorXd& from,
                          const Eigen::VectorXd& to, double seconds) {
  io::timed_trajectory tr;
  for (int k = 0; k <= 100; ++k) {
    const double s = k / 100.0;
    // Smooth in time: zero velocity at both ends.
    const double a = s * s * (3 - 2 * s);
    tr.t.push_back(s * seconds);
    tr.q.push_back(from + a * (to - from));
    tr.qd.push_back((to - from) * (6 * s * (1 - s)) / seconds);
  }
  tr.duration_s = seconds;
  return tr;
}

void go(io::cell& c, const Eigen::Vector3d& p, double closing,
        double seconds = 1.0) {
  const Eigen::VectorXd q0 = c.joints();
  c.run(move(q0, tool_down_at(c, p, q0, closing), seconds), nullptr);
}

double yaw_of(const Eigen::Isometry3d& x) {
  return std::atan2(x.linear()(1, 0), x.linear()(0, 0));
}

Eigen::Vector3d grasp_point(const io::cell& c, const std::string& id) {
  const auto& o = c.object(id);
  return o.pose * c.model(o.kind).grasp;
}

} // namespace

TEST_CASE("physics: the cell's model is the URDF's: FK, limits, mass",
          "[io][physics]") {
  for (const char* scene : {"fuse_box", "icub_table"}) {
    auto w = io::load_scene(scene);
    auto c = io::open_mujoco_cell(w);
    const auto& chain = w.robot().chain;
    INFO(scene);
    // The arm settles where it is told; the physics' flange is the URDF's.
    const Eigen::VectorXd lo = chain.lower_limits(), hi = chain.upper_limits();
    const Eigen::VectorXd rest = w.robot().rest;
    for (int k = 0; k < 3; ++k) {
      Eigen::VectorXd q = rest;
      for (int j = 0; j < q.size(); ++j)
        q[j] = std::clamp(rest[j] + 0.15 * std::sin(3.0 * k + j), lo[j] + 0.05,
                          hi[j] - 0.05);
      c->run(move(c->joints(), q, 0.5), nullptr);
      const Eigen::VectorXd got = c->joints();
      CHECK((got - q).cwiseAbs().maxCoeff() < 1e-5);
      CHECK(
        (c->flange().translation() - chain.forward(got).translation()).norm()
        < 1e-6);
      CHECK((c->flange().linear() - chain.forward(got).linear())
              .cwiseAbs()
              .maxCoeff()
            < 1e-6);
    }
    // A trajectory with a point outside the limits is refused before the
    // arm moves.
    Eigen::VectorXd bad = c->joints();
    bad[0] = hi[0] + 0.1;
    const Eigen::VectorXd before = c->joints();
    CHECK_THROWS_AS(c->run(move(before, bad, 0.2), nullptr), io::world_error);
    CHECK((c->joints() - before).norm() < 1e-3);
  }
  const auto w = io::load_scene("fuse_box");
  const auto b = io::resolved_bodies(w.robot());
  // tx90l's robot.json gives its masses.
  REQUIRE(b.mass_kg.size() == 6);
  CHECK(b.mass_kg[0] == Approx(16.9));
  double objects = 0;
  for (const auto& o : w.objects())
    objects += w.model(o.kind).mass_kg;
  // The base stands in the world: it never moves, so MuJoCo does not count
  // it.
  CHECK(io::compiled_mass_kg(w)
        == Approx(io::modelled_robot_mass(w) - b.base_mass_kg + objects)
             .epsilon(1e-9));
  CHECK(io::modelled_robot_mass(w)
        == Approx(10.7 + 16.9 + 14.4 + 7.0 + 4.5 + 1.2 + 0.3 + 0.8 + 2 * 0.05));
  const auto xml = io::write_cell_mjcf(w);
  CHECK(xml.find("cone=\"elliptic\"") != std::string::npos);
  CHECK(xml.find("name=\"obj/stan#1\"") != std::string::npos);
}

SCENARIO("physics: a grasp holds the fuse by friction through a carry",
         "[io][physics]") {
  auto w = io::load_scene("fuse_box");
  auto c = io::open_mujoco_cell(w);
  const Eigen::Vector3d g = grasp_point(*c, "fuse#1");
  // Across the fuse's thin side (its y).
  const double across = yaw_of(c->object("fuse#1").pose) + M_PI / 2;
  go(*c, g + Eigen::Vector3d{0, 0, 0.06}, across);
  go(*c, g, across, 0.6);
  WHEN("the fingers close on it") {
    const auto r = c->close_gripper();
    THEN("they stop at its width, pushing: current up") {
      CHECK(r.holding);
      CHECK(r.object == "fuse#1");
      CHECK(std::abs(r.opening_m - 0.005) < 0.0005);
      CHECK(r.current_a > 0.5);
    }
    AND_WHEN("the arm lifts and carries it for 10 s") {
      const Eigen::Isometry3d held0 =
        c->tool().inverse() * c->object("fuse#1").pose;
      go(*c, g + Eigen::Vector3d{0, 0, 0.10}, across, 0.8);
      go(*c, g + Eigen::Vector3d{0.05, -0.15, 0.10}, across, 4.0);
      go(*c, g + Eigen::Vector3d{-0.05, 0.0, 0.15}, across + 0.5, 5.2);
      const Eigen::Isometry3d held1 =
        c->tool().inverse() * c->object("fuse#1").pose;
      const double creep = (held1.translation() - held0.translation()).norm();
      INFO("creep " << creep * 1e3 << " mm");
      THEN("it is still held, and crept under 0.5 mm in the fingers") {
        CHECK(c->gripper().holding);
        CHECK(c->object("fuse#1").held_by == "gripper");
        CHECK(creep < 0.0005);
        CHECK(c->time_s() > 10);
      }
      AND_WHEN("it is let go above the table") {
        const auto out = c->open_gripper();
        THEN("it falls and is dropped, not inserted") {
          CHECK(out.what == io::release_outcome::kind::dropped);
          CHECK(out.object == "fuse#1");
          CHECK(c->object("fuse#1").pose.translation().z() < 0.03);
          CHECK_FALSE(c->gripper().holding);
        }
      }
    }
  }
}

SCENARIO("physics: a fuse let go over a hole goes in only when it fits",
         "[io][physics]") {
  auto w = io::load_scene("fuse_box");
  for (double miss : {0.0, 0.003}) {
    auto c = io::open_mujoco_cell(w);
    const Eigen::Vector3d g = grasp_point(*c, "fuse#1");
    const double across = yaw_of(c->object("fuse#1").pose) + M_PI / 2;
    go(*c, g + Eigen::Vector3d{0, 0, 0.06}, across);
    go(*c, g, across, 0.6);
    REQUIRE(c->close_gripper().holding);
    // The fuse's yaw in the fingers decides the hole's turn: measure it.
    const Eigen::Isometry3d held =
      c->tool().inverse() * c->object("fuse#1").pose;
    const auto& stan = c->object("stan#1");
    const Eigen::Vector3d entry = stan.pose * c->model("stan").holes[0];
    // The tool point that puts the fuse's bottom 3 mm above the entry.
    const Eigen::Vector3d bottom_in_tool = held.translation();
    const Eigen::Vector3d tool_goal =
      entry + Eigen::Vector3d{miss, 0, 0.003 + bottom_in_tool.z()};
    // The fingers across the cavity's thin side: the fuse along it.
    const double hole_across = yaw_of(stan.pose) + M_PI / 2;
    go(*c, g + Eigen::Vector3d{0, 0, 0.08}, across);
    go(*c, tool_goal + Eigen::Vector3d{0, 0, 0.05}, hole_across, 1.5);
    go(*c, tool_goal, hole_across, 0.8);
    const auto out = c->open_gripper();
    INFO("miss " << miss * 1e3 << " mm: sideways " << out.sideways_error_m * 1e3
                 << " mm, height " << out.height_m * 1e3 << " mm");
    if (miss == 0) {
      CHECK(out.what == io::release_outcome::kind::inserted);
      CHECK(c->object("fuse#1").held_by == "stan#1");
      CHECK(c->object("fuse#1").hole == 0);
      CHECK(out.height_m < -0.006);
    } else {
      CHECK(out.what == io::release_outcome::kind::dropped);
      CHECK(c->object("fuse#1").hole == -1);
    }
  }
}

TEST_CASE("physics: frames rendered by MuJoCo, the arm in view",
          "[io][physics]") {
  auto w = io::load_scene("fuse_box");
  auto c = io::open_mujoco_cell(w);
  const auto cam = io::load_camera(io::camera_path("carmine"));
  io::render_options o;
  o.noise = false;
  const auto& fuse = c->object("fuse#1");
  const Eigen::Vector3d top = fuse.pose * Eigen::Vector3d{0, 0, 0.018};
  Eigen::Vector2d uv;
  REQUIRE(cam.project(top, uv));
  const int u = static_cast<int>(std::lround(uv.x()));
  const int v = static_cast<int>(std::lround(uv.y()));
  const double z = (cam.base_from_camera.inverse() * top).z();
  auto red = [](const cv::Vec3b& px) {
    return px[2] > 150 && px[1] < 90 && px[0] < 90;
  };
  // At the rest posture the forearm passes under the camera, over the fuse.
  const auto f = c->grab(cam, o);
  REQUIRE(f.colour.cols == cam.width);
  REQUIRE(f.depth.rows == cam.height);
  CHECK_FALSE(red(f.colour.at<cv::Vec3b>(v, u)));
  CHECK(f.depth.at<uint16_t>(v, u) / 1000.0 < z - 0.3);
  // The arm swung aside: the fuse's top is seen where the camera projects
  // it, red, at its depth.
  Eigen::VectorXd q = c->joints();
  q[0] += 1.4;
  c->run(move(c->joints(), q, 1.0), nullptr);
  const auto g = c->grab(cam, o);
  INFO("depth " << g.depth.at<uint16_t>(v, u) << " mm against " << z * 1e3);
  CHECK(red(g.colour.at<cv::Vec3b>(v, u)));
  CHECK(std::abs(g.depth.at<uint16_t>(v, u) / 1000.0 - z) < 0.002);
}

TEST_CASE("physics: vision finds the objects in MuJoCo's frames",
          "[io][physics]") {
  for (unsigned seed : {0u, 3u, 5u}) {
    auto w = io::load_scene(seed == 5 ? "assembly" : "fuse_box", seed);
    auto c = io::open_mujoco_cell(w);
    // Across the table: the arm at rest is in view, behind the objects.
    const auto cam = io::load_camera(io::camera_path("carmine_front"));
    io::render_options o;
    o.seed = seed + 1;
    const auto f = c->grab(cam, o);
    const auto ds = io::detect(f, c->models());
    for (const auto& s : io::score_detections(*c, ds)) {
      INFO("seed " << seed << ": " << s.id << " found " << s.found << ", "
                   << s.error.translation_m * 1e3 << " mm, "
                   << s.error.rotation_deg << " deg");
      CHECK(s.found);
      // An oblique view at about 1 m: the fuse (5 mm wide) within 2 mm and
      // 3 deg (docs/physics.md has the figures), the boxes within 1 mm.
      CHECK(s.error.translation_m < (s.kind == "fuse" ? 0.0025 : 0.0015));
      CHECK(s.error.rotation_deg < 3.5);
    }
  }
}
