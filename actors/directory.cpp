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

#include <string>
#include <vector>

#include <caf/actor_system.hpp>
#include <caf/typed_event_based_actor.hpp>

#include "actors/directory_internal.hpp"
#include "io/log/log.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace darwin {

namespace {

using namespace directory_detail;

// The remote fronts of every peer's services, spawned once at start.
void start_peers(directory_impl* self) {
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
}

void on_peer_down(directory_impl* self, const caf::down_msg& msg) {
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
}

// A service of this node: once all are in, the peers are dialed.
bool enter(directory_impl* self, std::string& name, caf::actor& who) {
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
}

caf::result<caf::actor> find(directory_impl* self, const std::string& name) {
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
  return make_error(errc::not_found, "no actor named '" + name + "' on node "
                                       + self->context().node
                                       + " (known: " + known + ")");
}

std::vector<std::string> names(directory_impl* self) {
  std::vector<std::string> out;
  for (auto& kv : self->state.entries)
    out.push_back(kv.first);
  for (auto& [peer, p] : self->state.peers)
    for (auto& kv : p.fronts)
      out.push_back(kv.first);
  return out;
}

// A peer's hello, checked: this node's hello, or why not.
caf::result<peer_hello> answer_hello(directory_impl* self, peer_hello& h) {
  auto& st = self->state;
  if (!st.ready)
    return make_error(errc::unavailable, "node '" + self->context().node
                                           + "' is still starting its "
                                             "services");
  auto i = st.peers.find(h.node);
  if (i == st.peers.end()) {
    std::string names;
    for (auto& kv : st.peers)
      names += (names.empty() ? "" : ", ") + kv.first;
    auto why =
      "node '" + h.node + "' is not a peer of node '" + self->context().node
      + "' in its deployment (peers: " + (names.empty() ? "none" : names) + ")";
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
}

std::vector<peer_status> peer_list(directory_impl* self) {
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
}

directory_actor::behavior_type directory_behavior(directory_impl* self) {
  start_peers(self);
  self->set_down_handler(
    [self](caf::down_msg& msg) { on_peer_down(self, msg); });
  return {
    [self](ping_atom) {
      return service_info{"directory", self->context().node, 0,
                          self->state.started_ns};
    },
    [self](register_atom, std::string& name, caf::actor& who) {
      return enter(self, name, who);
    },
    [self](lookup_atom, const std::string& name) { return find(self, name); },
    [self](lookup_atom) { return names(self); },
    [self](hello_atom, peer_hello& h) { return answer_hello(self, h); },
    [self](peers_atom) { return peer_list(self); },
    [self](dial_atom, const std::string& name) { dial(self, name); },
  };
}

} // namespace

directory_actor spawn_directory(caf::actor_system& sys, node_context_ptr ctx) {
  return sys.spawn<directory_impl>(std::move(ctx), std::string{"directory"},
                                   directory_impl::init_fn{directory_behavior});
}

} // namespace darwin
