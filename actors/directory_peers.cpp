/// @file
/// How a directory meets its peers (actors/directory.cpp's header says
/// the story): dialing through the middleman, the hello and its checks,
/// refusals and their retries.

#include <algorithm>
#include <chrono>
#include <set>
#include <string>

#include <caf/actor_system.hpp>
#include <caf/io/middleman.hpp>
#include <caf/openssl/manager.hpp>
#include <caf/typed_event_based_actor.hpp>

#include "actors/directory_internal.hpp"
#include "actors/remote_front.hpp"
#include "io/log/log.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace darwin::directory_detail {

namespace {

/// How long the dialing side waits before it tries a refused peer again.
constexpr auto refused_retry = std::chrono::seconds(5);

} // namespace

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

namespace {

/// Tries `p` again soon (a refusal stands meanwhile).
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

} // namespace

void dial(directory_impl* self, const std::string& name) {
  auto i = self->state.peers.find(name);
  if (i == self->state.peers.end() || i->second.state == peer_state::up)
    return;
  if (i->second.state == peer_state::waiting)
    set_state(i->second, peer_state::dialing, i->second.reason);
  const auto& spec = i->second.spec;
  // Each attempt, for people (and tests) that follow the retries; the
  // info and error lines say a failure once.
  log::debug("dialing peer '" + name + "' at " + address_of(spec));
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

} // namespace darwin::directory_detail
