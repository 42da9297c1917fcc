#include "messages/registry.hpp"

#include <caf/actor_system_config.hpp>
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

} // namespace darwin
