// The observer's core (io/observer/goal.hpp) on its own: goals from words,
// planned by the real planner over the shipped schemas, primitives answered
// by a scripted cell.
#include <algorithm>
#include <functional>
#include <optional>

#include <catch2/catch.hpp>

#include "io/observer_cell.hpp"

using namespace darwin;
using namespace darwin::test::observer_core;

TEST_CASE("observer: asm comf runs pnp, ali and int from the fuse-box memory",
          "[observer]") {
  cell c({mm::basic_reach("fuse"), mm::fuse_box_assembly()});
  c.run(c.g.start("asm", {"comf"}));
  REQUIRE(c.g.now() == state::done);
  CHECK(c.kinds()
        == std::vector<kind>{kind::look, kind::ask_plan, kind::grasp,
                             kind::reach, kind::release, kind::grasp,
                             kind::align});
  // pnp: the fuse carried over the place beside the stand, put down; ali:
  // grasped again and inserted into the stand.
  CHECK(c.done[2].object == "fuse#1");
  // 8 cm from the stand towards where the fuse was, carried 8 cm above.
  Eigen::Vector3d towards = c.scene[0].at_m - c.scene[1].at_m;
  towards.z() = 0;
  const Eigen::Vector3d place =
    c.scene[1].at_m + 0.08 * towards.normalized() + Eigen::Vector3d(0, 0, 0.08);
  CHECK((c.done[3].to_m - place).norm() < 1e-12);
  CHECK(c.done[6].object == "fuse#1");
  CHECK(c.done[6].target == "stan#1");
  // The plan request carried the goal and the scene's objects.
  REQUIRE(c.queries.size() == 1);
  CHECK(c.queries[0].goal_action == mm::act::assemble);
  CHECK(c.queries[0].goal_object == mm::object_code("comf"));
  CHECK(c.queries[0].scene.size() == 2);
  CHECK(c.queries[0].body.empty());
  // The present: pnp ok, ali ok, int, with their objects and body states.
  const auto& t = c.g.present();
  REQUIRE(t.size() == 3);
  CHECK(t[0].action == mm::act::pick_place);
  CHECK(t[0].body == c.g.body_state("pick_place_ok"));
  CHECK(t[1].action == mm::act::align_insert);
  CHECK(t[1].body == c.g.body_state("align_ok"));
  CHECK(t[1].objects
        == std::vector<std::vector<int>>{mm::object_code("fuse"),
                                         mm::object_code("stan")});
  CHECK(t[2].action == mm::act::terminate);
  // ... which the sheet can hold and read back.
  const auto rows = c.g.present_rows();
  CHECK(mm::decode(mm::encode(rows)).size() == rows.size());
  const auto r = kinds_of(c.g.take_reports());
  CHECK(r.front() == report::kind::accepted);
  CHECK(r[1] == report::kind::plan_received);
  CHECK(r.back() == report::kind::done);
  CHECK(std::count(r.begin(), r.end(), report::kind::step_done) == 2);
}

TEST_CASE("observer: rea fuse runs the basic reach (fin, rea, int), words "
          "in any case",
          "[observer]") {
  cell c({mm::basic_reach("fuse")});
  c.run(c.g.start("Rea", {"FUSE"}));
  REQUIRE(c.g.now() == state::done);
  CHECK(
    c.kinds()
    == std::vector<kind>{kind::look, kind::ask_plan, kind::look, kind::reach});
  // The object-less schema acts on the goal's noun, the tool above it.
  CHECK(c.done[3].object == "fuse#1");
  CHECK(c.done[3].to_m.z()
        == Approx(c.scene[0].at_m.z() + goal_options{}.approach_m));
  const auto& t = c.g.present();
  REQUIRE(t.size() == 3);
  CHECK(t[0].body == c.g.body_state("search_ok"));
  CHECK(t[1].body == c.g.body_state("reach_ok"));
}

goal_options quitting() {
  goal_options o;
  o.explore = io::observer::explore_policy::quit;
  return o;
}

TEST_CASE("observer: a missing object fails the search with its body state, "
          "the reach-only memory then has no plan",
          "[observer]") {
  cell c({mm::basic_reach("fuse")}, quitting());
  c.scene.erase(c.scene.begin()); // no fuse on the table
  c.run(c.g.start("rea", {"fuse"}));
  REQUIRE(c.g.now() == state::failed);
  CHECK_THAT(c.g.reason(), Catch::Contains("no relevant memory"));
  // It looked again from the rest posture once, before the search failed.
  const auto k = c.kinds();
  CHECK(std::count(k.begin(), k.end(), kind::look_from_rest) == 1);
  // The memory was asked again with the search's failure and the plan it
  // had sent.
  REQUIRE(c.queries.size() == 2);
  CHECK(c.queries[1].body == c.g.body_state("search_fail"));
  CHECK(c.queries[1].already_sent.size() == 1);
  REQUIRE(c.g.present().size() == 1);
  CHECK_FALSE(c.g.present()[0].ok);
  CHECK(c.g.present()[0].body == c.g.body_state("search_fail"));
}

TEST_CASE("observer: a search that does not see its object looks again "
          "once, the arm out of the way: found then, it goes on",
          "[observer]") {
  cell c({mm::basic_reach("fuse")}, quitting());
  const auto fuse = c.scene.front();
  c.scene.erase(c.scene.begin()); // the arm hides the fuse
  c.at_rest = [fuse](std::vector<seen_object>& s) { s.push_back(fuse); };
  c.run(c.g.start("rea", {"fuse"}));
  CHECK(c.g.now() == state::done);
  const auto k = c.kinds();
  CHECK(std::count(k.begin(), k.end(), kind::look_from_rest) == 1);
  // The search succeeded: its body state says so.
  REQUIRE_FALSE(c.g.present().empty());
  CHECK(c.g.present()[0].ok);
  CHECK(c.g.present()[0].body == c.g.body_state("search_ok"));
}

TEST_CASE("observer: a failed grasp replans with the grasp's body state",
          "[observer]") {
  cell c({mm::basic_reach("fuse"), mm::fuse_box_assembly()}, quitting());
  int grasps = 0;
  c.act = [&](const command& x) {
    if (x.what == kind::grasp && grasps++ == 0)
      return outcome::failure(errc::grasp_failed,
                              "the fingers closed on nothing");
    return outcome::success();
  };
  c.run(c.g.start("asm", {"comf"}));
  REQUIRE(c.queries.size() == 2);
  CHECK(c.queries[1].body == c.g.body_state("pick_place_fail"));
  CHECK(c.queries[1].already_sent.size() == 1); // the plan that failed
  // No other memory answers that failure: the goal stops and says why.
  CHECK(c.g.now() == state::failed);
  CHECK_THAT(c.g.reason(), Catch::Contains("no relevant memory after pnp fuse "
                                           "stan failed (grasp_failed"));
}

TEST_CASE("observer: a step that failed in one of its parts writes that "
          "part's body state: not found a failed search, out of reach a "
          "failed reach",
          "[observer]") {
  for (const auto& [code, state] : std::vector<std::pair<errc, std::string>>{
         {errc::not_found, "search_fail"},
         {errc::unreachable_target, "reach_fail"},
         {errc::grasp_failed, "grasp_fail"}}) {
    INFO(to_string(code));
    cell c({mm::basic_reach("fuse")}, quitting());
    c.act = [code = code](const command& x) {
      return x.what == kind::grasp ? outcome::failure(code, "it went wrong")
                                   : outcome::success();
    };
    c.run(c.g.start("grsp", {"fuse"}));
    REQUIRE(c.queries.size() == 2);
    CHECK(c.queries[1].body == c.g.body_state(state));
    CHECK(c.g.present()[0].body == c.g.body_state(state));
  }
}

TEST_CASE("observer: with no plan after a failure it seeks help, and the "
          "failed step runs again once the user fixed the scene",
          "[observer]") {
  cell c({mm::basic_reach("fuse")}); // explore "help", the default
  const seen_object fuse = c.scene.front();
  c.scene.erase(c.scene.begin());
  std::string prompt;
  c.act = [&](const command& x) {
    if (x.what == kind::ask_user) { // the user puts the fuse back, types 1
      prompt = x.text;
      c.scene.insert(c.scene.begin(), fuse);
    }
    return outcome::success();
  };
  c.run(c.g.start("rea", {"fuse"}));
  REQUIRE(c.g.now() == state::done);
  CHECK_THAT(prompt, Catch::StartsWith("I cannot go on with 'rea fuse': fin "
                                       "failed (not_found")
                       && Catch::EndsWith("Fix the scene and type 1, or 0 to "
                                          "give up."));
  // The present: the failed search, the help, the search again, the reach.
  const auto& t = c.g.present();
  REQUIRE(t.size() == 5);
  CHECK(t[0].body == c.g.body_state("search_fail"));
  CHECK(t[1].action == mm::act::seek_help);
  CHECK(t[1].body == c.g.body_state("help_ok"));
  CHECK(t[2].body == c.g.body_state("search_ok"));
  CHECK(t[3].body == c.g.body_state("reach_ok"));
  CHECK(t[4].action == mm::act::terminate);
  CHECK(mm::decode(mm::encode(c.g.present_rows())).size()
        == c.g.present_rows().size());
  const auto r = kinds_of(c.g.take_reports());
  CHECK(std::count(r.begin(), r.end(), report::kind::prompt) == 1);
}

TEST_CASE("observer: the user gives up, or never fixes the scene: the goal "
          "fails with the reason",
          "[observer]") {
  SECTION("0 at the prompt") {
    cell c({mm::basic_reach("fuse")});
    c.scene.erase(c.scene.begin());
    c.act = [](const command& x) {
      return x.what == kind::ask_user
               ? outcome::failure(errc::cancelled, "the user typed 0")
               : outcome::success();
    };
    c.run(c.g.start("rea", {"fuse"}));
    REQUIRE(c.g.now() == state::failed);
    CHECK(c.g.reason() == "the user gave up (the user typed 0)");
  }
  SECTION("1 at every prompt, the fuse still missing") {
    cell c({mm::basic_reach("fuse")});
    c.scene.erase(c.scene.begin());
    c.run(c.g.start("rea", {"fuse"}));
    REQUIRE(c.g.now() == state::failed);
    // Two explorations, then the reason memory gave.
    int prompts = 0;
    for (const auto& x : c.done)
      prompts += x.what == kind::ask_user;
    CHECK(prompts == goal_options{}.max_explorations);
    CHECK_THAT(c.g.reason(), Catch::StartsWith("no relevant memory after fin "
                                               "failed"));
  }
}

TEST_CASE("observer: unknown words and wrong goals are refused with what is "
          "expected",
          "[observer]") {
  goal g(vocab());
  CHECK_THROWS_WITH(g.start("foo", {"comf"}),
                    Catch::Contains("unknown verb 'foo'")
                      && Catch::Contains("asm"));
  CHECK_THROWS_WITH(g.start("asm", {"cmof"}),
                    Catch::Contains("unknown noun 'cmof'")
                      && Catch::Contains("comf"));
  CHECK_THROWS_WITH(g.start("asm", {}), Catch::Contains("one noun"));
  CHECK_THROWS_WITH(g.start("pnp", {"fuse", "stan"}),
                    Catch::Contains("not 2 nouns"));
  CHECK(g.now() == state::idle);
  g.start("asm", {"comf"});
  CHECK_THROWS_WITH(g.start("rea", {"fuse"}), Catch::Contains("already"));
  // Answers that do not answer the outstanding command.
  CHECK_THROWS_AS(g.on_plan({}), std::logic_error);
  CHECK_THROWS_AS(g.on_primitive(outcome::success()), std::logic_error);
  neural::vocabulary v = vocab();
  v.body.pop_back();
  CHECK_THROWS_WITH(goal(v), Catch::Contains("no body state 'help_fail'"));
}

namespace {

// A plan by hand: steps of (action, nouns).
plan_result plan_of(std::vector<std::pair<int, std::vector<std::string>>> steps,
                    bool sub_goal_first = false) {
  plan_result p;
  p.found = true;
  p.reward = 2;
  p.why = "by hand";
  for (auto& [a, nouns] : steps) {
    plan_step s;
    s.action = a;
    for (const auto& n : nouns)
      s.objects.push_back(mm::object_code(n));
    p.steps.push_back(s);
  }
  if (sub_goal_first)
    p.steps[0].sub_goal = true;
  p.sources = {{1, 2, 3}};
  return p;
}

} // namespace

TEST_CASE("observer: a verb without an executor fails its step, not the "
          "goal's machinery",
          "[observer]") {
  goal g(vocab());
  std::optional<command> c = g.start("asm", {"comf"});
  c = g.on_scene({{"fuse#1", "fuse", {0.5, 0, 0.02}, 0}});
  REQUIRE(c->what == kind::ask_plan);
  c =
    g.on_plan(plan_of({{mm::act::stack, {"fuse"}}, {mm::act::terminate, {}}}));
  // stac has no executor: the step failed, memory is asked again.
  REQUIRE(c);
  CHECK(c->what == kind::ask_plan);
  CHECK(g.now() == state::replanning);
  const auto r = g.take_reports();
  bool said = false;
  for (const auto& x : r)
    said = said
           || (x.what == report::kind::step_done && !x.ok
               && x.text.find("no executor for 'stac'") != std::string::npos);
  CHECK(said);
  c =
    g.on_plan(plan_of({{mm::act::grasp, {"fuse"}}, {mm::act::terminate, {}}}));
  REQUIRE(c->what == kind::grasp);
  CHECK_FALSE(g.on_primitive(outcome::success()));
  CHECK(g.now() == state::done);
}

TEST_CASE("observer: a sub-goal is planned and run inside its parent, "
          "depth-limited",
          "[observer]") {
  goal_options o;
  o.max_depth = 1;
  goal g(vocab(), o);
  std::optional<command> c = g.start("asm", {"comf"});
  c = g.on_scene({{"fuse#1", "fuse", {0.5, 0, 0.02}, 0}});
  // Step 1 is the sub-goal "rea fuse", step 2 terminate.
  c = g.on_plan(
    plan_of({{mm::act::reach, {"fuse"}}, {mm::act::terminate, {}}}, true));
  REQUIRE(c->what == kind::ask_plan);
  CHECK(c->query.goal_action == mm::act::reach);
  CHECK(c->query.goal_object == mm::object_code("fuse"));
  // Its plan: a sub-goal again, deeper than allowed: that step fails.
  c = g.on_plan(plan_of({{mm::act::search, {"fuse"}}}, true));
  REQUIRE(c->what == kind::ask_plan); // replanning the sub-goal
  c =
    g.on_plan(plan_of({{mm::act::reach, {"fuse"}}, {mm::act::terminate, {}}}));
  REQUIRE(c->what == kind::reach);
  c = g.on_primitive(outcome::success());
  // The sub-goal ended with its terminate; the parent's terminate ends all.
  CHECK_FALSE(c);
  CHECK(g.now() == state::done);
  int depth1 = 0;
  for (const auto& r : g.take_reports())
    depth1 += r.depth == 1;
  CHECK(depth1 > 0);
}

TEST_CASE("observer: a lost service: the PlaceMap is refreshed and the step "
          "runs again, too many losses fail the goal with the reason",
          "[observer]") {
  goal g(vocab());
  std::optional<command> c = g.start("asm", {"comf"});
  const std::vector<seen_object> scene = {{"fuse#1", "fuse", {0.5, 0, 0.02}, 0},
                                          {"stan#1", "stan", {0.6, 0.1, 0}, 0}};
  c = g.on_scene(scene);
  c = g.on_plan(plan_of({{mm::act::align_insert, {"fuse", "stan"}}}));
  REQUIRE(c->what == kind::grasp); // not held yet
  c = g.on_primitive(outcome::success());
  REQUIRE(c->what == kind::align);
  // The align service crashes mid-insertion.
  c = g.on_lost("align restarted");
  REQUIRE(c->what == kind::look);
  CHECK(g.now() == state::looking);
  c = g.on_scene(scene);
  REQUIRE(c->what == kind::align); // still held: align again
  c = g.on_lost("align timed out");
  c = g.on_scene(scene);
  REQUIRE(c->what == kind::align);
  // A third loss is one too many.
  CHECK_FALSE(g.on_lost("align restarted again"));
  CHECK(g.now() == state::failed);
  CHECK_THAT(g.reason(), Catch::Contains("lost a service 3 times")
                           && Catch::Contains("align restarted again"));
}

TEST_CASE("observer: a lost memory service gets the same request again, a "
          "deadline ends the goal",
          "[observer]") {
  goal g(vocab());
  g.start("rea", {"fuse"});
  auto c = g.on_scene({{"fuse#1", "fuse", {0.5, 0, 0.02}, 0}});
  REQUIRE(c->what == kind::ask_plan);
  const auto again = g.on_lost("memory restarted");
  REQUIRE(again);
  CHECK(again->what == kind::ask_plan);
  CHECK(again->query.goal_object == c->query.goal_object);
  g.on_deadline();
  CHECK(g.now() == state::failed);
  CHECK_THAT(g.reason(), Catch::Contains("deadline"));
  CHECK_FALSE(g.on_lost("late"));
  CHECK_THROWS_AS(g.on_plan({}), std::logic_error);
}

TEST_CASE("observer: the body states are disjoint and keep the original's "
          "search, reach and grasp codes",
          "[observer]") {
  const goal g(vocab());
  CHECK(g.body_state("search_ok") == mm::body::search_ok);
  CHECK(g.body_state("search_fail") == mm::body::search_fail);
  CHECK(g.body_state("reach_ok") == mm::body::reach_ok);
  CHECK(g.body_state("reach_fail") == mm::body::reach_fail);
  CHECK(g.body_state("grasp_ok") == mm::body::grasp_ok);
  CHECK(g.body_state("grasp_fail") == mm::body::grasp_fail);
  neural::vocabulary v = vocab();
  v.body[1].units.push_back(18); // search_fail takes one of search_ok's
  CHECK_THROWS_WITH(neural::validate(v),
                    Catch::Contains("already codes 'search_ok'"));
}

TEST_CASE("observer: manual 5.2, a single known verb runs its primitive when "
          "memory has no plan for it",
          "[observer]") {
  // The reach-only memory knows no grasp and no push.
  cell grasp({mm::basic_reach("fuse")});
  grasp.run(grasp.g.start("grsp", {"fuse"}));
  CHECK(grasp.g.now() == state::done);
  CHECK(grasp.kinds()
        == std::vector<kind>{kind::look, kind::ask_plan, kind::grasp});
  CHECK(grasp.done[2].object == "fuse#1");
  cell push({mm::basic_reach("fuse")});
  push.run(push.g.start("push", {"stan"}));
  CHECK(push.g.now() == state::done);
  // The hand closes first: a closed hand pushes.
  REQUIRE(push.done.size() == 4);
  CHECK(push.done[2].what == kind::close_hand);
  CHECK(push.done[3].what == kind::push);
  // The stroke, the stand's footprint not known: from 2.5 cm behind its
  // centre, 6 cm sideways (+y).
  CHECK(push.done[3].from_m.x() == Approx(0.60));
  CHECK(push.done[3].from_m.y() == Approx(0.15 - 0.025));
  CHECK(push.done[3].to_m.y() == Approx(0.15 - 0.025 + 0.06));
  CHECK(push.g.present()[0].body == push.g.body_state("push_ok"));
  // Known (16 x 10 cm, turned by 90 deg: its length along y): from 1 cm
  // behind its back face.
  cell footprint({mm::basic_reach("fuse")});
  footprint.scene[1].size_m = {0.16, 0.10, 0.04};
  footprint.scene[1].yaw_rad = M_PI / 2;
  footprint.run(footprint.g.start("push", {"stan"}));
  REQUIRE(footprint.done.size() == 4);
  CHECK(footprint.done[3].from_m.y() == Approx(0.15 - 0.08 - 0.01));
  CHECK(footprint.done[3].to_m.y() == Approx(0.15 - 0.09 + 0.06));
  // A verb that is no single primitive (asm) still needs a memory.
  cell assemble({mm::basic_reach("fuse")});
  assemble.run(assemble.g.start("asm", {"comf"}));
  CHECK(assemble.g.now() == state::failed);
  CHECK_THAT(assemble.g.reason(), Catch::Contains("no relevant memory for "
                                                  "'asm comf'"));
  // And after a failure no plan means no plan: a grasp that slips fails.
  cell slips({mm::basic_reach("fuse")});
  slips.act = [](const command& x) {
    return x.what == kind::grasp
             ? outcome::failure(errc::grasp_failed, "it slipped")
             : outcome::success();
  };
  slips.run(slips.g.start("grsp", {"fuse"}));
  CHECK(slips.g.now() == state::failed);
  CHECK_THAT(slips.g.reason(), Catch::Contains("after grsp fuse failed"));
}

TEST_CASE("observer: a goal whose effect holds already is done at once",
          "[observer]") {
  // The fuse sits in hole 1 of the stand (its frame, the bottom's centre,
  // 12 mm below the entry), as vision sees an inserted fuse.
  cell in({mm::basic_reach("fuse"), mm::fuse_box_assembly()});
  in.scene[1].holes_m = {{0.56, 0.17, 0.04}, {0.60, 0.17, 0.04}};
  in.scene[0].at_m = {0.601, 0.169, 0.028};
  in.run(in.g.start("asm", {"comf"}));
  CHECK(in.g.now() == state::done);
  // Looked, planned, and nothing else: no grasp, no help asked.
  CHECK(in.kinds() == std::vector<kind>{kind::look, kind::ask_plan});
  const auto reports = in.g.take_reports();
  REQUIRE_FALSE(reports.empty());
  CHECK(reports.back().what == report::kind::done);
  CHECK_THAT(reports.back().text,
             Catch::Contains("asm comf already done: fuse#1 is in hole 1 of "
                             "stan#1"));
  CHECK_FALSE(in.g.learnt());
  // Beside the hole (5 mm off its axis), or above it: not done, it runs.
  for (const Eigen::Vector3d& at : {Eigen::Vector3d{0.605, 0.169, 0.028},
                                    Eigen::Vector3d{0.60, 0.17, 0.045}}) {
    cell out({mm::basic_reach("fuse"), mm::fuse_box_assembly()});
    out.scene[1].holes_m = {{0.60, 0.17, 0.04}};
    out.scene[0].at_m = at;
    out.run(out.g.start("asm", {"comf"}));
    CHECK(out.g.now() == state::done);
    CHECK(out.kinds().size() > 2);
  }
}
