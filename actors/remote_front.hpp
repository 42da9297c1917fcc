#pragma once
/// @file
/// The local stand-in of a service on another node of the deployment.
///
/// The directory spawns one per (peer, service) when the node starts, and
/// gives it out on lookup like a local service's front: callers never hold
/// a remote proxy. It forwards every request to the peer's service and
/// monitors it, because CAF 0.17 has no broken promise: a request to a
/// proxy of a dead node would wait its whole timeout. When the peer is lost
/// (kill -9: at once; a hung peer: after darwin.net.connection-timeout),
/// every request in flight fails at once with errc::unavailable naming the
/// node. While the peer is away, new requests wait for it to come back
/// (the directory hands the front the new handle with `up`), each for at
/// most the request timeout.
///
/// ```
///   (waiting) --up--> (serving) --peer lost: in-flight requests fail-->
///   (waiting) --up--> (serving) ...
/// ```

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <utility>

#include <caf/local_actor.hpp>
#include <caf/typed_actor.hpp>
#include <caf/typed_event_based_actor.hpp>

#include "actors/traced.hpp"
#include "io/log/log.hpp"
#include "io/trace/trace_sink.hpp"
#include "messages/interfaces.hpp"
#include "messages/registry.hpp"

namespace darwin {

/// What the directory tells a remote front: the peer's service is (back)
/// at this handle. And the front's own timer for a waiting request.
using remote_control = caf::typed_actor<caf::reacts_to<up_atom, caf::actor>,
                                        caf::reacts_to<expire_atom, uint64_t>>;

template <class Iface>
using remote_front_actor = typename Iface::template extend_with<remote_control>;

struct remote_front_state {
  std::string peer;    ///< the node hosting the service
  std::string address; ///< its host:port, for errors
  caf::actor remote;   ///< the peer's service (its front); null while away
  caf::actor_addr remote_addr;
  bool ever_up = false;
  int64_t lost_ns = 0;
  std::string lost_reason;
  uint64_t next_id = 0;
  /// Sent to the peer and not answered yet: how to fail each.
  std::map<uint64_t, std::function<void(caf::error)>> in_flight;
  /// Waiting for the peer: how to send each, how to fail it.
  std::map<uint64_t,
           std::pair<std::function<void()>, std::function<void(caf::error)>>>
    waiting;
};

namespace detail {

template <class Iface>
using remote_impl =
  traced_actor<remote_front_state, typename remote_front_actor<Iface>::base>;

inline std::string away_text(const remote_front_state& st,
                             const std::string& service) {
  if (!st.ever_up)
    return service + " is on node '" + st.peer + "' (" + st.address
           + "), which has not joined yet";
  const auto ago =
    static_cast<double>(io::trace_sink::now_ns() - st.lost_ns) / 1e9;
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.1f", ago);
  return service + " is on node '" + st.peer + "' (" + st.address + "), lost "
         + secs + " s ago (" + st.lost_reason + ") and not back";
}

/// Sends `job` now if the peer serves, else queues it until `up` or its
/// time runs out.
template <class Iface>
void remote_dispatch(remote_impl<Iface>* self, std::function<void()> job,
                     std::function<void(caf::error)> fail) {
  auto& st = self->state;
  if (st.remote)
    return job();
  const auto id = ++st.next_id;
  st.waiting.emplace(id, std::make_pair(std::move(job), std::move(fail)));
  self->delayed_send(self, self->context().request_timeout, expire_atom::value,
                     id);
}

template <class Iface, class Sig>
struct remote_case;

template <class Iface, class... In, class... Out>
struct remote_case<Iface, caf::typed_mpi<caf::detail::type_list<In...>,
                                         caf::output_tuple<Out...>>> {
  static auto make(remote_impl<Iface>* self) {
    return [self](In&... xs) -> caf::result<Out...> {
      auto rp = self->template make_response_promise<Out...>();
      auto args = std::make_tuple(std::move(xs)...);
      auto job = [self, args, rp]() mutable {
        auto& st = self->state;
        const auto id = ++st.next_id;
        st.in_flight.emplace(
          id, [rp](caf::error e) mutable { rp.deliver(std::move(e)); });
        // Only the first of the answer, the error and the peer's loss
        // delivers: each takes the request out of in_flight first.
        auto on_value = [self, id, rp](Out&... ys) mutable {
          if (self->state.in_flight.erase(id) > 0)
            rp.deliver(std::move(ys)...);
        };
        auto on_error = [self, id, rp](caf::error& e) mutable {
          if (self->state.in_flight.erase(id) > 0)
            rp.deliver(std::move(e));
        };
        std::apply(
          [&](auto&... a) {
            self
              ->request(caf::actor_cast<Iface>(st.remote),
                        self->context().request_timeout, a...)
              .then(std::move(on_value), std::move(on_error));
          },
          args);
      };
      remote_dispatch<Iface>(self, std::move(job), [rp](caf::error e) mutable {
        rp.deliver(std::move(e));
      });
      return rp;
    };
  }
};

template <class Iface, class... In>
struct remote_case<Iface, caf::typed_mpi<caf::detail::type_list<In...>,
                                         caf::output_tuple<void>>> {
  static auto make(remote_impl<Iface>* self) {
    return [self](In&... xs) {
      auto args = std::make_tuple(std::move(xs)...);
      remote_dispatch<Iface>(
        self,
        [self, args]() mutable {
          std::apply(
            [&](auto&... a) {
              self->send(caf::actor_cast<Iface>(self->state.remote), a...);
            },
            args);
        },
        [](caf::error) {});
    };
  }
};

template <class Iface, class... Sigs>
typename remote_front_actor<Iface>::behavior_type
remote_behavior(remote_impl<Iface>* self, const std::string& service,
                caf::detail::type_list<Sigs...>) {
  return {
    remote_case<Iface, Sigs>::make(self)...,
    [self](up_atom, caf::actor& remote) {
      auto& st = self->state;
      if (st.remote_addr)
        self->demonitor(st.remote_addr);
      st.remote = std::move(remote);
      st.remote_addr = st.remote.address();
      st.ever_up = true;
      self->monitor(st.remote);
      auto jobs = std::move(st.waiting);
      st.waiting.clear();
      for (auto& kv : jobs)
        kv.second.first();
    },
    [self, service](expire_atom, uint64_t id) {
      auto& st = self->state;
      auto i = st.waiting.find(id);
      if (i == st.waiting.end())
        return;
      auto fail = std::move(i->second.second);
      st.waiting.erase(i);
      fail(make_error(errc::unavailable, away_text(st, service)));
    },
  };
}

} // namespace detail

/// Spawns the stand-in of service `service` on node `peer` (at `address`),
/// linked to `parent` (the directory).
template <class Iface>
caf::actor spawn_remote_front(caf::local_actor* parent, node_context_ptr ctx,
                              const std::string& service,
                              const std::string& peer,
                              const std::string& address) {
  using impl = detail::remote_impl<Iface>;
  auto init = [service, peer, address](impl* self) {
    self->state.peer = peer;
    self->state.address = address;
    self->set_down_handler([self, service](caf::down_msg& msg) {
      auto& st = self->state;
      if (msg.source != st.remote_addr)
        return;
      st.remote = nullptr;
      st.remote_addr = nullptr;
      st.lost_ns = io::trace_sink::now_ns();
      st.lost_reason = describe(msg.reason);
      auto lost = std::move(st.in_flight);
      st.in_flight.clear();
      if (!lost.empty())
        log::warn(std::to_string(lost.size()) + " request(s) to " + service
                  + " failed: node '" + st.peer + "' was lost ("
                  + st.lost_reason + ")");
      for (auto& kv : lost)
        kv.second(make_error(errc::unavailable,
                             "node '" + st.peer + "' (" + st.address
                               + "), which hosts " + service
                               + ", was lost while it handled this request ("
                               + st.lost_reason + ")"));
    });
    return detail::remote_behavior<Iface>(self, service,
                                          typename Iface::signatures{});
  };
  return caf::actor_cast<caf::actor>(parent->spawn<impl, caf::linked>(
    std::move(ctx), service + "@" + peer, typename impl::init_fn{init}));
}

} // namespace darwin
