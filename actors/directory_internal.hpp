#pragma once
/// @file
/// The directory's state and its peer protocol, shared by
/// actors/directory.cpp (the behaviour: names, lookups, hellos) and
/// actors/directory_peers.cpp (dialing, checking, accepting and refusing
/// peers). Internal to the actors layer.

#include <chrono>
#include <map>
#include <string>

#include <caf/actor.hpp>
#include <caf/actor_addr.hpp>

#include "actors/node.hpp"
#include "actors/traced.hpp"
#include "io/trace/trace_sink.hpp"
#include "messages/interfaces.hpp"

namespace darwin::directory_detail {

/// Where a peer stands (peer_status::state names it).
enum class peer_state { waiting, dialing, up, lost, refused };

inline const char* name_of(peer_state s) {
  switch (s) {
  case peer_state::waiting:
    return "waiting";
  case peer_state::dialing:
    return "dialing";
  case peer_state::up:
    return "up";
  case peer_state::lost:
    return "lost";
  case peer_state::refused:
    return "refused";
  }
  return "?";
}

struct peer_link {
  peer_spec spec;
  peer_state state = peer_state::waiting;
  int64_t since_ns = io::trace_sink::now_ns();
  std::string reason;
  uint32_t losses = 0;
  caf::actor_addr directory; ///< the peer's, while up
  std::map<std::string, caf::actor> fronts;
  caf::timespan retry = std::chrono::milliseconds(100);
  std::string last_logged; ///< a failure is logged once, not per retry
};

struct directory_state {
  std::map<std::string, caf::actor> entries;
  std::map<std::string, peer_link> peers;
  std::string digest;
  bool ready = false; ///< every service of this node is registered
  int64_t started_ns = io::trace_sink::now_ns();
};

using directory_impl = traced_actor<directory_state, directory_actor::base>;

inline std::string address_of(const peer_spec& p) {
  return p.host + ":" + std::to_string(p.port);
}

inline void set_state(peer_link& p, peer_state state, std::string reason = {}) {
  p.state = state;
  p.reason = std::move(reason);
  p.since_ns = io::trace_sink::now_ns();
}

/// This node's hello: its name, digest, CAF node, services and handles.
peer_hello my_hello(directory_impl* self);

/// Why `h` cannot be peer `p`, or "".
std::string refusal(directory_impl* self, const peer_link& p,
                    const peer_hello& h);

/// `p` is refused for `why` (logged once); the dialing side tries again in
/// 5 s.
void refuse(directory_impl* self, peer_link& p, const std::string& why);

/// The peer's hello was checked: its services go to their fronts.
void accept(directory_impl* self, peer_link& p, const peer_hello& h);

/// Dials peer `name` (the side that dials; asynchronous).
void dial(directory_impl* self, const std::string& name);

} // namespace darwin::directory_detail
