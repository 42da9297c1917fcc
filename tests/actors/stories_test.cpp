// The manual's section 5.2 stories at the observer of a whole cell, on
// CAF's test scheduler: each goal reaches its end state (judged on the
// simulator's truth and on what vision sees after), a search for an object
// that is not there fails with its body state and replans with it, and a
// goal past its deadline fails with that reason; the "physics:" ones run
// in the MuJoCo cell. Their console scripts are in examples/05_goals.sh.
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/observer.hpp"
#include "actors/observer_helpers.hpp"
#include "actors/services.hpp"
#include "actors/world.hpp"
#include "io/robot/robot_config.hpp"
#include "io/trace/trace_sink.hpp"
#include "io/world/world.hpp"

using namespace darwin;
using darwin::test::node_fixture;
using namespace darwin::test::observer;

namespace {

// The whole fuse-box world (fuse, stand, fuse box, composite fuse box).
constexpr const char* world = "assembly";

struct story {
  temp_dir dir;
  node_fixture n;
  explicit story(const std::string& memory, const std::string& scene = world,
                 bool trace = false, std::string explore = "help",
                 io::cell_engine engine = io::cell_engine::kinematic)
    : n(builtin_services(), observer_cell, 3, trace, [=](node_context& c) {
      cell(memory, dir.path, scene)(c);
      REQUIRE(choice_named(explore, c.options<observer_options>().explore));
      // In the physics cell the camera across the table sees past the arm.
      c.options<world_options>().engine = engine;
      if (engine == io::cell_engine::mujoco)
        c.options<vision_options>().camera = "carmine_front";
    }) {}

  // The goal, run to its end; its progress in order.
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

  // Where vision (through the OPC) sees `id` now.
  Eigen::Vector3d seen(const std::string& id) {
    auto s = n.ask<scene>(n.lookup<opc_actor>("opc"), scene_atom::value);
    REQUIRE(s);
    for (const auto& o : s->objects)
      if (o.object_id == id)
        return {o.X_world_object.p.x, o.X_world_object.p.y,
                o.X_world_object.p.z};
    FAIL("vision does not see " << id);
    return {};
  }

  // The TX90L's tool point, from its joints and the URDF's kinematics.
  Eigen::Vector3d tool() {
    auto s = n.ask<joint_state>(n.lookup<robot_io_actor>("robot_io"),
                                state_atom::value);
    REQUIRE(s);
    static const auto robot = io::load_robot("tx90l");
    return robot.chain
      .forward(Eigen::Map<const Eigen::VectorXd>(
        s->q.data(), static_cast<Eigen::Index>(s->q.size())))
      .translation();
  }
};

// The simulator's truth at the start, only to judge.
Eigen::Vector3d truth(const std::string& id) {
  return io::load_scene(world, 3).object(id).pose.translation();
}

constexpr auto kinematic = io::cell_engine::kinematic;
constexpr auto mujoco = io::cell_engine::mujoco;

void reaches(const std::string& noun, const std::string& id,
             io::cell_engine engine = kinematic) {
  story s{"reach_only", world, false, "help", engine};
  const auto ps = s.run("rea", noun);
  CHECK(ps.back().kind == progress_kind::done);
  CHECK(has_step(ps, "fin", true));
  CHECK(has_step(ps, "rea", true));
  // The fingertips end 10 cm above the object (the observer's approach),
  // so the flange, the TX90L's tool point, a finger length (0.15 m) higher.
  const Eigen::Vector3d d = s.tool() - truth(id);
  CAPTURE(d.transpose());
  CHECK(d.head<2>().norm() < 0.01);
  CHECK(d.z() > 0.23);
  CHECK(d.z() < 0.27);
}

void pushes(const std::string& noun, const std::string& id,
            io::cell_engine engine = kinematic) {
  story s{"reach_only", world, false, "help", engine};
  const Eigen::Vector3d before = s.seen(id);
  const auto ps = s.run("push", noun);
  CHECK(ps.back().kind == progress_kind::done);
  CHECK(has_step(ps, "push " + noun, true));
  // It moved on the table, and stayed on it.
  const Eigen::Vector3d after = s.seen(id);
  CAPTURE(before.transpose(), after.transpose());
  CHECK((after - before).head<2>().norm() > 0.01);
  CHECK(std::abs(after.z() - before.z()) < 0.005);
}

} // namespace

SCENARIO("manual 5.2: rea fuse reaches the fuse", "[observer][story]") {
  reaches("fuse", "fuse#1");
}

SCENARIO("manual 5.2: rea stan reaches the stand", "[observer][story]") {
  reaches("stan", "stan#1");
}

SCENARIO("manual 5.2: rea comf reaches the fuse box", "[observer][story]") {
  reaches("comf", "comf#1");
}

SCENARIO("manual 5.2: grsp fuse lifts the fuse", "[observer][story]") {
  story s{"reach_only"};
  const auto ps = s.run("grsp", "fuse");
  CHECK(ps.back().kind == progress_kind::done);
  CHECK(has_step(ps, "grsp fuse", true));
  CHECK(s.seen("fuse#1").z() > 0.04); // in the gripper, lifted
}

SCENARIO("manual 5.2: push stan moves the stand", "[observer][story]") {
  pushes("stan", "stan#1");
}

SCENARIO("manual 5.2: push comf moves the fuse box", "[observer][story]") {
  pushes("comf", "comf#1");
}

// The same in the physics cell (MuJoCo: the arm moved by its actuators, a
// push by contact, vision on rendered frames with the arm in view).
SCENARIO("physics: manual 5.2: rea stan reaches the stand",
         "[observer][story][physics]") {
  reaches("stan", "stan#1", mujoco);
}

SCENARIO("physics: manual 5.2: rea comf reaches the fuse box",
         "[observer][story][physics]") {
  reaches("comf", "comf#1", mujoco);
}

SCENARIO("physics: manual 5.2: push comf moves the fuse box by contact",
         "[observer][story][physics]") {
  pushes("comf", "comf#1", mujoco);
}

SCENARIO("physics: manual 5.2: vision on rendered frames finds no fuse box "
         "where there is none, and the search fails",
         "[observer][story][physics]") {
  story s{"reach_only", "fuse_box", false, "quit", mujoco};
  const auto ps = s.run("rea", "comf");
  CHECK(has_step(ps, "fin", false));
  REQUIRE(ps.back().kind == progress_kind::failed);
  CHECK_THAT(ps.back().text,
             Catch::StartsWith("no relevant memory after fin failed"));
  // A last request: the test's actor takes the late timeouts of its
  // earlier requests (LeakSanitizer, as in the kinematic story).
  CHECK(s.n.ask<service_info>(s.n.lookup<observer_actor>("observer"),
                              ping_atom::value));
}

SCENARIO("manual 5.2: an object missing from the scene fails the search "
         "with its body state, and the reach-only memory has no other plan",
         "[observer][story]") {
  GIVEN("the fuse-box cell, which has no fuse box, and the reach-only "
        "memory") {
    story s{"reach_only", "fuse_box", true, "quit"}; // no asking for help
    WHEN("the user types rea comf") {
      const auto ps = s.run("rea", "comf");
      THEN("the search fails with the search_fail state, memory is asked "
           "again with it, and the goal ends with no relevant memory") {
        bool search_failed = false;
        for (const auto& p : ps)
          if (p.kind == progress_kind::step_done && !p.ok
              && p.text.rfind("fin", 0) == 0)
            search_failed = p.body == std::vector<uint16_t>{20, 21, 22};
        CHECK(search_failed);
        REQUIRE(ps.back().kind == progress_kind::failed);
        CHECK_THAT(ps.back().text,
                   Catch::StartsWith("no relevant memory after fin failed"));
        // The memory received the body state: a second plan request in
        // the trace carries it.
        s.n.ctx->sink->flush();
        std::vector<std::string> asked;
        for (const auto& r : io::read_trace(s.n.trace_path))
          if (r.type == "darwin::plan_request"
              && r.receiver.rfind("memory~", 0) == 0) // the service itself
            asked.push_back(r.content);
        for (const auto& c : asked)
          UNSCOPED_INFO(c);
        REQUIRE(asked.size() == 2);
        int with_body = 0;
        for (const auto& c : asked)
          with_body += c.find("20, 21, 22") != std::string::npos;
        CHECK(with_body == 1);
        // A last request: the test's actor takes the late timeouts the
        // idle runs fired for its earlier requests, which would otherwise
        // stay in its mailbox past the node (LeakSanitizer).
        CHECK(s.n.ask<service_info>(s.n.lookup<observer_actor>("observer"),
                                    ping_atom::value));
      }
    }
  }
}

SCENARIO("a search that does not see its object takes the arm to its rest "
         "posture and looks again before it fails",
         "[observer][story]") {
  story s{"reach_only", world, false, "quit"};
  GIVEN("the arm over the stand, and no fuse in the cell") {
    REQUIRE(s.run("rea", "stan").back().kind == progress_kind::done);
    auto removed = s.n.ask<std::string>(s.n.lookup<world_actor>("world"),
                                        remove_atom::value, "fuse#1");
    REQUIRE(removed);
    WHEN("the user types rea fuse") {
      const auto ps = s.run("rea", "fuse");
      THEN("the arm went to its rest posture to look again; the search "
           "still fails") {
        CHECK(has_step(ps, "fin", false));
        CHECK(ps.back().kind == progress_kind::failed);
        auto q = s.n.ask<joint_state>(s.n.lookup<robot_io_actor>("robot_io"),
                                      state_atom::value);
        REQUIRE(q);
        static const auto robot = io::load_robot("tx90l");
        REQUIRE(q->q.size() == std::size_t(robot.rest.size()));
        for (std::size_t j = 0; j < q->q.size(); ++j)
          CHECK(
            q->q[j]
            == Approx(robot.rest[static_cast<Eigen::Index>(j)]).margin(1e-3));
      }
    }
  }
}

SCENARIO("observer: a goal past its deadline fails with that reason",
         "[observer][story]") {
  story s{"fuse_box", "fuse_box"};
  auto observer = s.n.lookup<observer_actor>("observer");
  // Sent without running the node (ask would run the goal to its end).
  s.n.self->request(observer, std::chrono::seconds(1),
                    user_goal{"asm", {"comf"}}, me(s.n));
  std::vector<goal_progress> ps;
  // Part of the way (the pick-and-place has started), then the deadline.
  run_goal(s.n, ps, [&](std::size_t) {
    return !ps.empty() && ps.back().kind == progress_kind::step_started;
  });
  REQUIRE_FALSE(ps.empty());
  CHECK(ps.front().kind == progress_kind::accepted);
  caf::anon_send(observer, deadline_atom::value, ps.front().goal);
  run_goal(s.n, ps);
  REQUIRE(ps.back().kind == progress_kind::failed);
  CHECK_THAT(ps.back().text, Catch::StartsWith("the goal's deadline passed"));
  // The observer takes the next goal: the late replies of the first were
  // dropped.
  auto next =
    s.n.ask<goal_accepted>(observer, user_goal{"rea", {"stan"}}, me(s.n));
  CHECK(next);
}
