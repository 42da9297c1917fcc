// The MuJoCo cell (io/world/mujoco_cell.cpp): its model against the URDF,
// a grasp that holds by friction, a release judged by the physics, frames
// with the arm in view. The arm is moved here by a test-only solver on the
// URDF (the product moves it through the PMP); every loop is bounded by
// iterations or by simulated time.

#include <cmath>

#include <catch2/catch.hpp>

#include "io/physics_helpers.hpp"
#include "io/robot/posture.hpp"
#include "io/vision/camera.hpp"
#include "io/vision/detect.hpp"
#include "io/vision/held_part.hpp"
#include "io/vision/pose_error.hpp"
#include "io/vision/render.hpp"
#include "io/world/cell_model.hpp"
#include "io/world/mujoco_cell.hpp"
#include "io/world/world.hpp"

using namespace darwin;

using namespace darwin::test::physics;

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

namespace {

// The same scene in the physics cell and in the kinematic one.
std::vector<std::unique_ptr<io::cell>> both_cells(const io::world& w) {
  std::vector<std::unique_ptr<io::cell>> cells;
  cells.push_back(io::open_mujoco_cell(w));
  cells.push_back(std::make_unique<io::world>(w));
  return cells;
}

} // namespace

TEST_CASE("physics and kinematic cells: a motion halted between two parts "
          "stops where the arm is",
          "[io][physics]") {
  for (auto& c : both_cells(io::load_scene("fuse_box"))) {
    INFO(io::name_of(c->engine()));
    const Eigen::VectorXd from = c->joints();
    Eigen::VectorXd to = from;
    to[0] += 0.8;
    c->begin(move(from, to, 2.0));
    CHECK(c->moving());
    // 0.5 s of 2 s: the smooth path has turned joint 1 by a sixth.
    CHECK_FALSE(c->advance(0.5));
    const double at = c->joints()[0] - from[0];
    CHECK(at > 0.05);
    CHECK(at < 0.3);
    c->halt();
    CHECK_FALSE(c->moving());
    const Eigen::VectorXd rest = c->joints();
    // It rests near where the halt found it (the physics' arm brakes from
    // its speed), far from the goal; a later advance moves nothing.
    CHECK(std::abs(rest[0] - from[0] - at) < 0.05);
    CHECK(c->advance(2.0));
    CHECK((c->joints() - rest).norm() < 1e-6);
    // The whole path afterwards reaches its end.
    c->run(move(rest, to, 1.0), nullptr);
    CHECK(c->joints()[0] == Approx(to[0]).margin(1e-4));
  }
}

TEST_CASE("physics and kinematic cells: the two fingers centre what they "
          "close on along their closing direction",
          "[io][physics]") {
  // Align relies on it: across the fingers the held part is where the
  // tool point is, whatever vision makes of its thin side.
  for (auto& c : both_cells(io::load_scene("fuse_box"))) {
    INFO(io::name_of(c->engine()));
    const double across = yaw_of(c->object("fuse#1").pose) + M_PI / 2;
    const Eigen::Vector3d closing{std::cos(across), std::sin(across), 0};
    // The fingers come down 1.5 mm aside the fuse's middle, across it.
    const Eigen::Vector3d at = grasp_point(*c, "fuse#1") + 0.0015 * closing;
    go(*c, at + Eigen::Vector3d{0, 0, 0.06}, across);
    go(*c, at, across, 0.6);
    const auto fuse_across = [&] {
      return closing.dot(c->object("fuse#1").pose.translation()
                         - c->tool().translation());
    };
    CHECK(fuse_across() == Approx(-0.0015).margin(0.0002));
    REQUIRE(c->close_gripper().holding);
    INFO("across the fingers " << fuse_across() * 1e3 << " mm");
    CHECK(std::abs(fuse_across()) < 0.0002);
    // Lifted, it stays there.
    go(*c, at + Eigen::Vector3d{0, 0, 0.05}, across, 0.8);
    CHECK(c->gripper().holding);
    CHECK(std::abs(fuse_across()) < 0.0002);
  }
}

SCENARIO("physics: a grasp holds the fuse by friction through a carry",
         "[io][physics]") {
  auto w = io::load_scene("fuse_box");
  auto c = io::open_mujoco_cell(w);
  const Eigen::Vector3d g = grasp_point(*c, "fuse#1");
  const double across = down_across(*c, "fuse#1");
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
    const double across = down_across(*c, "fuse#1");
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

TEST_CASE("physics: the iCub's cell seen from across its table: vision "
          "finds the fuse and the stand past the arm",
          "[io][physics]") {
  // icub_table looks straight down, where the physics cell's arm hides
  // the table; icub_front looks back at it from the table's far side.
  for (unsigned seed : {0u, 3u}) {
    auto c = io::open_mujoco_cell(io::load_scene("icub_table", seed));
    const auto cam = io::load_camera(io::camera_path("icub_front"));
    io::render_options o;
    o.seed = seed + 1;
    io::detect_options d;
    d.table_z = c->table().z_m; // 6 cm below the iCub's root
    const auto ds = io::detect(c->grab(cam, o), c->models(), d);
    const auto scored = io::score_detections(*c, ds);
    CHECK(scored.size() == 2);
    for (const auto& s : scored) {
      INFO("seed " << seed << ": " << s.id << " found " << s.found << ", "
                   << s.error.translation_m * 1e3 << " mm, "
                   << s.error.rotation_deg << " deg");
      CHECK(s.found);
      // Measured: the fuse 0.9-1.7 mm, the stand 0.5 mm.
      CHECK(s.error.translation_m < (s.kind == "fuse" ? 0.003 : 0.0015));
    }
  }
}

TEST_CASE("physics: the held fuse's tip from the faces vision sees",
          "[io][physics]") {
  const auto cam = io::load_camera(io::camera_path("carmine_front"));
  std::vector<double> side_mm, table_side_mm, pads_across_mm;
  for (unsigned seed = 0; seed < 6; ++seed) {
    auto w = io::load_scene("fuse_box", seed);
    auto c = io::open_mujoco_cell(w);
    const Eigen::Vector3d g = grasp_point(*c, "fuse#1");
    const double across = down_across(*c, "fuse#1");
    REQUIRE(c->close_gripper().holding);
    const auto& stan = c->object("stan#1");
    const Eigen::Vector3d entry = stan.pose * c->model("stan").holes[0];
    // Turned along the hole, as align turns it, 6 mm above the entry.
    go(*c, entry + Eigen::Vector3d{0, 0, 0.006 + 0.012},
       yaw_of(stan.pose) + M_PI / 2, 1.5);
    io::render_options o;
    o.seed = seed + 1;
    const auto f = c->grab(cam, o);
    const auto& m = c->model("fuse");
    const Eigen::Vector3d truth = c->object("fuse#1").pose.translation();
    // What align knows: the fuse along the hole, below the tool point by
    // its grasp height; the body model 3 mm off.
    const Eigen::Matrix3d R =
      Eigen::AngleAxisd(yaw_of(stan.pose), Eigen::Vector3d::UnitZ()).matrix();
    const Eigen::Vector3d predicted = c->tool().translation()
                                      - Eigen::Vector3d{0, 0, m.grasp.z()}
                                      + Eigen::Vector3d{0.002, -0.002, 0.001};
    const auto e = io::locate_held_part(f, m, R, predicted);
    INFO("seed " << seed << ": " << e.points << " points, " << e.face_axes
                 << " faces; " << e.why);
    REQUIRE(e.found);
    CHECK_FALSE(e.grip_found); // not asked to look for the pads
    const Eigen::Vector3d d = e.tip - truth;
    side_mm.push_back(d.head<2>().norm() * 1e3);
    // With the pads, as align asks: across the fingers from them.
    const auto pads = io::pads_of(c->hand());
    io::grip_view grip;
    grip.across_m = c->gripper().opening_m + 2 * pads.thickness_m;
    grip.along_m = pads.width_m;
    grip.low_m = m.grasp.z() + c->hand().finger_length_m - pads.bottom_m;
    grip.high_m = m.grasp.z() + c->hand().finger_length_m - pads.top_m;
    grip.grey = pads.grey;
    const auto eg = io::locate_held_part(f, m, R, predicted, {}, grip);
    REQUIRE(eg.found);
    const Eigen::Vector3d closing = R.col(1);
    const double across_mm = std::abs(closing.dot(e.tip - truth)) * 1e3;
    const double grip_across_mm = std::abs(closing.dot(eg.tip - truth)) * 1e3;
    UNSCOPED_INFO("seed " << seed << ": across " << across_mm
                          << " mm from the part, " << grip_across_mm
                          << " mm from the pads (" << eg.grip_points
                          << " points, found " << eg.grip_found << ")");
    CHECK(eg.grip_found);
    pads_across_mm.push_back(grip_across_mm);
    // The table-top pipeline on the same frame, for comparison.
    double best = 1e9;
    for (const auto& x : io::detect(f, c->models()))
      if (x.kind == "fuse" && x.has_pose)
        best = std::min(best, (x.pose.translation() - truth).head<2>().norm());
    table_side_mm.push_back(best * 1e3);
    UNSCOPED_INFO("seed " << seed << ": held-part fit " << side_mm.back()
                          << " mm sideways (z " << d.z() * 1e3
                          << " mm), detect " << table_side_mm.back() << " mm; "
                          << e.points << " points, " << e.face_axes
                          << " faces, " << e.extent_axes << " extents");
    // Measured (holes with a 1 mm chamfer, fingers moving together):
    // 0.24-1.16 mm sideways, median 0.54, where the table-top pipeline was
    // 1.7-7.6 mm off; the bottom 0.6-5.4 mm high (its edge pixels drop
    // out: align takes the height from the body model, and one frame's
    // sideways fit is +-0.5 mm: it takes the median of three).
    CHECK(side_mm.back() < 1.3);
    CHECK(std::abs(d.z()) < 0.006);
  }
  std::sort(side_mm.begin(), side_mm.end());
  CHECK(side_mm[side_mm.size() / 2] < 0.6);
  // Across the fingers the pads pin it better than its thin side between
  // them: measured 0.26-0.41 mm (0.15-1.14 from the part's own faces).
  for (double x : pads_across_mm)
    CHECK(x < 0.6);
}
