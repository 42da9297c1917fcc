#include "actors/traced.hpp"

#include <algorithm>
#include <cstring>
#include <unordered_map>
#include <utility>
#include <vector>

#include <caf/actor_system.hpp>
#include <caf/atom.hpp>
#include <caf/local_actor.hpp>
#include <caf/node_id.hpp>
#include <caf/type_erased_tuple.hpp>
#include <caf/uniform_type_info_map.hpp>

#include "messages/atoms.hpp"

namespace darwin {

namespace {

// Names by type, atom and node, interned once per thread: the hot path
// looks them up without a lock (io::trace_interned never frees).
const std::string* type_of(const caf::local_actor& self,
                           const caf::type_erased_tuple& xs) {
  thread_local std::unordered_map<uint64_t, const std::string*> atoms;
  thread_local std::unordered_map<const void*, const std::string*> types;
  thread_local std::unordered_map<uint16_t, const std::string*> builtin;
  if (xs.size() == 0) {
    static const std::string* empty = io::trace_interned("()");
    return empty;
  }
  auto rtti = xs.type(0);
  if (rtti.first == caf::type_nr<caf::atom_value>::value) {
    const auto a = static_cast<uint64_t>(xs.get_as<caf::atom_value>(0));
    auto& hit = atoms[a];
    if (hit == nullptr)
      hit = io::trace_interned(xs.stringify(0)); // 'ping'
    return hit;
  }
  auto& hit = rtti.second != nullptr ? types[rtti.second] : builtin[rtti.first];
  if (hit == nullptr) {
    const auto& name = self.home_system().types().portable_name(rtti);
    hit = io::trace_interned(!name.empty()            ? name
                             : rtti.second != nullptr ? rtti.second->name()
                                                      : "?");
  }
  return hit;
}

const std::string* node_of(const caf::node_id& n) {
  thread_local std::vector<std::pair<caf::node_id, const std::string*>> seen;
  for (auto& [id, text] : seen)
    if (id == n)
      return text;
  seen.emplace_back(n, io::trace_interned(caf::to_string(n)));
  return seen.back().second;
}

// The content, cut to the record's buffer (the one costly part: CAF's
// stringify allocates; off with darwin.trace-content=false).
void content_of(const caf::type_erased_tuple& xs, io::plain_trace_record& r) {
  constexpr std::size_t cap = io::plain_trace_record::content_capacity;
  std::size_t n = 0;
  for (std::size_t i = 0; i < xs.size() && n < cap; ++i) {
    if (i > 0 && n + 2 <= cap) {
      r.content[n++] = ',';
      r.content[n++] = ' ';
    }
    const auto s = xs.stringify(i);
    const auto k = std::min(s.size(), cap - n);
    std::memcpy(r.content + n, s.data(), k);
    n += k;
  }
  if (n == cap)
    std::memcpy(r.content + cap - 3, "...", 3);
  r.content_size = static_cast<uint16_t>(n);
}

} // namespace

void trace_mailbox_element(io::trace_sink& sink, const caf::local_actor& self,
                           const caf::mailbox_element& x, bool content) {
  // The world's own control periods (one message each while the arm
  // moves) are not the system's traffic: the trajectory's request is.
  if (x.content().match_elements<period_atom>())
    return;
  io::plain_trace_record r;
  r.time_ns = io::trace_sink::now_ns();
  r.receiver_id = self.id();
  if (x.sender) {
    r.sender_id = x.sender->id();
    if (x.sender->node() != self.node())
      r.sender_node = node_of(x.sender->node());
  }
  const auto& xs = x.content();
  r.type = type_of(self, xs);
  if (content)
    content_of(xs, r);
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
  sink.record(r);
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
