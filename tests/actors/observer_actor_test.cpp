// The observer service in a node of the fuse-box cell (docs/observer.md):
// the manual's stories through every service, on CAF's test scheduler.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/observer.hpp"
#include "actors/observer_helpers.hpp"
#include "actors/services.hpp"

using namespace darwin;
using darwin::test::node_fixture;
using namespace darwin::test::observer;

namespace {

// asm comf in `scene` with `robot`: memory's plan runs pnp, ali and int and
// the simulator's truth, only as a check, has the fuse in the stand.
void asm_comf_inserts(const std::string& scene, const std::string& robot) {
  temp_dir dir;
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 cell("fuse_box", dir.path, scene, robot));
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
        UNSCOPED_INFO(to_string(p.kind) << " " << p.text);
      CHECK(ps.front().kind == progress_kind::accepted);
      CHECK(ps[1].kind == progress_kind::plan_received);
      CHECK_THAT(ps[1].text, Catch::StartsWith("pnp fuse stan, ali fuse "
                                               "stan, int"));
      CHECK(has_step(ps, "pnp fuse stan", true));
      CHECK(has_step(ps, "ali fuse stan", true));
      CHECK(ps.back().kind == progress_kind::done);
      bool inserted = false;
      for (const auto& p : ps)
        inserted = inserted
                   || (p.kind == progress_kind::step_done && p.ok
                       && p.text.find("simulator: inserted stan#1")
                            != std::string::npos);
      CHECK(inserted);
    }
  }
}

} // namespace

SCENARIO("manual 5.1: asm comf inserts the fuse", "[observer][story]") {
  GIVEN("the fuse-box cell with the TX90L and the fuse-box memory") {
    asm_comf_inserts("fuse_box", "tx90l");
  }
}

SCENARIO("manual 5.1 on the iCub: asm comf inserts the fuse with the iCub "
         "hand",
         "[observer][story]") {
  GIVEN("the iCub's table, its wrist on the tool-down synergy, and the "
        "fuse-box memory") {
    asm_comf_inserts("icub_table", "icub");
  }
}

SCENARIO("rx130b: asm comf", "[observer][story]") {
  GIVEN("the RX130B's cell (config/scenes/rx130b_cell.json: the fuse and "
        "the stand further out, as its reach is) and the fuse-box memory") {
    asm_comf_inserts("rx130b_cell", "rx130b");
  }
}

SCENARIO("rx130b: manual 5.2's sub-tasks", "[observer][story]") {
  temp_dir dir;
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 cell("fuse_box", dir.path, "rx130b_cell", "rx130b"));
  auto observer = n.lookup<observer_actor>("observer");
  for (const auto& [verb, noun] :
       std::vector<std::pair<std::string, std::string>>{{"rea", "fuse"},
                                                        {"rea", "stan"},
                                                        {"push", "stan"},
                                                        {"grsp", "fuse"}}) {
    INFO(verb << " " << noun);
    auto accepted =
      n.ask<goal_accepted>(observer, user_goal{verb, {noun}}, me(n));
    REQUIRE(accepted);
    n.run();
    const auto ps = progress_of(n);
    REQUIRE_FALSE(ps.empty());
    for (const auto& p : ps)
      UNSCOPED_INFO(to_string(p.kind) << " " << p.text);
    CHECK(ps.back().kind == progress_kind::done);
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
        CHECK(ps.back().kind
              == progress_kind::done); // the basic reach of the fuse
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

namespace {

// Fires what is still scheduled (the goal's deadline, requests' timeouts)
// while the node is up: a crash can leave timers that would otherwise keep
// their messages, and the actors those name, past the node's end.
void settle(node_fixture& n) {
  n.sched.trigger_timeouts();
  n.run();
}

bool ended_with_reason(const std::vector<goal_progress>& ps) {
  return !ps.empty()
         && (ps.back().kind == progress_kind::done
             || (ps.back().kind == progress_kind::failed
                 && !ps.back().text.empty()));
}

std::function<void(node_context&)> faulty_cell(const std::string& dir) {
  return [dir](node_context& c) {
    cell("fuse_box", dir)(c);
    c.debug_faults = true;
  };
}

} // namespace

SCENARIO("observer: the align service crashes mid-insertion and the goal "
         "still ends",
         "[observer][story]") {
  // Crashed at several moments of the ali step: each goal ends. A crash
  // while align works restarts it, and its front sends the interrupted
  // request to the next generation, so the insertion starts again there.
  int restarted = 0, done = 0;
  for (std::size_t k : {100, 300, 900, 2700}) {
    temp_dir dir;
    node_fixture n(builtin_services(), observer_cell, 3, false,
                   faulty_cell(dir.path));
    auto observer = n.lookup<observer_actor>("observer");
    n.self->send(observer, user_goal{"asm", {"comf"}}, me(n));
    std::vector<goal_progress> ps;
    std::size_t at = 0;
    run_goal(n, ps, [&](std::size_t jobs) {
      if (at == 0 && !ps.empty()
          && ps.back().kind == progress_kind::step_started
          && ps.back().text == "ali fuse stan")
        at = jobs;
      return at > 0 && jobs >= at + k;
    });
    REQUIRE(at > 0);
    n.self->send(n.node.root, fault_atom::value, std::string{"align"});
    run_goal(n, ps);
    settle(n);
    INFO("align crashed " << k << " jobs into the ali step");
    for (const auto& p : ps)
      UNSCOPED_INFO(to_string(p.kind) << " " << p.text);
    CHECK(ended_with_reason(ps));
    done += !ps.empty() && ps.back().kind == progress_kind::done;
    auto report = n.ask<node_report>(n.node.root, report_atom::value);
    REQUIRE(report);
    for (const auto& c : report->children)
      if (c.name == "align" && c.restarts > 0
          && c.last_failure.find("debug fault") != std::string::npos)
        ++restarted;
  }
  CHECK(restarted > 0);
  CHECK(done > 0);
}

SCENARIO("observer: a service the node does not host: the step fails "
         "naming it and the goal ends saying why",
         "[observer][story]") {
  GIVEN("a cell without the align service") {
    temp_dir dir;
    std::vector<std::string> services = observer_cell;
    services.erase(std::find(services.begin(), services.end(), "align"));
    node_fixture n(builtin_services(), services, 3, false,
                   [&](node_context& c) {
                     cell("fuse_box", dir.path)(c);
                     c.options<observer_options>().explore =
                       io::observer::explore_policy::quit; // no asking for help
                   });
    auto observer = n.lookup<observer_actor>("observer");
    WHEN("the user types asm comf") {
      n.self->send(observer, user_goal{"asm", {"comf"}}, me(n));
      std::vector<goal_progress> ps;
      run_goal(n, ps);
      THEN("pnp runs, ali fails naming align, memory has no other plan") {
        for (const auto& p : ps)
          UNSCOPED_INFO(to_string(p.kind) << " " << p.text);
        CHECK(has_step(ps, "pnp fuse stan", true));
        CHECK(has_step(ps, "ali fuse stan", false));
        REQUIRE(ps.back().kind == progress_kind::failed);
        CHECK_THAT(ps.back().text,
                   Catch::Contains("no relevant memory after ali fuse stan "
                                   "failed")
                     && Catch::Contains("align"));
      }
    }
  }
}

TEST_CASE("observer: 20 goals with a service crashed at a random moment all "
          "end, done or failed with a reason",
          "[observer]") {
  const std::vector<std::string> victims = {
    "opc", "memory", "pmp", "grasp", "align", "robot_io", "vision", "world"};
  // How many jobs a goal takes when nothing fails.
  std::size_t clean = 0;
  {
    temp_dir dir;
    node_fixture n(builtin_services(), observer_cell, 3, false,
                   faulty_cell(dir.path));
    n.self->send(n.lookup<observer_actor>("observer"),
                 user_goal{"asm", {"comf"}}, me(n));
    std::vector<goal_progress> ps;
    clean = run_goal(n, ps);
    REQUIRE(ps.back().kind == progress_kind::done);
  }
  int done = 0, failed = 0, lost = 0;
  // DARWIN_CRASH_SEED=N runs seed N alone (to look at one under a tool).
  const char* one = std::getenv("DARWIN_CRASH_SEED");
  const unsigned first = one ? static_cast<unsigned>(std::atoi(one)) : 1;
  const unsigned last = one ? first : 20;
  for (unsigned seed = first; seed <= last; ++seed) {
    std::mt19937 rng(seed);
    const auto& victim = victims[rng() % victims.size()];
    const std::size_t at = 1 + rng() % clean;
    temp_dir dir;
    node_fixture n(builtin_services(), observer_cell, 3, false,
                   faulty_cell(dir.path));
    n.self->send(n.lookup<observer_actor>("observer"),
                 user_goal{"asm", {"comf"}}, me(n));
    std::vector<goal_progress> ps;
    run_goal(n, ps, [&](std::size_t jobs) { return jobs >= at; });
    n.self->send(n.node.root, fault_atom::value, victim);
    run_goal(n, ps);
    settle(n);
    INFO("seed " << seed << ": " << victim << " crashed at job " << at << " of "
                 << clean << "; last: "
                 << (ps.empty() ? std::string("nothing")
                                : to_string(ps.back().kind) + std::string(" ")
                                    + ps.back().text));
    CHECK(ended_with_reason(ps));
    if (!ps.empty() && ps.back().kind == progress_kind::done)
      ++done;
    else
      ++failed;
    for (const auto& p : ps)
      lost += p.kind == progress_kind::resumed;
  }
  std::printf("observer under crashes: 20 goals, %d done, %d failed with a "
              "reason, %d resumes (a clean goal: %zu jobs)\n",
              done, failed, lost, clean);
  CHECK(done + failed == static_cast<int>(last - first + 1));
}
