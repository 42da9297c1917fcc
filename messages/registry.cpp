#include "messages/registry.hpp"

#include <cstdint>
#include <cstdio>
#include <set>
#include <utility>

#include <caf/actor_system.hpp>
#include <caf/actor_system_config.hpp>
#include <caf/deep_to_string.hpp>
#include <caf/error.hpp>
#include <caf/sec.hpp>

#include "messages/type_ids.hpp"

namespace darwin {

const char* to_string(hub_kind x) {
  switch (x) {
  case hub_kind::action:
    return "action";
  case hub_kind::object:
    return "object";
  case hub_kind::body:
    return "body";
  case hub_kind::word:
    return "word";
  case hub_kind::colour:
    return "colour";
  case hub_kind::shape:
    return "shape";
  }
  return "unknown";
}

const char* to_string(progress_kind x) {
  switch (x) {
  case progress_kind::accepted:
    return "accepted";
  case progress_kind::plan_received:
    return "plan_received";
  case progress_kind::step_started:
    return "step_started";
  case progress_kind::step_done:
    return "step_done";
  case progress_kind::replanned:
    return "replanned";
  case progress_kind::explored:
    return "explored";
  case progress_kind::resumed:
    return "resumed";
  case progress_kind::prompt:
    return "prompt";
  case progress_kind::learnt:
    return "learnt";
  case progress_kind::done:
    return "done";
  case progress_kind::failed:
    return "failed";
  }
  return "unknown";
}

const char* to_string(prompt_kind x) {
  switch (x) {
  case prompt_kind::none:
    return "none";
  case prompt_kind::help:
    return "help";
  case prompt_kind::reward:
    return "reward";
  }
  return "unknown";
}

const char* to_string(answer_kind x) {
  switch (x) {
  case answer_kind::fixed:
    return "fixed";
  case answer_kind::give_up:
    return "give_up";
  case answer_kind::reward:
    return "reward";
  case answer_kind::self_reward:
    return "self_reward";
  case answer_kind::unclear:
    return "unclear";
  }
  return "unknown";
}

const char* to_string(pmp_goal x) {
  switch (x) {
  case pmp_goal::reach:
    return "reach";
  case pmp_goal::initialise:
    return "initialise";
  case pmp_goal::reach_curve:
    return "reach_curve";
  case pmp_goal::push:
    return "push";
  }
  return "unknown";
}

const char* to_string(gripper_action x) {
  switch (x) {
  case gripper_action::open:
    return "open";
  case gripper_action::close:
    return "close";
  case gripper_action::stop:
    return "stop";
  }
  return "unknown";
}

namespace {

std::string context_of(const caf::message& ctx) {
  if (ctx.empty())
    return {};
  if (ctx.match_element<std::string>(0))
    return ctx.get_as<std::string>(0);
  return caf::to_string(ctx);
}

} // namespace

void add_message_types(caf::actor_system_config& cfg) {
  cfg.add_message_types<caf::id_block::darwin>();
  cfg.add_error_category(
    errc_category, [](uint8_t code, caf::atom_value, const caf::message& ctx) {
      std::string s = "darwin::";
      s += to_string(static_cast<errc>(code));
      auto c = context_of(ctx);
      if (!c.empty()) {
        s += ": ";
        s += c;
      }
      return s;
    });
}

std::string describe(const caf::error& e) {
  if (!e)
    return "no error";
  if (e.category() == errc_category) {
    std::string s = "darwin::";
    s += to_string(static_cast<errc>(e.code()));
    auto c = context_of(e.context());
    if (!c.empty())
      s += ": " + c;
    return s;
  }
  if (e.category() == caf::atom("system")) {
    std::string s = "system::";
    s += caf::to_string(static_cast<caf::sec>(e.code()));
    auto c = context_of(e.context());
    if (!c.empty())
      s += ": " + c;
    return s;
  }
  return caf::to_string(e);
}

std::string message_of(const caf::error& e) {
  if (e && e.category() == errc_category) {
    auto c = context_of(e.context());
    if (!c.empty())
      return c;
  }
  return describe(e);
}

} // namespace darwin

namespace darwin {

namespace {

// FNV-1a, 64 bits: a stable digest (std::hash may differ between builds).
void mix(uint64_t& h, const std::string& s) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  h ^= 0xff; // a separator, so that "ab","c" differs from "a","bc"
  h *= 1099511628211ull;
}

// Each type of the block by name and by the shape of its default value
// (deep_to_string shows every field): a field added, removed or retyped
// changes the digest.
template <caf::type_id_t... Is>
void mix_block(uint64_t& h, std::integer_sequence<caf::type_id_t, Is...>) {
  constexpr auto first = caf::id_block::darwin::begin;
  (mix(h,
       std::string{caf::type_name_by_id<first + Is>::value} + "="
         + caf::deep_to_string(typename caf::type_by_id<first + Is>::type{})),
   ...);
}

template <class... Ifaces>
void mix_interfaces(uint64_t& h, const caf::actor_system& sys) {
  auto one = [&](const std::set<std::string>& sigs) {
    for (const auto& s : sigs)
      mix(h, s);
    mix(h, "|");
  };
  (one(sys.message_types<Ifaces>()), ...);
}

} // namespace

std::string protocol_digest(const caf::actor_system& sys) {
  uint64_t h = 14695981039346656037ull;
  mix_block(h, std::make_integer_sequence<caf::type_id_t,
                                          caf::id_block::darwin::end
                                            - caf::id_block::darwin::begin>{});
  mix_interfaces<directory_actor, supervisor_actor, hubs_actor, memory_actor,
                 pmp_actor, robot_io_actor, grasp_actor, align_actor,
                 vision_actor, world_actor, observer_actor, opc_actor>(h, sys);
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

} // namespace darwin
