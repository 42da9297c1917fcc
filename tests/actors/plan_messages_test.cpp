// The plan's one translation (actors/plan_messages.hpp): what memory
// answers and what the observer asks arrive as they were sent.

#include <catch2/catch.hpp>

#include "actors/plan_messages.hpp"

using namespace darwin;
namespace mm = darwin::neural::memory;

TEST_CASE("a plan and a plan request cross the messages unchanged",
          "[actors][plan]") {
  mm::plan_query q;
  q.goal_action = 9;
  q.goal_object = {12, 13, 14};
  q.scene = {{38, 39}, {30, 31, 32}};
  q.body = {20, 21};
  q.already_sent = {{2, 43, 68}};
  const auto back = query_of(request_of(q));
  CHECK(back.goal_action == q.goal_action);
  CHECK(back.goal_object == q.goal_object);
  CHECK(back.scene == q.scene);
  CHECK(back.body == q.body);
  CHECK(back.already_sent == q.already_sent);

  mm::plan_result r;
  r.found = true;
  r.steps = {{4, false, {{38, 39}, {30, 31}}, false}, {9, true, {}, true}};
  r.reward = 3;
  r.sources = {{2, 43, 68}};
  r.why = "one memory won the object hub";
  r.cues = 4;
  r.recalls = 2;
  const auto p = result_of(plan_of(r));
  CHECK(p.found);
  REQUIRE(p.steps.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(p.steps[k].action == r.steps[k].action);
    CHECK(p.steps[k].sub_goal == r.steps[k].sub_goal);
    CHECK(p.steps[k].objects == r.steps[k].objects);
    CHECK(p.steps[k].exploration == r.steps[k].exploration);
  }
  CHECK(p.reward == 3);
  CHECK(p.sources == r.sources);
  CHECK(p.why == r.why);
  CHECK(p.cues == 4);
  CHECK(p.recalls == 2);
}
