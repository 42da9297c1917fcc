/// @file
/// The directory: a node's services by name, and its peers' (the other
/// nodes of a deployment). docs/distribution.md tells the story.
///
/// Peers meet through CAF's middleman: each node publishes its directory
/// on darwin.net.host:port; of each pair of nodes the one whose name sorts
/// later dials the other (asynchronously, through the middleman actor's
/// connect: never a blocking remote_actor on a CAF thread), checks the
/// published interface, and sends a hello: node name, message-set digest,
/// its services with their handles. The peer checks the same and answers
/// with its own. Each side hands the other's service handles to the remote
/// fronts (actors/remote_front.hpp) it spawned for them at start, which is
/// what a lookup returns. A lost peer (its directory's down message) is
/// dialed again by the side that dials; the other waits for its hello.
///
/// A refused peer (another build's message set, another node's name, a
/// service missing that the deployment places there) stays refused, its reason
/// given to every lookup of its services, until a hello of it is accepted: the
/// side that dials tries again every 5 s (the peer may be restarted with the
/// right build or deployment), the other waits for the peer's next hello.
/// Connection failures in between leave the refusal as it was. A failed TLS
/// handshake is retried every 5 s too (it needs new files), as a peer not
/// reached yet.

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <set>
#include <string>

#include <caf/actor_system.hpp>
#include <caf/after.hpp>
#include <caf/event_based_actor.hpp>
#include <caf/io/middleman.hpp>
#include <caf/openssl/manager.hpp>
#include <caf/typed_event_based_actor.hpp>

#include "actors/node.hpp"
#include "actors/remote_front.hpp"
#include "actors/traced.hpp"
#include "io/log/log.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace darwin {

namespace {

/// Where a peer stands (peer_status::state names it).
enum class peer_state { waiting, dialing, up, lost, refused };

const char* name_of(peer_state s) {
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

std::string address_of(const peer_spec& p) {
  return p.host + ":" + std::to_string(p.port);
}

void set_state(peer_link& p, peer_state state, std::string reason = {}) {
  p.state = state;
  p.reason = std::move(reason);
  p.since_ns = io::trace_sink::now_ns();
}

peer_hello my_hello(directory_impl* self) {
  peer_hello h;
  h.node = self->context().node;
  h.digest = self->state.digest;
  h.caf_node = caf::to_string(self->node());
  h.directory = caf::actor_cast<caf::actor>(self);
  for (const auto& name : self->context().actors)
    if (auto i = self->state.entries.find(name);
        i != self->state.entries.end()) {
      h.services.push_back(name);
      h.handles.push_back(i->second);
    }
  return h;
}

/// Why `h` cannot be peer `p`, or "".
std::string refusal(directory_impl* self, const peer_link& p,
                    const peer_hello& h) {
  if (h.digest != self->state.digest)
    return "node '" + h.node + "' runs another message set (digest " + h.digest
           + ", node '" + self->context().node + "' has " + self->state.digest
           + "): run the same darwin build on every node";
  if (h.services.size() != h.handles.size())
    return "node '" + h.node + "' sent a malformed hello";
  for (const auto& s : p.spec.services)
    if (std::find(h.services.begin(), h.services.end(), s) == h.services.end())
      return "node '" + h.node + "' does not host " + s
             + ", which the deployment places there";
  return {};
}

/// How long the dialing side waits before it tries a refused peer again.
constexpr auto refused_retry = std::chrono::seconds(5);

void refuse(directory_impl* self, peer_link& p, const std::string& why) {
  set_state(p, peer_state::refused, why);
  if (p.last_logged != why) {
    log::error("peer refused: " + why);
    p.last_logged = why;
  }
  trace_event(self->context(), *self, "peer refused", why);
  if (p.spec.dial) {
    p.retry = refused_retry;
    self->delayed_send(self, p.retry, dial_atom::value, p.spec.name);
  }
}

/// The peer's hello was checked: hand its services to their fronts.
void accept(directory_impl* self, peer_link& p, const peer_hello& h) {
  if (p.directory)
    self->demonitor(p.directory);
  p.directory = h.directory.address();
  self->monitor(h.directory);
  set_state(p, peer_state::up);
  p.retry = std::chrono::milliseconds(100);
  p.last_logged.clear();
  for (std::size_t k = 0; k < h.services.size(); ++k)
    if (auto f = p.fronts.find(h.services[k]); f != p.fronts.end())
      self->send(caf::actor_cast<remote_control>(f->second), up_atom::value,
                 h.handles[k]);
  if (auto& sink = self->context().sink)
    sink->name_node(h.caf_node, h.node);
  std::string list;
  for (const auto& s : h.services)
    list += (list.empty() ? "" : ", ") + s;
  log::info("peer '" + p.spec.name + "' up (" + address_of(p.spec)
            + "): " + list);
  trace_event(self->context(), *self, "peer up", p.spec.name + ": " + list);
}

void redial(directory_impl* self, peer_link& p, const std::string& why) {
  // A refusal stands until a hello is accepted.
  if (p.state != peer_state::refused)
    set_state(p, p.losses > 0 ? peer_state::lost : peer_state::dialing, why);
  if (p.last_logged != why) {
    log::info(
      "cannot reach peer '" + p.spec.name + "' at " + address_of(p.spec)
      + " yet (" + why + "): trying again every "
      + std::to_string(
        std::chrono::duration_cast<std::chrono::milliseconds>(p.retry).count())
      + " ms or so");
    p.last_logged = why;
  }
  self->delayed_send(self, p.retry, dial_atom::value, p.spec.name);
  if (p.retry < std::chrono::milliseconds(500)) // a slow retry stays slow
    p.retry =
      std::min<caf::timespan>(p.retry * 2, std::chrono::milliseconds(500));
}

void dial(directory_impl* self, const std::string& name) {
  auto i = self->state.peers.find(name);
  if (i == self->state.peers.end() || i->second.state == peer_state::up)
    return;
  if (i->second.state == peer_state::waiting)
    set_state(i->second, peer_state::dialing, i->second.reason);
  const auto& spec = i->second.spec;
  // Over TLS the openssl manager's middleman actor connects: both sides
  // present certificates of the deployment's CA.
  auto mm = self->context().tls()
              ? self->system().openssl_manager().actor_handle()
              : self->system().middleman().actor_handle();
  self
    ->request(mm, self->context().request_timeout, caf::connect_atom::value,
              spec.host, spec.port)
    .then(
      [self, name](const caf::node_id&, caf::strong_actor_ptr& ptr,
                   const std::set<std::string>& ifs) {
        auto& p = self->state.peers[name];
        if (!ptr)
          return redial(self, p, "nothing is published there");
        if (ifs != self->system().message_types<directory_actor>())
          return refuse(
            self, p,
            "what listens at " + address_of(p.spec)
              + " is not a darwin directory of this build ("
              + std::to_string(ifs.size()) + " message types, not "
              + std::to_string(
                self->system().message_types<directory_actor>().size())
              + ")");
        auto dir = caf::actor_cast<directory_actor>(ptr);
        self
          ->request(dir, self->context().request_timeout, hello_atom::value,
                    my_hello(self))
          .then(
            [self, name](peer_hello& h) {
              auto& p = self->state.peers[name];
              if (h.node != name)
                return refuse(self, p,
                              "the node at " + address_of(p.spec)
                                + " calls itself '" + h.node
                                + "', the deployment says '" + name + "'");
              if (auto why = refusal(self, p, h); !why.empty())
                return refuse(self, p, why);
              accept(self, p, h);
            },
            [self, name](caf::error& e) {
              auto& p = self->state.peers[name];
              // The peer refused this node: so does this node, and it
              // tries again slowly. Anything else (still starting) soon.
              if (is(e, errc::not_supported) || is(e, errc::not_found))
                return refuse(self, p, describe(e));
              redial(self, p, describe(e));
            });
      },
      [self, name](caf::error& e) {
        auto why = describe(e);
        // CAF says no more than this when TLS fails: say what it means.
        auto& p = self->state.peers[name];
        if (e == caf::sec::disconnect_during_handshake) {
          // A refused handshake is retried slowly: it needs new files.
          if (self->context().tls())
            p.retry = refused_retry;
          why += self->context().tls()
                   ? ": the TLS handshake failed - its certificate and this "
                     "node's must come from the same CA (darwin.net.tls-dir), "
                     "and both nodes must use TLS"
                   : ": it may use TLS (darwin.net.tls-dir) and this node "
                     "does not";
        }
        redial(self, p, why);
      });
}

directory_actor::behavior_type directory_behavior(directory_impl* self) {
  auto& st = self->state;
  st.digest = protocol_digest(self->system());
  const auto& ctx = self->context();
  for (const auto& spec : ctx.peers) {
    auto& p = st.peers[spec.name];
    p.spec = spec;
    for (const auto& s : spec.services)
      if (const auto* d = find_service(s))
        p.fronts[s] =
          d->remote(self, self->context_ptr(), s, spec.name, address_of(spec));
  }
  st.ready = ctx.actors.empty();
  self->set_down_handler([self](caf::down_msg& msg) {
    for (auto& [name, p] : self->state.peers) {
      if (msg.source != p.directory)
        continue;
      p.directory = nullptr;
      ++p.losses;
      set_state(p, peer_state::lost, describe(msg.reason));
      log::warn("peer '" + name + "' (" + address_of(p.spec)
                + ") lost: " + describe(msg.reason)
                + (p.spec.dial ? "; dialing it again"
                               : "; waiting for it to dial again"));
      trace_event(self->context(), *self, "peer lost",
                  name + ": " + describe(msg.reason));
      p.last_logged.clear();
      if (p.spec.dial)
        self->send(self, dial_atom::value, name);
    }
  });
  return {
    [self](ping_atom) {
      return service_info{"directory", self->context().node, 0,
                          self->state.started_ns};
    },
    [self](register_atom, std::string& name, caf::actor& who) {
      auto& st = self->state;
      st.entries[name] = std::move(who);
      if (!st.ready) {
        st.ready = true;
        for (const auto& a : self->context().actors)
          st.ready = st.ready && st.entries.count(a) > 0;
        if (st.ready)
          for (auto& [peer, p] : st.peers)
            if (p.spec.dial)
              dial(self, peer);
      }
      return true;
    },
    [self](lookup_atom, const std::string& name) -> caf::result<caf::actor> {
      auto& st = self->state;
      if (auto i = st.entries.find(name); i != st.entries.end())
        return i->second;
      for (auto& [peer, p] : st.peers)
        if (auto f = p.fronts.find(name); f != p.fronts.end()) {
          if (p.state == peer_state::refused)
            return make_error(errc::not_supported,
                              name + " is on node '" + peer
                                + "', which this node refused: " + p.reason);
          return f->second;
        }
      std::string known;
      for (auto& kv : st.entries)
        known += (known.empty() ? "" : ", ") + kv.first;
      for (auto& [peer, p] : st.peers)
        for (auto& kv : p.fronts)
          known += ", " + kv.first + "@" + peer;
      return make_error(errc::not_found, "no actor named '" + name
                                           + "' on node " + self->context().node
                                           + " (known: " + known + ")");
    },
    [self](lookup_atom) {
      std::vector<std::string> names;
      for (auto& kv : self->state.entries)
        names.push_back(kv.first);
      for (auto& [peer, p] : self->state.peers)
        for (auto& kv : p.fronts)
          names.push_back(kv.first);
      return names;
    },
    [self](hello_atom, peer_hello& h) -> caf::result<peer_hello> {
      auto& st = self->state;
      if (!st.ready)
        return make_error(errc::unavailable,
                          "node '" + self->context().node
                            + "' is still starting its services");
      auto i = st.peers.find(h.node);
      if (i == st.peers.end()) {
        std::string names;
        for (auto& kv : st.peers)
          names += (names.empty() ? "" : ", ") + kv.first;
        auto why = "node '" + h.node + "' is not a peer of node '"
                   + self->context().node + "' in its deployment (peers: "
                   + (names.empty() ? "none" : names) + ")";
        log::error("refused a hello: " + why);
        return make_error(errc::not_found, why);
      }
      auto& p = i->second;
      if (auto why = refusal(self, p, h); !why.empty()) {
        refuse(self, p, why);
        return make_error(errc::not_supported, why);
      }
      accept(self, p, h);
      return my_hello(self);
    },
    [self](peers_atom) {
      std::vector<peer_status> out;
      for (auto& [name, p] : self->state.peers) {
        peer_status s;
        s.node = name;
        s.host = p.spec.host;
        s.port = p.spec.port;
        s.dials = p.spec.dial;
        s.state = name_of(p.state);
        s.services = p.spec.services;
        s.losses = p.losses;
        s.since_ns = p.since_ns;
        s.reason = p.reason;
        out.push_back(std::move(s));
      }
      return out;
    },
    [self](dial_atom, const std::string& name) { dial(self, name); },
  };
}

} // namespace

directory_actor spawn_directory(caf::actor_system& sys, node_context_ptr ctx) {
  return sys.spawn<directory_impl>(std::move(ctx), std::string{"directory"},
                                   directory_impl::init_fn{directory_behavior});
}

} // namespace darwin
