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

// The key of a message's first element's type: an atom by its value (a
// message type of its own in darwin), a type CAF numbers by that number,
// any other by its std::type_info.
uint64_t type_key(const caf::type_erased_tuple& xs,
                  const caf::rtti_pair& rtti) {
  constexpr uint64_t atom_bit = uint64_t{1} << 63;
  if (rtti.first == caf::type_nr<caf::atom_value>::value)
    return static_cast<uint64_t>(xs.get_as<caf::atom_value>(0)) | atom_bit;
  if (rtti.second != nullptr)
    return reinterpret_cast<uintptr_t>(rtti.second);
  return rtti.first;
}

// Names by type key, interned once per thread (io::trace_interned never
// frees); the actor's own cache in front of it.
const std::string* type_of(const caf::local_actor& self,
                           const caf::type_erased_tuple& xs,
                           trace_type_cache& cache) {
  if (xs.size() == 0) {
    static const std::string* empty = io::trace_interned("()");
    return empty;
  }
  const auto rtti = xs.type(0);
  const uint64_t key = type_key(xs, rtti);
  for (std::size_t k = 0; k < trace_type_cache::size; ++k)
    if (cache.keys[k] == key && cache.names[k] != nullptr)
      return cache.names[k];
  thread_local std::unordered_map<uint64_t, const std::string*> names;
  auto& hit = names[key];
  if (hit == nullptr) {
    if (rtti.first == caf::type_nr<caf::atom_value>::value) {
      hit = io::trace_interned(xs.stringify(0)); // 'ping'
    } else {
      const auto& name = self.home_system().types().portable_name(rtti);
      hit = io::trace_interned(!name.empty()            ? name
                               : rtti.second != nullptr ? rtti.second->name()
                                                        : "?");
    }
  }
  const std::size_t slot = cache.next++ % trace_type_cache::size;
  cache.keys[slot] = key;
  cache.names[slot] = hit;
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
                           const caf::mailbox_element& x, bool content,
                           trace_type_cache& cache) {
  // The world's own control periods (one message each while the arm
  // moves) are not the system's traffic: the trajectory's request is.
  if (x.content().match_elements<period_atom>())
    return;
  io::plain_trace_record r;
  r.time_ns = io::trace_sink::now_ns();
  r.receiver_id = self.id();
  if (x.sender) {
    r.sender_id = x.sender->id();
    // By reference: local_actor::node() returns a copy (two atomic
    // operations on its count), the control block its own.
    if (x.sender->node() != self.ctrl()->node())
      r.sender_node = node_of(x.sender->node());
  }
  const auto& xs = x.content();
  r.type = type_of(self, xs, cache);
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
