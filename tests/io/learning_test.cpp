// What a goal learns (io/observer/experience.hpp, docs/observer.md,
// Learning): the trace of a goal that explored, as one episode, and how a
// trace longer than the sheet is summarised.
#include <set>

#include <catch2/catch.hpp>

#include "io/observer_cell.hpp"

using namespace darwin;
using namespace darwin::test::observer_core;
using mm::row_kind;

namespace {

// The manual's 7.4 story on the core: the fuse is gone, the basic reach's
// search fails, memory has no plan, the user puts it back and types 1.
cell& story_74(cell& c) {
  const seen_object fuse = c.scene.front();
  c.scene.erase(c.scene.begin());
  c.act = [&c, fuse](const command& x) {
    if (x.what == kind::ask_user)
      c.scene.insert(c.scene.begin(), fuse);
    return outcome::success();
  };
  c.run(c.g.start("rea", {"fuse"}));
  return c;
}

// The fuse is gone and the user types 0 at the prompt: the goal fails.
void gives_up(cell& c) {
  c.scene.erase(c.scene.begin());
  c.act = [](const command& x) {
    return x.what == kind::ask_user
             ? outcome::failure(errc::cancelled, "the user typed 0")
             : outcome::success();
  };
  c.run(c.g.start("rea", {"fuse"}));
}

std::vector<row_kind> kinds_of_rows(const std::vector<mm::sheet_row>& rows) {
  std::vector<row_kind> out;
  for (const auto& r : rows)
    out.push_back(r.kind);
  return out;
}

trace_entry step(int action, bool ok, std::vector<int> body,
                 std::vector<std::vector<int>> objects = {}) {
  trace_entry t;
  t.action = action;
  t.ok = ok;
  t.body = std::move(body);
  t.objects = std::move(objects);
  t.goal_object = t.objects.empty();
  return t;
}

} // namespace

TEST_CASE("learning: the 7.4 story becomes one episode: the failed search, "
          "the help, the search and the reach, then the goal",
          "[observer][learning]") {
  cell c({mm::basic_reach("fuse")});
  story_74(c);
  REQUIRE(c.g.now() == state::done);
  CHECK(c.g.explorations() == 1);
  std::string why;
  const auto x = c.g.learnt(&why);
  REQUIRE(x);
  CHECK(why.empty());
  CHECK(kinds_of_rows(x->rows)
        == std::vector<row_kind>{
          row_kind::action, row_kind::body_state, row_kind::action,
          row_kind::body_state, row_kind::action, row_kind::body_state,
          row_kind::action, row_kind::body_state, row_kind::action,
          row_kind::reward, row_kind::root_goal, row_kind::goal_object});
  CHECK(x->rows[0].payload == std::vector<int>{mm::act::search});
  CHECK(x->rows[1].payload == c.g.body_state("search_fail"));
  CHECK(x->rows[2].payload == std::vector<int>{mm::act::seek_help});
  CHECK(x->rows[3].payload == c.g.body_state("help_ok"));
  CHECK(x->rows[6].payload == std::vector<int>{mm::act::reach});
  CHECK(x->rows[11].payload == mm::object_code("fuse"));
  CHECK(x->action_events == 4);
  CHECK(x->reward == mm::self_reward(4));
  CHECK(x->reward == 4);
  CHECK(x->summary.empty());
  CHECK(x->note == "explored: seek help; rea fuse");
  // It is a valid sheet, and memory plans from it: the same failure now
  // goes on with the help.
  mm::episodic_memory mem;
  mem.store(mm::encode(mm::basic_reach("fuse")));
  mem.store(mm::encode(x->rows));
  const auto first =
    mm::make_plan(mem, {mm::act::reach, mm::object_code("comf"), {}, {}, {}});
  REQUIRE(first.found);
  const auto again = mm::make_plan(mem, {mm::act::reach,
                                         mm::object_code("comf"),
                                         {},
                                         c.g.body_state("search_fail"),
                                         first.sources});
  REQUIRE(again.found);
  std::vector<int> acts;
  for (const auto& s : again.steps)
    acts.push_back(s.action);
  CHECK(acts
        == std::vector<int>{mm::act::seek_help, mm::act::search, mm::act::reach,
                            mm::act::terminate});
}

TEST_CASE("learning: a goal done from memory alone, a failed goal, or "
          "learning off teach nothing",
          "[observer][learning]") {
  std::string why;
  SECTION("done without exploring") {
    cell c({mm::basic_reach("fuse")});
    c.run(c.g.start("rea", {"fuse"}));
    REQUIRE(c.g.now() == state::done);
    CHECK_FALSE(c.g.learnt(&why));
    CHECK_THAT(why, Catch::Contains("without exploring"));
  }
  SECTION("failed: the user gave up") {
    cell c({mm::basic_reach("fuse")});
    gives_up(c);
    REQUIRE(c.g.now() == state::failed);
    CHECK_FALSE(c.g.learnt(&why));
    CHECK_THAT(why, Catch::Contains("failures are not stored"));
  }
  SECTION("failed, with store_failures") {
    goal_options o;
    o.store_failures = true;
    cell c({mm::basic_reach("fuse")}, o);
    gives_up(c);
    const auto x = c.g.learnt();
    REQUIRE(x);
    CHECK(x->failed);
    CHECK(x->reward == mm::failure_reward);
    CHECK_THAT(x->note, Catch::StartsWith("failed: rea fuse"));
  }
  SECTION("learning off") {
    goal_options o;
    o.learn = false;
    cell c({mm::basic_reach("fuse")}, o);
    story_74(c);
    REQUIRE(c.g.now() == state::done);
    CHECK_FALSE(c.g.learnt(&why));
    CHECK(why == "learning is off");
  }
  SECTION("still running") {
    cell c({mm::basic_reach("fuse")});
    c.g.start("rea", {"fuse"});
    CHECK_FALSE(c.g.learnt(&why));
    CHECK(why == "the goal has not ended");
  }
}

TEST_CASE("learning: the self-reward is one rule, fewer actions a lower "
          "energy",
          "[observer][learning]") {
  CHECK(mm::self_reward(1) == 2);
  CHECK(mm::self_reward(2) == 3);
  CHECK(mm::self_reward(4) == 4);
  CHECK(mm::self_reward(9) == 6);
  CHECK(mm::self_reward(200) == 40);
  CHECK(mm::self_reward(-3) == 2);
}

TEST_CASE("learning: a trace longer than the sheet is summarised by the "
          "documented rule, never cut",
          "[observer][learning]") {
  const auto fuse = mm::object_code("fuse");
  const auto stan = mm::object_code("stan");
  const std::vector<int> ok_body{0, 1, 24}, fail_body{20, 21, 22},
    help_body{2, 5};
  SECTION("short enough: every row kept") {
    const std::vector<trace_entry> t = {
      step(mm::act::search, false, fail_body),
      step(mm::act::seek_help, true, help_body),
      step(mm::act::search, true, ok_body), step(mm::act::terminate, true, {})};
    const auto x = form_experience(t, mm::act::reach, fuse, false);
    REQUIRE(x);
    CHECK(x->rows.size() == 10);
    CHECK(x->action_events == 3);
    CHECK(x->summary.empty());
  }
  SECTION("a step that failed the same way again at once is kept once, its "
          "actions counted") {
    const std::vector<int> grasp_fail{8, 9, 10};
    const std::vector<trace_entry> t = {
      step(mm::act::grasp, false, grasp_fail, {fuse}),
      step(mm::act::grasp, false, grasp_fail, {fuse}),
      step(mm::act::grasp, false, grasp_fail, {fuse}),
      step(mm::act::grasp, true, ok_body, {fuse})};
    const auto x = form_experience(t, mm::act::grasp, fuse, false);
    REQUIRE(x);
    CHECK(x->rows.size() == 6 + 4);
    CHECK(x->action_events == 4);
    CHECK(x->summary == "left out 2 step(s) that changed nothing");
  }
  SECTION("the body states of steps that went well go first") {
    // 2 pnp with two objects and a body (4 rows each), a failed ali (4),
    // help (2), ali again (4): 22 rows + 4 = 26.
    std::vector<trace_entry> t = {
      step(mm::act::pick_place, true, ok_body, {fuse, stan}),
      step(mm::act::pick_place, true, ok_body, {fuse, stan}),
      step(mm::act::align_insert, false, fail_body, {fuse, stan}),
      step(mm::act::seek_help, true, help_body),
      step(mm::act::align_insert, true, ok_body, {fuse, stan}),
      step(mm::act::terminate, true, {})};
    std::string why;
    const auto x = form_experience(t, mm::act::assemble,
                                   mm::object_code("comf"), false, &why);
    REQUIRE(x);
    CHECK(x->rows.size() <= 20);
    CHECK_THAT(x->summary, Catch::Contains("left out"));
    // The failure's body state and the help's answer stay.
    int fail_rows = 0, help_rows = 0;
    for (const auto& r : x->rows) {
      fail_rows += r.kind == row_kind::body_state && r.payload == fail_body;
      help_rows += r.kind == row_kind::body_state && r.payload == help_body;
    }
    CHECK(fail_rows == 1);
    CHECK(help_rows == 1);
    CHECK(x->action_events == 5);
    CHECK_NOTHROW(mm::encode(x->rows));
  }
  SECTION("then a failure memory's plan recovered from, with its recovery") {
    // pnp failed and memory's plan helped (no exploration): known; ali
    // failed and the goal explored: new. 24 rows, 22 without the bodies.
    std::vector<trace_entry> t = {
      step(mm::act::pick_place, false, fail_body, {fuse, stan}),
      step(mm::act::seek_help, true, help_body),
      step(mm::act::pick_place, true, ok_body, {fuse, stan}),
      step(mm::act::align_insert, false, fail_body, {fuse, stan}),
      step(mm::act::seek_help, true, help_body),
      step(mm::act::align_insert, true, ok_body, {fuse, stan})};
    t[4].exploration = true;
    const auto x =
      form_experience(t, mm::act::assemble, mm::object_code("comf"), false);
    REQUIRE(x);
    CHECK(x->rows.size() <= 20);
    CHECK_THAT(x->summary, Catch::Contains("2 step(s) of a recovery memory "
                                           "knew"));
    std::vector<int> acts;
    for (const auto& r : x->rows)
      if (r.kind == row_kind::action)
        acts.push_back(r.payload[0]);
    CHECK(acts
          == std::vector<int>{mm::act::pick_place, mm::act::align_insert,
                              mm::act::seek_help, mm::act::align_insert,
                              mm::act::terminate});
    CHECK(x->action_events == 6);
  }
  SECTION("then the steps before the first failure") {
    std::vector<trace_entry> t;
    for (int i = 0; i < 5; ++i)
      t.push_back(step(mm::act::pick_place, true, ok_body, {fuse, stan}));
    t.push_back(step(mm::act::align_insert, false, fail_body, {fuse, stan}));
    t.push_back(step(mm::act::seek_help, true, help_body));
    t.push_back(step(mm::act::align_insert, true, ok_body, {fuse, stan}));
    t[6].exploration = true; // the help: the goal's, memory had no plan
    const auto x =
      form_experience(t, mm::act::assemble, mm::object_code("comf"), false);
    REQUIRE(x);
    CHECK(x->rows.size() <= 20);
    CHECK_THAT(x->summary, Catch::Contains("step(s) before the first failure"));
    CHECK(x->rows.front().payload == std::vector<int>{mm::act::pick_place});
    // Every action was counted for the reward, the ones left out too.
    CHECK(x->action_events == 8);
  }
  SECTION("too long even then: not stored, with the count") {
    std::vector<trace_entry> t;
    // Each failure leaves another body state than the last (else the help
    // between would have changed nothing, and be left out).
    const std::vector<int> other_fail{34, 35};
    for (int i = 0; i < 6; ++i) {
      t.push_back(step(mm::act::align_insert, false,
                       i % 2 ? other_fail : fail_body, {fuse, stan}));
      t.push_back(step(mm::act::seek_help, true, help_body));
    }
    std::string why;
    CHECK_FALSE(form_experience(t, mm::act::assemble, mm::object_code("comf"),
                                false, &why));
    CHECK_THAT(why, Catch::Contains("rows even summarised")
                      && Catch::Contains("holds 20"));
  }
  SECTION("no action") {
    std::string why;
    CHECK_FALSE(form_experience({step(mm::act::terminate, true, {})},
                                mm::act::reach, fuse, false, &why));
    CHECK(why == "the trace holds no action");
  }
}

TEST_CASE("exploration: propose tries the body->action map's actions for the "
          "failed state, each once, then help",
          "[observer][learning][explore]") {
  goal_options o;
  o.explore = io::observer::explore_policy::propose;
  cell c({mm::basic_reach("fuse")}, o);
  const seen_object fuse = c.scene.front();
  c.scene.erase(c.scene.begin());
  std::vector<std::vector<int>> asked;
  c.propose = [&](const std::vector<int>& body) {
    asked.push_back(body);
    return std::vector<int>{mm::act::seek_help, mm::act::observe};
  };
  c.act = [&c, fuse](const command& x) {
    if (x.what == kind::ask_user)
      c.scene.insert(c.scene.begin(), fuse);
    return outcome::success();
  };
  c.run(c.g.start("rea", {"fuse"}));
  REQUIRE(c.g.now() == state::done);
  // The map was asked with the search's failed state, twice: obs first,
  // then (obs tried) help.
  REQUIRE(asked.size() == 2);
  CHECK(asked[0] == c.g.body_state("search_fail"));
  std::vector<int> acts;
  for (const auto& t : c.g.present())
    acts.push_back(t.action);
  CHECK(acts
        == std::vector<int>{mm::act::search, mm::act::observe, mm::act::search,
                            mm::act::seek_help, mm::act::search, mm::act::reach,
                            mm::act::terminate});
  // What it stores: the obs that changed nothing is left out with the
  // search that failed again after it; its actions still count.
  const auto x = c.g.learnt();
  REQUIRE(x);
  std::vector<int> stored;
  for (const auto& r : x->rows)
    if (r.kind == row_kind::action)
      stored.push_back(r.payload[0]);
  CHECK(stored
        == std::vector<int>{mm::act::search, mm::act::seek_help,
                            mm::act::search, mm::act::reach,
                            mm::act::terminate});
  CHECK(x->summary == "left out 2 step(s) that changed nothing");
  CHECK(x->action_events == 6);
  CHECK(x->reward == mm::self_reward(6));
}

TEST_CASE("exploration: an object beyond the grasp's reach leaves the failed "
          "reach's body state, the map's push brings it closer, the grasp "
          "then holds",
          "[observer][learning][explore]") {
  goal_options o;
  o.explore = io::observer::explore_policy::propose;
  o.reach_min_m = {0.45, -0.35}; // the TX90L's task box
  o.reach_max_m = {0.95, 0.35};
  cell c({mm::basic_reach("fuse")}, o);
  c.scene[0].at_m.x() = 0.97; // beyond it
  c.scene[0].size_m = {0.019, 0.005, 0.018};
  c.scene[0].yaw_rad = 0;
  std::vector<command> pushes;
  c.act = [&](const command& x) {
    if (x.what == kind::push) {
      pushes.push_back(x);
      c.scene[0].at_m.x() -= 0.06; // what the stroke did in the cell
    }
    if (x.what == kind::grasp && c.scene[0].at_m.x() > 0.95)
      return outcome::failure(errc::unreachable_target,
                              "fuse#1 is out of reach");
    return outcome::success();
  };
  c.run(c.g.start("grsp", {"fuse"}));
  REQUIRE(c.g.now() == state::done);
  REQUIRE(c.queries.size() == 2);
  CHECK(c.queries[1].body == c.g.body_state("reach_fail"));
  // The stroke starts 1 cm behind the fuse's back face and runs towards
  // the box's centre (0.70, 0): from (0.97, -0.05), nearly along -x.
  REQUIRE(pushes.size() == 1);
  const Eigen::Vector3d d = (pushes[0].to_m - pushes[0].from_m) / 0.06;
  CHECK(d.norm() == Approx(1));
  CHECK(d.x() == Approx(-0.27 / std::hypot(0.27, 0.05)));
  CHECK(pushes[0].from_m.x() == Approx(0.97 + 0.0198 * -d.x()).margin(1e-4));
  std::vector<int> acts;
  for (const auto& t : c.g.present())
    acts.push_back(t.action);
  CHECK(acts
        == std::vector<int>{mm::act::grasp, mm::act::push, mm::act::grasp,
                            mm::act::terminate});
  const auto x = c.g.learnt();
  REQUIRE(x);
  CHECK(x->rows[0].payload == std::vector<int>{mm::act::grasp});
  CHECK(x->rows[2].payload == c.g.body_state("reach_fail"));
  CHECK(x->note == "explored: push fuse; grsp fuse");
}

TEST_CASE("exploration: a grasp that slipped, tried again by the map, holds: "
          "the failed step does not run a third time",
          "[observer][learning][explore]") {
  goal_options o;
  o.explore = io::observer::explore_policy::propose;
  cell c({mm::basic_reach("fuse")}, o);
  int grasps = 0;
  c.act = [&](const command& x) {
    if (x.what == kind::grasp && grasps++ == 0)
      return outcome::failure(errc::grasp_failed,
                              "the fingers closed on nothing");
    return outcome::success();
  };
  c.run(c.g.start("grsp", {"fuse"}));
  REQUIRE(c.g.now() == state::done);
  CHECK(grasps == 2);
  std::vector<int> acts;
  for (const auto& t : c.g.present())
    acts.push_back(t.action);
  CHECK(
    acts
    == std::vector<int>{mm::act::grasp, mm::act::grasp, mm::act::terminate});
  const auto x = c.g.learnt();
  REQUIRE(x);
  CHECK(x->note == "explored: grsp fuse; grsp fuse");
}

TEST_CASE("exploration: random chooses among quitting, help and the map's "
          "actions, the same way for the same seed",
          "[observer][learning][explore]") {
  auto outcome_of = [](uint32_t seed) {
    goal_options o;
    o.explore = io::observer::explore_policy::random;
    o.explore_seed = seed;
    cell c({mm::basic_reach("fuse")}, o);
    c.scene.erase(c.scene.begin()); // never put back: the goal fails
    c.act = [](const command&) { return outcome::success(); };
    c.run(c.g.start("rea", {"fuse"}));
    std::string path;
    for (const auto& t : c.g.present())
      path += std::to_string(t.action) + " ";
    return path + "| " + c.g.reason();
  };
  std::set<std::string> seen;
  bool quit = false, helped = false, observed = false;
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    const auto a = outcome_of(seed);
    CHECK(a == outcome_of(seed)); // reproducible
    seen.insert(a);
    quit = quit || a.find("chose to quit") != std::string::npos;
    helped = helped || a.find(" 5 ") != std::string::npos;
    observed = observed || a.find(" 10 ") != std::string::npos;
  }
  CHECK(seen.size() >= 3);
  CHECK(quit);
  CHECK(helped);
  CHECK(observed);
}
