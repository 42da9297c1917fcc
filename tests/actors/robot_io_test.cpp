#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/services.hpp"
#include "io/robot/robot_config.hpp"

using namespace darwin;
using darwin::test::node_fixture;

namespace {

joint_trajectory path(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  joint_trajectory tr;
  for (int k = 0; k <= 100; ++k) {
    Eigen::VectorXd q = a + (b - a) * (k / 100.0);
    tr.points.push_back(
      {0, std::vector<double>(q.data(), q.data() + q.size())});
  }
  return tr;
}

} // namespace

SCENARIO("robot_io moves the simulated arm through posture control",
         "[actors][robot_io]") {
  auto robot = io::load_robot("tx90l");
  const Eigen::VectorXd rest = robot.rest;
  Eigen::VectorXd goal = rest;
  goal[0] += 0.6;
  GIVEN("a node with the world and robot_io") {
    node_fixture f{builtin_services(), {"world", "robot_io"}};
    auto io_ = f.lookup<robot_io_actor>("robot_io");
    WHEN("a path from the rest posture is sent") {
      auto end = f.ask<joint_state>(io_, path(rest, goal));
      THEN("the arm ends at its last point, at rest") {
        REQUIRE(end);
        REQUIRE(end->q.size() == 6);
        for (int i = 0; i < 6; ++i)
          CHECK(end->q[static_cast<std::size_t>(i)] == Approx(goal[i]));
        // The servo lags the commanded points on the way, then settles.
        CHECK(end->max_tracking_error_rad > 1e-4);
        CHECK(end->max_tracking_error_rad < 0.05);
        auto now = f.ask<joint_state>(io_, state_atom::value);
        REQUIRE(now);
        CHECK(now->q == end->q);
      }
    }
    WHEN("a path leaves the joint limits") {
      Eigen::VectorXd bad = rest;
      bad[1] = 10;
      auto r = f.ask<joint_state>(io_, path(rest, bad));
      THEN("posture control refuses it and the arm does not move") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::invalid_argument));
        CHECK_THAT(describe(r.error()), Catch::Contains("joint-limit guard"));
        auto now = f.ask<joint_state>(io_, state_atom::value);
        REQUIRE(now);
        CHECK(now->q[1] == Approx(rest[1]));
      }
    }
    WHEN("a stop follows a trajectory at once") {
      auto moving =
        f.self->request(io_, std::chrono::seconds(1), path(rest, goal));
      auto stop =
        f.self->request(io_, std::chrono::seconds(1), stop_atom::value);
      f.run();
      caf::expected<joint_state> moved = caf::sec::request_timeout;
      caf::expected<joint_state> halted = caf::sec::request_timeout;
      moving.receive([&](joint_state& s) { moved = s; },
                     [&](caf::error& e) { moved = e; });
      stop.receive([&](joint_state& s) { halted = s; },
                   [&](caf::error& e) { halted = e; });
      THEN("the cell halts it within one control period, and robot_io "
           "takes no motion until it is resumed") {
        REQUIRE_FALSE(moved);
        CHECK(is(moved.error(), errc::interrupted));
        CHECK_THAT(describe(moved.error()),
                   Catch::Contains("stopped by the user: the arm halted "
                                   "0.004 s into"));
        REQUIRE(halted);
        // One 4 ms period of a path that turns joint 1 by 0.6 rad.
        CHECK(std::abs(halted->q[0] - rest[0]) < 0.01);
        auto refused = f.ask<joint_state>(io_, path(rest, goal));
        REQUIRE_FALSE(refused);
        CHECK(is(refused.error(), errc::interrupted));
        auto closed = f.ask<gripper_state>(
          io_, gripper_command{gripper_action::close, 0, 0});
        REQUIRE_FALSE(closed);
        f.self->send(io_, resume_atom::value);
        f.run();
        Eigen::VectorXd from = rest;
        for (int i = 0; i < 6; ++i)
          from[i] = halted->q[static_cast<std::size_t>(i)];
        auto end = f.ask<joint_state>(io_, path(from, goal));
        REQUIRE(end);
        CHECK(end->q[0] == Approx(goal[0]));
      }
    }
    WHEN("the gripper closes on nothing") {
      auto g =
        f.ask<gripper_state>(io_, gripper_command{gripper_action::close, 0, 0});
      THEN("it reports an empty grasp") {
        REQUIRE(g);
        CHECK_FALSE(g->holding);
        CHECK(g->width_m == 0);
        CHECK(g->current_a < 0.1);
      }
    }
  }
  GIVEN("robot_io without a robot backend") {
    node_fixture f{builtin_services(), {"robot_io"}};
    auto io_ = f.lookup<robot_io_actor>("robot_io");
    auto r = f.ask<joint_state>(io_, state_atom::value);
    THEN("it says the robot is not reachable, without hanging") {
      REQUIRE_FALSE(r);
      CHECK(is(r.error(), errc::connection_lost));
    }
  }
}
