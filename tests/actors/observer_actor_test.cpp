// The observer service in a node of the fuse-box cell (docs/observer.md):
// the manual's stories through every service, on CAF's test scheduler.
#include <cstdlib>
#include <string>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/services.hpp"

using namespace darwin;
using darwin::test::node_fixture;

namespace {

const std::vector<std::string> observer_cell = {
  "world", "vision", "opc",    "pmp",     "robot_io",
  "grasp", "align",  "memory", "observer"};

// The fuse-box cell with the TX90L and a fresh memory seeded from `memory`.
std::function<void(node_context&)> cell(const std::string& memory,
                                        const std::string& dir) {
  return [memory, dir](node_context& c) {
    c.pmp_robot = "tx90l";
    c.world_scene = "fuse_box";
    c.world_seed = 3;
    c.request_timeout = std::chrono::seconds(20);
    c.memory_initial = memory;
    c.memory_dir = dir;
  };
}

struct temp_dir {
  std::string path;
  temp_dir() {
    static int n = 0;
    path = "/tmp/darwin_observer_" + std::to_string(::getpid()) + "_"
           + std::to_string(n++);
  }
  ~temp_dir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

// The test's actor, where the goal's progress goes.
caf::actor me(node_fixture& n) {
  return caf::actor_cast<caf::actor>(n.self);
}

// Every progress message the test's actor received, in order.
std::vector<goal_progress> progress_of(node_fixture& n) {
  std::vector<goal_progress> out;
  while (!n.self->mailbox().empty())
    n.self->receive([&](goal_progress& p) { out.push_back(std::move(p)); });
  return out;
}

bool has_step(const std::vector<goal_progress>& ps, const std::string& text,
              bool ok) {
  for (const auto& p : ps)
    if (p.kind == "step_done" && p.ok == ok
        && p.text.rfind(text + (ok ? ": ok" : ": failed"), 0) == 0)
      return true;
  return false;
}

} // namespace

SCENARIO("manual 5.1: asm comf inserts the fuse", "[observer][story]") {
  GIVEN("the fuse-box cell and the fuse-box memory") {
    temp_dir dir;
    node_fixture n(builtin_services(), observer_cell, 3, false,
                   cell("fuse_box", dir.path));
    auto observer = n.lookup<observer_actor>("observer");
    WHEN("the user types asm comf") {
      auto accepted =
        n.ask<goal_accepted>(observer, user_goal{"asm", {"comf"}}, me(n));
      REQUIRE(accepted);
      CHECK(accepted->text == "asm comf");
      n.run();
      const auto ps = progress_of(n);
      REQUIRE_FALSE(ps.empty());
      THEN("memory's plan runs pnp, ali and int, and the fuse is inserted") {
        for (const auto& p : ps)
          UNSCOPED_INFO(p.kind << " " << p.text);
        CHECK(ps.front().kind == "accepted");
        CHECK(ps[1].kind == "plan_received");
        CHECK_THAT(ps[1].text, Catch::StartsWith("pnp fuse stan, ali fuse "
                                                 "stan, int"));
        CHECK(has_step(ps, "pnp fuse stan", true));
        CHECK(has_step(ps, "ali fuse stan", true));
        CHECK(ps.back().kind == "done");
        // The simulator's truth, only as a check: the release put the fuse
        // into the stand.
        bool inserted = false;
        for (const auto& p : ps)
          inserted = inserted
                     || (p.kind == "step_done" && p.ok
                         && p.text.find("simulator: inserted stan#1")
                              != std::string::npos);
        CHECK(inserted);
      }
    }
  }
}

SCENARIO("observer: one goal at a time, and words it does not know",
         "[observer]") {
  GIVEN("the fuse-box cell") {
    temp_dir dir;
    node_fixture n(builtin_services(), observer_cell, 3, false,
                   cell("reach_only", dir.path));
    auto observer = n.lookup<observer_actor>("observer");
    WHEN("two goals arrive together") {
      auto first = n.self->request(observer, std::chrono::seconds(1),
                                   user_goal{"rea", {"fuse"}}, me(n));
      auto second = n.self->request(observer, std::chrono::seconds(1),
                                    user_goal{"rea", {"stan"}}, me(n));
      n.run();
      THEN("the first is taken and the second gets a busy answer") {
        bool took = false;
        first.receive([&](goal_accepted& a) { took = a.goal == 1; },
                      [](caf::error&) {});
        CHECK(took);
        std::string why;
        second.receive([](goal_accepted&) {},
                       [&](caf::error& e) { why = describe(e); });
        CHECK_THAT(why, Catch::Contains("busy") && Catch::Contains("goal 1"));
        const auto ps = progress_of(n);
        REQUIRE_FALSE(ps.empty());
        CHECK(ps.back().kind == "done"); // the basic reach of the fuse
        CHECK(has_step(ps, "fin", true));
        CHECK(has_step(ps, "rea", true));
      }
    }
    WHEN("the goal has a word the vocabulary lacks") {
      auto r =
        n.ask<goal_accepted>(observer, user_goal{"asm", {"cmof"}}, me(n));
      THEN("it is refused, naming the word and the known ones") {
        REQUIRE_FALSE(r);
        CHECK_THAT(describe(r.error()), Catch::Contains("unknown noun 'cmof'")
                                          && Catch::Contains("comf"));
      }
    }
  }
}
