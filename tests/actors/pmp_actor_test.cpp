#include <unistd.h>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/pmp.hpp"
#include "actors/services.hpp"
#include "io/robot/body_schema.hpp"

using namespace darwin;
using darwin::test::node_fixture;

namespace {

// A small model trained in a few seconds: coarse, but the PMP converges on
// whatever the model predicts, which is what these tests check.
const std::string& small_model() {
  static const std::string path = [] {
    auto robot =
      io::load_robot(DARWIN_SOURCE_DIR "/config/robots/tx90l/robot.json");
    auto data = io::generate_samples(robot, 3000, 7, io::sample_space::task);
    neural::mlp net{{6, 32, 41, 3}}; // robot.json's network.hidden
    net.init_random(7);
    neural::train_options opt;
    opt.adam_epochs = 20;
    opt.lbfgs_iterations = 50;
    auto rep = neural::train(net, data.q, data.x, opt);
    auto p = "/tmp/darwin_pmp_model_" + std::to_string(::getpid()) + ".json";
    io::save_model(net, robot, rep, p);
    return p;
  }();
  return path;
}

void use_small_model(node_context& c) {
  c.options<pmp_options>().robot =
    DARWIN_SOURCE_DIR "/config/robots/tx90l/robot.json";
  c.options<pmp_options>().model = small_model();
}

} // namespace

SCENARIO("the PMP actor simulates a reach through the learnt body schema",
         "[actors][pmp]") {
  GIVEN("a node with the pmp service on a TX90L model") {
    node_fixture f{builtin_services(), {"pmp"}, 3, false, use_small_model};
    auto pmp = f.lookup<pmp_actor>("pmp");
    WHEN("it is asked to reach a point of the task workspace") {
      pmp_request req;
      req.target_m = {0.700, 0.050, 0.200};
      auto r = f.ask<pmp_reply>(pmp, req);
      THEN("it answers with the prediction, the joints and the trajectory") {
        REQUIRE(r);
        CHECK(r->success);
        CHECK(std::abs(r->predicted_m.x - 0.700) < 0.001);
        CHECK(std::abs(r->predicted_m.z - 0.200) < 0.001);
        CHECK(r->joints_rad.size() == 6);
        CHECK(r->trajectory.points.size() == 1001);
        CHECK(r->trajectory.joints.front() == "joint_1");
        CHECK_FALSE(r->executed);
      }
    }
    WHEN("the target is outside the learnt workspace") {
      pmp_request req;
      req.target_m = {0, 0, 3.0};
      auto r = f.ask<pmp_reply>(pmp, req);
      THEN("it says so instead of trying") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::unreachable_target));
        CHECK_THAT(describe(r.error()), Catch::Contains("learnt workspace"));
      }
    }
    WHEN("the target's numbers are huge") {
      pmp_request req;
      req.target_m = {1e305, 1e305, 1e305};
      auto r = f.ask<pmp_reply>(pmp, req);
      THEN("the error text stays short and whole") {
        REQUIRE_FALSE(r);
        CHECK_THAT(describe(r.error()),
                   Catch::Contains("target (1e+308 1e+308 1e+308) mm is "
                                   "outside the learnt workspace of tx90l"));
      }
    }
    WHEN("the wrist angle is outside the wrist joint's range") {
      pmp_request req;
      req.target_m = {0.700, 0.050, 0.200};
      req.use_wrist = true;
      req.wrist_rad = 1e300;
      auto r = f.ask<pmp_reply>(pmp, req);
      THEN("it is refused by name, not clamped") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::invalid_argument));
        CHECK_THAT(describe(r.error()),
                   Catch::Contains("wrist angle 5.73e+301 deg is outside "
                                   "joint_6's range"));
      }
      AND_THEN("an angle inside it is used") {
        req.wrist_rad = 10 * M_PI / 180;
        auto ok = f.ask<pmp_reply>(pmp, req);
        INFO((ok ? "" : describe(ok.error())));
        REQUIRE(ok);
        CHECK(ok->joints_rad[5] * 180 / M_PI == Approx(10).margin(0.5));
      }
    }
    WHEN("it is asked to execute") {
      pmp_request req;
      req.target_m = {0.700, 0.050, 0.200};
      req.execute = true;
      auto r = f.ask<pmp_reply>(pmp, req);
      THEN("without robot_io on the node it says so, nothing hangs") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::unavailable));
        CHECK_THAT(describe(r.error()), Catch::Contains("robot_io"));
      }
    }
  }
}

TEST_CASE("a node with a missing PMP model does not start", "[actors][pmp]") {
  auto ctx = std::make_shared<node_context>();
  ctx->options<pmp_options>().robot =
    DARWIN_SOURCE_DIR "/config/robots/tx90l/robot.json";
  ctx->options<pmp_options>().model = "/nonexistent/model.json";
  test::test_config cfg;
  caf::actor_system sys{cfg};
  CHECK_THROWS_WITH(start_node(sys, ctx, {"pmp"}),
                    Catch::Contains("/nonexistent/model.json"));
}
