#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include <caf/actor_system.hpp>
#include <caf/actor_system_config.hpp>
#include <caf/binary_deserializer.hpp>
#include <caf/binary_serializer.hpp>
#include <caf/deep_to_string.hpp>
#include <caf/message.hpp>

#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace {

struct registered_config : caf::actor_system_config {
  registered_config() { darwin::add_message_types(*this); }
};

// Serializes `msg` as a peer would and reads it back.
caf::expected<caf::message> round_trip(caf::actor_system& sys,
                                       const caf::message& msg) {
  std::vector<char> buf;
  caf::binary_serializer sink{sys, buf};
  auto copy = msg;
  if (auto err = sink(copy))
    return err;
  caf::message out;
  caf::binary_deserializer source{sys, buf};
  if (auto err = source(out))
    return err;
  return out;
}

template <class T>
void check_type(caf::actor_system& sys, const char* name, T value = T{}) {
  INFO("type " << name);
  auto msg = caf::make_message(std::move(value));
  auto back = round_trip(sys, msg);
  REQUIRE(back);
  REQUIRE(back->template match_elements<T>());
  CHECK(caf::to_string(*back) == caf::to_string(msg));
}

template <caf::type_id_t... Is>
std::size_t check_block(caf::actor_system& sys,
                        std::integer_sequence<caf::type_id_t, Is...>) {
  constexpr auto first = caf::id_block::darwin::begin;
  (check_type<typename caf::type_by_id<first + Is>::type>(
     sys, caf::type_name_by_id<first + Is>::value),
   ...);
  return sizeof...(Is);
}

} // namespace

TEST_CASE("every registered darwin type survives CAF's binary serializer",
          "[messages]") {
  registered_config cfg;
  caf::actor_system sys{cfg};
  constexpr auto n = caf::id_block::darwin::end - caf::id_block::darwin::begin;
  auto checked =
    check_block(sys, std::make_integer_sequence<caf::type_id_t, n>{});
  CHECK(checked == n);
  CHECK(n >= 39);
}

TEST_CASE("filled messages keep every field through serialization",
          "[messages]") {
  registered_config cfg;
  caf::actor_system sys{cfg};
  darwin::pmp_request req;
  req.goal = darwin::pmp_goal::reach_curve;
  req.execute = true;
  req.target_m = {-0.350, 0.080, 0.080};
  req.has_via = true;
  req.via_m = {-0.300, 0, 0.200};
  req.object_id = "fuse#1";
  check_type(sys, "pmp_request", req);

  darwin::plan p;
  p.found = true;
  p.steps = {{4, {{38, 39}, {30, 31}}, false, false}, {9, {}, true, true}};
  p.reward = 3;
  p.sources = {{3, {2, 43, 68}, "taught", ""}};
  p.why = "one memory won the object hub";
  p.cues = 4;
  p.recalls = 2;
  check_type(sys, "plan", p);

  darwin::plan_request pr;
  pr.goal_action = 9;
  pr.goal_object = {12, 13, 14};
  pr.scene = {{38, 39}, {30, 31, 32}};
  pr.body = {20, 21};
  pr.already_sent = {{0, {2, 43}, "", ""}};
  check_type(sys, "plan_request", pr);

  darwin::goal_progress gp{7,
                           darwin::progress_kind::prompt,
                           0,
                           true,
                           "the reward for what 'rea fuse' learnt",
                           {},
                           darwin::prompt_kind::reward};
  check_type(sys, "goal_progress", gp);
  darwin::user_answer ua{7, darwin::answer_kind::unclear, 0, "banana"};
  check_type(sys, "user_answer", ua);
  check_type(sys, "user_answer",
             darwin::user_answer{7, darwin::answer_kind::reward, 2, {}});

  darwin::scene s;
  s.objects.push_back(
    {"fuse#1", "fuse", {{0.5, 0.1, 0.02}, 1, 0, 0, 0}, 0.97, 123});
  s.stamp_ns = 99;
  check_type(sys, "scene", s);

  darwin::trace_record r{1,   "cell",    "a#1@cell", "b#2@cell",
                         "t", "request", "cell/1/1", "content"};
  check_type(sys, "trace_record", r);
}

TEST_CASE("a type missing from the registry fails the round trip",
          "[messages]") {
  // The guard works: without darwin's block, a peer cannot read our types.
  caf::actor_system_config cfg;
  caf::actor_system sys{cfg};
  auto msg = caf::make_message(darwin::vec3{1, 2, 3});
  auto back = round_trip(sys, msg);
  CHECK_FALSE((back && back->match_elements<darwin::vec3>()));
}

TEST_CASE("darwin errors render with their code and context", "[messages]") {
  auto e = darwin::make_error(darwin::errc::unreachable_target,
                              "target (0, 0, 5000) mm is outside the "
                              "learnt workspace");
  CHECK(darwin::is(e, darwin::errc::unreachable_target));
  CHECK(darwin::describe(e)
        == "darwin::unreachable_target: target (0, 0, 5000) mm is outside "
           "the learnt workspace");
  caf::error timeout = caf::sec::request_timeout;
  CHECK(darwin::describe(timeout) == "system::request_timeout");
}
