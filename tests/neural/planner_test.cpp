#include <algorithm>
#include <utility>

#include <catch2/catch.hpp>

#include "neural/memory/planner.hpp"
#include "neural/memory/synthetic.hpp"

using namespace darwin::neural::memory;

namespace {

// Object-hub codes of the fuse-box world and the actions
// (docs/memory_and_hubs.md, The sheet).
const std::vector<int> fuse{38, 39, 40, 41}, stan{30, 31, 32}, comf{12, 13, 14},
  fbox{20, 21, 22};
constexpr int rea = 0, fin = 2, pnp = 4, help = 5, term = 6, asm_ = 9,
              align = 11;
const std::vector<int> search_ok{18, 19, 23}, search_fail{20, 21, 22},
  reach_ok{0, 1, 24}, done{28, 29, 30};

// The one-schema memory (numepi = 1): search, reach, terminate, reward 2.
std::vector<sheet_row> basic_reach() {
  return {{row_kind::action, {fin}},    {row_kind::body_state, search_ok},
          {row_kind::action, {rea}},    {row_kind::body_state, reach_ok},
          {row_kind::action, {term}},   {row_kind::reward, {2}},
          {row_kind::root_goal, {rea}}, {row_kind::goal_object, fuse}};
}

// What the robot learns in the manual's story (7.4): the search failed,
// it sought help, searched again, reached; reward #actions / 2 + 2 = 4.
std::vector<sheet_row> reach_with_help() {
  return {{row_kind::action, {fin}},    {row_kind::body_state, search_fail},
          {row_kind::action, {help}},   {row_kind::body_state, done},
          {row_kind::action, {fin}},    {row_kind::body_state, search_ok},
          {row_kind::action, {rea}},    {row_kind::body_state, reach_ok},
          {row_kind::action, {term}},   {row_kind::reward, {4}},
          {row_kind::root_goal, {rea}}, {row_kind::goal_object, fuse}};
}

// NewAsm "asm comf": pnp fuse stan, align fuse stan, reward typed 3.
std::vector<sheet_row> taught_assembly() {
  return {{row_kind::action, {pnp}},     {row_kind::object_arg, fuse},
          {row_kind::object_arg, stan},  {row_kind::action, {align}},
          {row_kind::object_arg, fuse},  {row_kind::object_arg, stan},
          {row_kind::action, {term}},    {row_kind::user_reward, {3}},
          {row_kind::root_goal, {asm_}}, {row_kind::goal_object, comf}};
}

std::vector<int> actions_of(const plan_result& r) {
  std::vector<int> a;
  for (const auto& s : r.steps)
    a.push_back(s.action);
  return a;
}

} // namespace

SCENARIO("the one-schema memory plans a reach and knows no recovery",
         "[neural][memory][planner]") {
  GIVEN("a memory holding only the basic reach") {
    episodic_memory mem;
    mem.store(encode(basic_reach()));
    WHEN("the user asks rea fuse with the fuse in the scene") {
      auto r = make_plan(mem, {rea, fuse, {fuse}, {}, {}});
      THEN("the plan is search, reach, terminate") {
        REQUIRE(r.found);
        CHECK(actions_of(r) == std::vector<int>{fin, rea, term});
        CHECK(r.reward == 2);
        CHECK(r.recalls >= 1);
      }
    }
    WHEN("the user asks rea fbox, an object no memory speaks of") {
      auto r = make_plan(mem, {rea, fbox, {}, {}, {}});
      THEN("the verb's schema still serves") {
        REQUIRE(r.found);
        CHECK(actions_of(r) == std::vector<int>{fin, rea, term});
      }
    }
    WHEN("the search failed and the basic plan was already sent") {
      auto sent = make_plan(mem, {rea, fuse, {}, {}, {}}).sources;
      auto r = make_plan(mem, {rea, fuse, {}, search_fail, sent});
      THEN("memory answers no relevant memory") {
        CHECK_FALSE(r.found);
        CHECK(r.steps.empty());
        CHECK_FALSE(r.why.empty());
      }
    }
    WHEN("the user asks a verb it has no memory of") {
      auto r = make_plan(mem, {asm_, comf, {}, {}, {}});
      THEN("no relevant memory") {
        CHECK_FALSE(r.found);
      }
    }
  }
}

SCENARIO("a learnt recovery is recalled in a new context",
         "[neural][memory][planner]") {
  GIVEN("the basic reach and the experience of seeking help") {
    episodic_memory mem;
    mem.store(encode(basic_reach()));
    mem.store(encode(reach_with_help()));
    WHEN("rea fbox fails at the search with an empty scene") {
      auto first = make_plan(mem, {rea, fbox, {}, {}, {}});
      REQUIRE(first.found);
      auto r = make_plan(mem, {rea, fbox, {}, search_fail, first.sources});
      THEN("the failure context recalls the recovery: no exploration; "
           "it goes on after the failed search it remembers") {
        REQUIRE(r.found);
        CHECK(actions_of(r) == std::vector<int>{help, fin, rea, term});
        CHECK(r.reward == 4);
        CHECK_THAT(r.why, Catch::Contains("going on after"));
      }
    }
    WHEN("the first request is made") {
      auto r = make_plan(mem, {rea, fuse, {fuse}, {}, {}});
      THEN("the shorter plan wins: less energy, more anticipated reward") {
        REQUIRE(r.found);
        CHECK(actions_of(r) == std::vector<int>{fin, rea, term});
      }
    }
  }
}

SCENARIO("a taught assembly is planned on the objects in the scene",
         "[neural][memory][planner]") {
  GIVEN("the taught asm comf and the basic reach") {
    episodic_memory mem;
    mem.store(encode(basic_reach()));
    mem.store(encode(taught_assembly()));
    WHEN("asm comf is asked with fuse and stand in the scene") {
      auto r = make_plan(mem, {asm_, comf, {fuse, stan}, {}, {}});
      THEN("pnp fuse stan, align fuse stan, terminate") {
        REQUIRE(r.found);
        CHECK(actions_of(r) == std::vector<int>{pnp, align, term});
        CHECK(r.steps[0].objects == std::vector<std::vector<int>>{fuse, stan});
        CHECK(r.steps[1].objects == std::vector<std::vector<int>>{fuse, stan});
      }
    }
    WHEN("a third object lies in the scene") {
      auto r = make_plan(mem, {asm_, comf, {fuse, stan, fbox}, {}, {}});
      THEN("an exploration row is added for it, before terminate") {
        REQUIRE(r.found);
        REQUIRE(r.steps.size() == 4);
        CHECK(r.steps[2].exploration);
        CHECK(r.steps[2].objects == std::vector<std::vector<int>>{fbox});
        CHECK(r.steps[3].action == term);
      }
    }
  }
}

TEST_CASE("the competition's rule: the stored number is an energy, and a "
          "failed goal never wins over one that succeeded",
          "[neural][memory][planner]") {
  // One function decides (schemas.hpp): less energy, more reward; a failed
  // goal's trace and a memory without a reward anticipate nothing.
  CHECK(anticipated_reward(2, 5) > anticipated_reward(3, 5));
  CHECK(anticipated_reward(3, 5) > anticipated_reward(3, 9));
  CHECK(anticipated_reward(failure_reward - 1, 5) > 0);
  CHECK(anticipated_reward(failure_reward, 3) == 0);
  CHECK(anticipated_reward(-1, 3) == 0);
  // A failed reach, short and with the larger number (the old rule, reward
  // + 1 per step, made it worth 28 against the success's 0.8).
  const std::vector<sheet_row> failed = {
    {row_kind::action, {rea}},    {row_kind::body_state, {3, 4}},
    {row_kind::action, {term}},   {row_kind::reward, {failure_reward}},
    {row_kind::root_goal, {rea}}, {row_kind::goal_object, fuse}};
  for (bool failure_first : {true, false}) {
    INFO("failure stored first: " << failure_first);
    episodic_memory mem;
    if (failure_first)
      mem.store(encode(failed));
    mem.store(encode(reach_with_help()));
    if (!failure_first)
      mem.store(encode(failed));
    auto r = make_plan(mem, {rea, fuse, {fuse}, {}, {}});
    REQUIRE(r.found);
    CHECK(r.reward == 4);
    CHECK(actions_of(r) == std::vector<int>{fin, rea, term});
    // Both were recalled: the failure competed and lost.
    bool failure_recalled = false;
    for (const auto& m : r.memories)
      failure_recalled = failure_recalled || m.reward == failure_reward;
    CHECK(failure_recalled);
  }
}

TEST_CASE("a plan goes on after the body state that matches the failure",
          "[neural][memory][planner]") {
  const auto rows = reach_with_help();
  auto acts = [](const std::vector<plan_step>& st) {
    std::vector<int> a;
    for (const auto& s : st)
      a.push_back(s.action);
    return a;
  };
  CHECK(acts(plan_steps_after(rows, search_fail))
        == std::vector<int>{help, fin, rea, term});
  CHECK(acts(plan_steps_after(rows, search_ok)) == std::vector<int>{rea, term});
  // More than half of each side: 2 of search_fail's 3 units match; one
  // does not.
  CHECK(acts(plan_steps_after(rows, {search_fail[0], search_fail[1]}))
        == std::vector<int>{help, fin, rea, term});
  CHECK(plan_steps_after(rows, {search_fail[0]}).empty());
  CHECK(plan_steps_after(rows, {}).empty());
  CHECK(plan_steps_after(rows, {41}).empty());
}

TEST_CASE("after a failure, a memory that met its body state is preferred to "
          "one of less energy that did not",
          "[neural][memory][planner]") {
  episodic_memory mem;
  mem.store(encode(basic_reach()));
  mem.store(encode(reach_with_help())); // reward 4, met search_fail
  const int obs = 10;
  mem.store(encode({{row_kind::action, {fin}},         // reward 3,
                    {row_kind::body_state, search_ok}, // never
                    {row_kind::action, {obs}},         // failed
                    {row_kind::action, {rea}},
                    {row_kind::body_state, reach_ok},
                    {row_kind::action, {term}},
                    {row_kind::reward, {3}},
                    {row_kind::root_goal, {rea}},
                    {row_kind::goal_object, fuse}}));
  const auto first = make_plan(mem, {rea, fuse, {}, {}, {}});
  REQUIRE(first.found);
  const auto again =
    make_plan(mem, {rea, fuse, {}, search_fail, first.sources});
  REQUIRE(again.found);
  CHECK(again.reward == 4);
  CHECK(actions_of(again) == std::vector<int>{help, fin, rea, term});
}

TEST_CASE("a learnt recovery replays as its straight path on a first "
          "request, and its recovery once the step fails again",
          "[neural][memory][planner]") {
  auto acts = [](const std::vector<plan_step>& st) {
    std::vector<int> a;
    for (const auto& s : st)
      a.push_back(s.action);
    return a;
  };
  CHECK(acts(straight_path(reach_with_help()))
        == std::vector<int>{fin, rea, term});
  CHECK(acts(straight_path(basic_reach())) == std::vector<int>{fin, rea, term});
  // The same step twice with the same body state is no failure.
  std::vector<sheet_row> twice = {
    {row_kind::action, {rea}},    {row_kind::body_state, reach_ok},
    {row_kind::action, {rea}},    {row_kind::body_state, reach_ok},
    {row_kind::action, {term}},   {row_kind::reward, {3}},
    {row_kind::root_goal, {rea}}, {row_kind::goal_object, fuse}};
  CHECK(acts(straight_path(twice)) == std::vector<int>{rea, rea, term});
  // Only the recovery in memory: the first plan is its straight path; when
  // the search fails, the same memory (sent once) gives its recovery; sent
  // twice, nothing more.
  episodic_memory mem;
  mem.store(encode(reach_with_help()));
  auto first = make_plan(mem, {rea, fuse, {fuse}, {}, {}});
  REQUIRE(first.found);
  CHECK(acts(first.steps) == std::vector<int>{fin, rea, term});
  auto again = make_plan(mem, {rea, fuse, {fuse}, search_fail, first.sources});
  REQUIRE(again.found);
  CHECK(acts(again.steps) == std::vector<int>{help, fin, rea, term});
  auto sent = first.sources;
  sent.insert(sent.end(), again.sources.begin(), again.sources.end());
  CHECK_FALSE(make_plan(mem, {rea, fuse, {fuse}, search_fail, sent}).found);
}

TEST_CASE("a memory whose recovery retries the failed step is sent each "
          "time that failure recurs, one that does something else twice",
          "[neural][memory][planner]") {
  const int grsp = 3, obs = 10;
  const std::vector<int> grasp_fail{6, 7, 8}, grasp_ok{3, 4, 5};
  // grsp fuse slipped, grsp fuse again held (a retry).
  const std::vector<sheet_row> retry = {
    {row_kind::action, {grsp}},         {row_kind::object_arg, fuse},
    {row_kind::body_state, grasp_fail}, {row_kind::action, {grsp}},
    {row_kind::object_arg, fuse},       {row_kind::body_state, grasp_ok},
    {row_kind::action, {term}},         {row_kind::reward, {3}},
    {row_kind::root_goal, {grsp}},      {row_kind::goal_object, fuse}};
  CHECK(recovery_retries(retry, grasp_fail));
  CHECK_FALSE(recovery_retries(retry, grasp_ok)); // term follows
  CHECK_FALSE(recovery_retries(retry, {41}));     // no such state
  CHECK_FALSE(recovery_retries(reach_with_help(), search_fail)); // help
  // The same with the grasp's object changed is no retry.
  auto other = retry;
  other[4] = {row_kind::object_arg, stan};
  CHECK_FALSE(recovery_retries(other, grasp_fail));
  // A failed fin recovered by obs: another action.
  const std::vector<sheet_row> look = {
    {row_kind::action, {fin}},         {row_kind::body_state, search_fail},
    {row_kind::action, {obs}},         {row_kind::action, {fin}},
    {row_kind::body_state, search_ok}, {row_kind::action, {term}},
    {row_kind::reward, {3}},           {row_kind::root_goal, {fin}},
    {row_kind::goal_object, fuse}};
  CHECK_FALSE(recovery_retries(look, search_fail));

  // Planned: the retry memory is sent a third and fourth time after the
  // grasp slips again; the look memory not a third time.
  for (const bool retries : {true, false}) {
    episodic_memory mem;
    const auto& rows = retries ? retry : look;
    mem.store(encode(rows));
    const int goal = retries ? grsp : fin;
    const auto& failed = retries ? grasp_fail : search_fail;
    auto first = make_plan(mem, {goal, fuse, {fuse}, {}, {}});
    REQUIRE(first.found);
    auto sent = first.sources;
    for (int again = 1; again <= 3; ++again) {
      auto next = make_plan(mem, {goal, fuse, {fuse}, failed, sent});
      INFO((retries ? "retry" : "look") << " memory, new plan " << again);
      REQUIRE(next.found == (retries || again == 1));
      if (!next.found)
        break;
      CHECK(next.steps.front().action == (retries ? grsp : obs));
      sent.insert(sent.end(), next.sources.begin(), next.sources.end());
    }
  }
}

TEST_CASE("the scene drops a memory's steps on absent objects, but never "
          "empties its plan",
          "[neural][memory][planner]") {
  episodic_memory mem;
  mem.store(encode(basic_reach()));
  mem.store(encode(taught_assembly()));
  SECTION("the stand is there, the fuse is not: pnp and ali are kept, and "
          "the robot's search for the fuse fails") {
    const auto r = make_plan(mem, {asm_, comf, {stan}, {}, {}});
    REQUIRE(r.found);
    CHECK(actions_of(r) == std::vector<int>{pnp, align, term});
  }
  SECTION("a memory whose only other step is a look at the stand: its "
          "grasp of the fuse is kept too") {
    episodic_memory m2;
    const int grsp = 1, obs = 10;
    m2.store(encode({{row_kind::action, {grsp}},
                     {row_kind::object_arg, fuse},
                     {row_kind::action, {obs}},
                     {row_kind::object_arg, stan},
                     {row_kind::action, {term}},
                     {row_kind::reward, {3}},
                     {row_kind::root_goal, {grsp}},
                     {row_kind::goal_object, fuse}}));
    const auto r = make_plan(m2, {grsp, fuse, {stan}, {}, {}});
    REQUIRE(r.found);
    CHECK(actions_of(r) == std::vector<int>{grsp, obs, term});
  }
  SECTION("both there: the same plan") {
    const auto r = make_plan(mem, {asm_, comf, {fuse, stan}, {}, {}});
    REQUIRE(r.found);
    CHECK(actions_of(r) == std::vector<int>{pnp, align, term});
  }
}

TEST_CASE("plan requests name bad hub neurons", "[neural][memory][planner]") {
  episodic_memory mem;
  mem.store(encode(basic_reach()));
  CHECK_THROWS_AS(make_plan(mem, {12, fuse, {}, {}, {}}), sheet_error);
  CHECK_THROWS_AS(make_plan(mem, {rea, {42}, {}, {}, {}}), sheet_error);
}

namespace {

// Like the original's own memories: the body state reached inside an
// encapsulated sub-goal (tags 46+48) after the sub-goal's row, and once
// written with the goal tag too (46+48+49).
std::vector<sheet_row> assembly_with_sub_goals() {
  return {
    {row_kind::sub_goal, {rea}},   {row_kind::sub_goal_state, reach_ok},
    {row_kind::action, {pnp}},     {row_kind::object_arg, fuse},
    {row_kind::object_arg, stan},  {row_kind::body_state, done},
    {row_kind::sub_goal, {align}}, {row_kind::goal_sub_goal_state, search_ok},
    {row_kind::action, {term}},    {row_kind::reward, {3}},
    {row_kind::root_goal, {asm_}}, {row_kind::goal_object, comf}};
}

} // namespace

SCENARIO("the original's rows with a sub-goal's body state are read, "
         "stored and planned",
         "[neural][memory][planner]") {
  const auto rows = assembly_with_sub_goals();
  const auto sheet = encode(rows);
  GIVEN("an episode with tags 46+48 and 46+48+49 rows") {
    THEN("it decodes to the same rows") {
      const auto back = decode(sheet);
      REQUIRE(back.size() == rows.size());
      for (std::size_t k = 0; k < rows.size(); ++k) {
        CHECK(back[k].kind == rows[k].kind);
        if (rows[k].kind != row_kind::root_goal)
          CHECK(back[k].payload == rows[k].payload);
      }
      CHECK(std::string{to_string(row_kind::sub_goal_state)}
            == "sub-goal's body state");
    }
    THEN("its goal cue is the root goal and the goal object alone") {
      const auto cue = goal_rows(sheet);
      for (int n : cue)
        CHECK((n / cols == 10 || n / cols == 11));
      CHECK(cue.size() == 3 + 2 + comf.size() + 2);
    }
    WHEN("it is stored and asm comf is asked") {
      episodic_memory mem;
      mem.store(encode(basic_reach()));
      mem.store(sheet);
      auto r = make_plan(mem, {asm_, comf, {fuse, stan}, {}, {}});
      THEN("the plan is its steps, the state rows left out") {
        REQUIRE(r.found);
        CHECK(actions_of(r) == std::vector<int>{rea, pnp, align, term});
        REQUIRE(r.steps.size() == 4);
        CHECK(r.steps[0].sub_goal);
        CHECK(r.steps[2].sub_goal);
        CHECK(r.steps[1].objects == std::vector<std::vector<int>>{fuse, stan});
        CHECK(r.reward == 3);
      }
    }
  }
}

namespace {

// The benchmark's plan requests (tests/bench/bench_memory.cpp) for every
// `step`-th of `count` episodes of synthetic world `seed`: (requests, right
// ones), right being the stored plan with the most reward per step.
std::pair<int, int> right_plans(unsigned seed, int count, std::size_t step) {
  synthetic_world world(seed);
  const auto episodes = world.episodes(count);
  episodic_memory mem;
  for (const auto& e : episodes)
    mem.store(encode(e));
  int plans = 0, right = 0;
  plan_workspace ws;
  for (std::size_t k = 0; k < episodes.size(); k += step) {
    const plan_query q = goal_query(episodes[k]);
    const auto best = best_stored_plan(episodes, q.goal_action, q.goal_object);
    const auto r = make_plan(mem, q, {}, ws);
    bool same = r.found && r.steps.size() == best.size();
    for (std::size_t i = 0; same && i < best.size(); ++i)
      same = r.steps[i].action == best[i].action;
    ++plans;
    right += same;
  }
  return {plans, right};
}

} // namespace

TEST_CASE("plans at scale: with 235 episodes every plan request gets the "
          "stored plan with the most reward per step for its verb and object",
          "[neural][memory][planner][scale]") {
  // The benchmark's plan requests (tests/bench/bench_memory.cpp), on its
  // worst seed before the goal's own memories led the competition (28 of 47
  // right then).
  const auto [plans, right] = right_plans(2, 235, 5);
  CHECK(plans == 47);
  CHECK(right == plans);
}

TEST_CASE("plans at scale: with 1000 episodes, hundreds of one verb, the "
          "goal's own memories are recalled before the fifteen kept",
          "[neural][memory][planner][scale]") {
  // Seed 2 at 1000 episodes (bench_memory --plans-only --sizes 1000): 49 %
  // right plans with 2000 context units and the cues in storage order;
  // 99 % (198 of 200) with 4000 and the goal's own object's cues first.
  // Every 20th request here: 50 of them.
  const auto [plans, right] = right_plans(2, 1000, 20);
  CHECK(plans == 50);
  CHECK(right >= 49);
}

TEST_CASE("a plan request's recalls in parallel give what one thread gives, "
          "whatever the thread count",
          "[neural][memory][planner]") {
  // The recalls run in one parallel region and are taken in the cues'
  // order as they finish: the memories kept, their order and the plan must
  // be the sequential ones (3 threads on 2 cores too: the kernel then sets
  // threads aside mid-recall).
  synthetic_world world(7);
  const auto episodes = world.episodes(100);
  episodic_memory mem;
  for (const auto& e : episodes)
    mem.store(encode(e));
  int compared = 0;
  for (std::size_t k = 0; k < episodes.size(); k += 9) {
    const plan_query q = goal_query(episodes[k]);
    // 15 memories at most (the default), and 3: the stop mid-cues.
    for (int most : {15, 3}) {
      planner_params one;
      one.threads = 1;
      one.max_memories = most;
      const auto want = make_plan(mem, q, one);
      REQUIRE(want.cues > 1);
      for (int threads : {2, 3, 8}) {
        planner_params p;
        p.threads = threads;
        p.max_memories = most;
        const auto got = make_plan(mem, q, p);
        CHECK(got.cues == want.cues);
        CHECK(got.recalls == want.recalls);
        REQUIRE(got.memories.size() == want.memories.size());
        for (std::size_t m = 0; m < want.memories.size(); ++m)
          CHECK(got.memories[m].sheet == want.memories[m].sheet);
        CHECK(got.sources == want.sources);
        REQUIRE(got.steps.size() == want.steps.size());
        for (std::size_t s = 0; s < want.steps.size(); ++s)
          CHECK(got.steps[s].action == want.steps[s].action);
        ++compared;
      }
    }
  }
  CHECK(compared == 72);
}
