#include "actors/traced.hpp"

#include <caf/actor_system.hpp>
#include <caf/atom.hpp>
#include <caf/local_actor.hpp>
#include <caf/node_id.hpp>
#include <caf/type_erased_tuple.hpp>
#include <caf/uniform_type_info_map.hpp>

namespace darwin {

namespace {

constexpr std::size_t max_content_chars = 160;

std::string type_of(const caf::local_actor& self,
                    const caf::type_erased_tuple& xs) {
  if (xs.size() == 0)
    return "()";
  auto rtti = xs.type(0);
  if (rtti.first == caf::type_nr<caf::atom_value>::value)
    return xs.stringify(0); // 'ping'
  const auto& name = self.home_system().types().portable_name(rtti);
  if (!name.empty())
    return name;
  return rtti.second != nullptr ? rtti.second->name() : "?";
}

std::string content_of(const caf::type_erased_tuple& xs) {
  std::string s;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (i > 0)
      s += ", ";
    s += xs.stringify(i);
    if (s.size() > max_content_chars) {
      s.resize(max_content_chars);
      s += "...";
      break;
    }
  }
  return s;
}

} // namespace

void trace_mailbox_element(io::trace_sink& sink, const caf::local_actor& self,
                           const caf::mailbox_element& x) {
  io::raw_trace_record r;
  r.time_ns = io::trace_sink::now_ns();
  r.receiver_id = self.id();
  if (x.sender) {
    r.sender_id = x.sender->id();
    if (x.sender->node() != self.node())
      r.sender_node = caf::to_string(x.sender->node());
  }
  const auto& xs = x.content();
  r.type = type_of(self, xs);
  r.content = content_of(xs);
  // (requester node, requester id, request number) joins both sides.
  if (x.mid.is_request()) {
    r.kind = "request";
    r.requester_id = r.sender_id;
    r.requester_node = r.sender_node;
    r.request_number = x.mid.request_id().integer_value();
  } else if (x.mid.is_response()) {
    r.kind = "response"; // the requester is the receiver of the response
    r.requester_id = self.id();
    r.request_number = x.mid.request_id().integer_value();
  }
  sink.record(std::move(r));
}

void trace_event(const node_context& ctx, const caf::local_actor& self,
                 std::string what, std::string detail) {
  if (!ctx.sink)
    return;
  io::raw_trace_record r;
  r.time_ns = io::trace_sink::now_ns();
  r.receiver_id = self.id();
  r.sender_id = self.id();
  r.type = std::move(what);
  r.kind = "event";
  r.content = std::move(detail);
  ctx.sink->record(std::move(r));
}

} // namespace darwin
