// The manual's stories in the MuJoCo cell (darwin.world.engine=mujoco):
// the same observer, memory, PMP, grasp and align as in the kinematic
// cell; the world answers with its own physics (a grasp holds by friction,
// an insertion is where the fuse comes to rest), and vision sees frames
// MuJoCo renders with the arm in view, from across the table.
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/observer.hpp"
#include "actors/observer_helpers.hpp"
#include "actors/services.hpp"
#include "actors/world.hpp"

using namespace darwin;
using darwin::test::node_fixture;
using namespace darwin::test::observer;

namespace {

// The cell's verdict in a goal's step reports ("simulator: inserted ..."),
// the last one; empty when none says it.
std::string verdict_of(const std::vector<goal_progress>& ps) {
  std::string verdict;
  for (const auto& p : ps)
    if (p.kind == progress_kind::step_done
        && p.text.find("simulator: ") != std::string::npos)
      verdict = p.text.substr(p.text.find("simulator: "));
  return verdict;
}

struct physics_story {
  temp_dir dir;
  node_fixture n;
  explicit physics_story(const std::string& memory,
                         const std::string& scene = "fuse_box",
                         const std::string& robot = "tx90l")
    : n(builtin_services(), observer_cell, 3, false, [=](node_context& c) {
      cell(memory, dir.path, scene, robot)(c);
      c.options<world_options>().engine = io::cell_engine::mujoco;
      c.options<vision_options>().camera =
        robot == "rx130b" ? "carmine_front_rx130b" : "carmine_front";
      REQUIRE(choice_named("quit", c.options<observer_options>().explore));
    }) {}

  std::vector<goal_progress> run(const std::string& verb,
                                 const std::string& noun) {
    auto accepted = n.ask<goal_accepted>(n.lookup<observer_actor>("observer"),
                                         user_goal{verb, {noun}}, me(n));
    REQUIRE(accepted);
    std::vector<goal_progress> ps;
    run_goal(n, ps);
    for (const auto& p : ps)
      UNSCOPED_INFO(to_string(p.kind) << " " << p.text);
    return ps;
  }

  Eigen::Vector3d seen(const std::string& id) {
    auto sc = n.ask<scene>(n.lookup<opc_actor>("opc"), scene_atom::value);
    REQUIRE(sc);
    for (const auto& o : sc->objects)
      if (o.object_id == id)
        return {o.X_world_object.p.x, o.X_world_object.p.y,
                o.X_world_object.p.z};
    FAIL("vision does not see " << id);
    return {};
  }

  gripper_state grip() {
    gripper_command c;
    c.action = gripper_action::stop;
    auto g = n.ask<gripper_state>(n.lookup<robot_io_actor>("robot_io"), c);
    REQUIRE(g);
    return *g;
  }
};

} // namespace

SCENARIO("physics: grsp fuse lifts the fuse, held by friction",
         "[observer][story][physics]") {
  physics_story s{"reach_only"};
  const auto ps = s.run("grsp", "fuse");
  CHECK(ps.back().kind == progress_kind::done);
  CHECK(has_step(ps, "grsp fuse", true));
  const auto g = s.grip();
  CHECK(g.holding);
  CHECK(g.width_m > 0.004);
  CHECK(g.width_m < 0.0055);
}

SCENARIO("physics: push stan moves the stand by contact",
         "[observer][story][physics]") {
  physics_story s{"reach_only"};
  const Eigen::Vector3d before = s.seen("stan#1");
  const auto ps = s.run("push", "stan");
  CHECK(ps.back().kind == progress_kind::done);
  // The fingers pushed it along the table: it moved, and stayed on it.
  const Eigen::Vector3d after = s.seen("stan#1");
  CAPTURE(before.transpose(), after.transpose());
  CHECK((after - before).head<2>().norm() > 0.01);
  CHECK(std::abs(after.z() - before.z()) < 0.005);
}

SCENARIO("physics: rea fuse reaches over the fuse with the arm in view",
         "[observer][story][physics]") {
  physics_story s{"reach_only"};
  const auto ps = s.run("rea", "fuse");
  CHECK(ps.back().kind == progress_kind::done);
  CHECK(has_step(ps, "rea", true));
  // A reach grasps nothing; the fuse is still where vision saw it.
  CHECK_FALSE(s.grip().holding);
  CHECK(s.seen("fuse#1").z() < 0.005);
}

SCENARIO("physics: asm comf inserts the fuse, as the physics judges it",
         "[observer][story][physics]") {
  // The manual's 5.1 in the physics cell: memory's plan (pnp, ali, int);
  // align sees the held fuse between the fingers and the stand's hole in
  // MuJoCo's frames; the fuse is let go 5 mm into the cavity's chamfered
  // entry and comes to rest in it (1.0 mm clearance: 0.5 mm a side) or not.
  physics_story s{"fuse_box"};
  const auto ps = s.run("asm", "comf");
  REQUIRE(ps.back().kind == progress_kind::done);
  CHECK(has_step(ps, "pnp fuse stan", true));
  CHECK(has_step(ps, "ali fuse stan", true));
  // The cell's verdict, in the step's report: where the physics left the
  // fuse (its tip on the cavity's floor, 12 mm below the entry).
  const auto verdict = verdict_of(ps);
  CAPTURE(verdict);
  CHECK_THAT(verdict, Catch::StartsWith("simulator: inserted stan#1"));
  CHECK_THAT(verdict, Catch::Contains("mm below the entry"));
  // Let go: the hand holds nothing.
  CHECK_FALSE(s.grip().holding);
}

SCENARIO("physics: rx130b: asm comf inserts the fuse",
         "[observer][story][physics]") {
  // The same in the RX130B's cell, seen by the front camera across its
  // table (config/cameras/carmine_front_rx130b.json).
  physics_story s{"fuse_box", "rx130b_cell", "rx130b"};
  const auto ps = s.run("asm", "comf");
  REQUIRE(ps.back().kind == progress_kind::done);
  const auto verdict = verdict_of(ps);
  CAPTURE(verdict);
  CHECK_THAT(verdict, Catch::StartsWith("simulator: inserted stan#1"));
  CHECK_FALSE(s.grip().holding);
}
