#pragma once
/// @file
/// One-for-one supervision with a stable handle.
///
/// A *front* is the only handle clients ever get for a service. It exposes
/// the child's own typed interface, spawns the child linked, traps its exit,
/// restarts it within a restart-intensity limit and forwards every request
/// to the current generation. Requests that were queued in a dying child
/// bounce with `request_receiver_down` (never processed, so safe to resend)
/// and are re-sent to the next generation; only the request that caused the
/// crash fails, with a clear error. After `max_restarts` restarts within
/// `restart_window` the front escalates: it reports to the node's root
/// supervisor and answers every request with `darwin::escalated`.
///
/// States of a front:
/// ```
///            spawn                 child exits, budget left
///   [start] ------> (serving) ----------------------------> (serving, gen+1)
///                       |
///                       | child exits, budget spent
///                       v
///                  (escalated): every request -> errc::escalated
/// ```

#include <algorithm>
#include <deque>
#include <functional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <caf/actor_clock.hpp>
#include <caf/exit_reason.hpp>
#include <caf/local_actor.hpp>
#include <caf/sec.hpp>
#include <caf/typed_actor.hpp>
#include <caf/typed_event_based_actor.hpp>

#include "actors/node.hpp"
#include "actors/supervisor_front.hpp"
#include "actors/traced.hpp"
#include "io/log/log.hpp"
#include "messages/interfaces.hpp"
#include "messages/registry.hpp"

namespace darwin {

/// Spawns a supervised service under `parent` (usually the root
/// supervisor) and returns its stable handle.
template <class Iface>
front_actor<Iface>
spawn_supervised(caf::local_actor* parent, node_context_ptr ctx,
                 service_spec<Iface> spec, supervisor_actor root) {
  using impl = detail::front_impl<Iface>;
  auto name = spec.name;
  auto init = [spec, root](impl* self) {
    // Our parent links to us: its exit is a shutdown. The child dies with
    // us through stop_on_exit, and the monitor tells us when it dies.
    self->set_exit_handler(
      [self](caf::exit_msg& msg) { self->quit(msg.reason); });
    self->attach_functor([stop = self->state.stop_on_exit] {
      if (*stop)
        caf::anon_send_exit(*stop, caf::exit_reason::kill);
    });
    self->set_down_handler([self, spec, root](caf::down_msg& msg) {
      auto& st = self->state;
      if (msg.source != st.child_addr)
        return;
      const auto& ctx = self->context();
      st.child = nullptr;
      st.child_addr = nullptr;
      bool requested = st.restart_requested;
      st.restart_requested = false;
      st.last_failure = requested ? "restart requested" : describe(msg.reason);
      auto now = self->clock().now();
      while (!st.restarts.empty()
             && now - st.restarts.front() > ctx.restart_window)
        st.restarts.pop_front();
      if (!requested && st.restarts.size() >= ctx.max_restarts) {
        st.escalated = true;
        trace_event(ctx, *self, "escalate",
                    std::string{self->actor_name()} + ": " + st.last_failure);
        log::error(std::string{self->actor_name()} + " escalated after "
                   + std::to_string(st.restarts.size())
                   + " restart(s): " + st.last_failure);
        // The root hears first: whoever is told "escalated" and then asks
        // for the status finds it there.
        detail::report(self, root);
        auto jobs = std::move(st.pending);
        st.pending.clear();
        for (auto& job : jobs)
          job.second(detail::escalated_error(self));
        return;
      }
      if (!requested)
        st.restarts.push_back(now);
      ++st.generation;
      ++st.total_restarts;
      trace_event(ctx, *self, "restart",
                  std::string{self->actor_name()} + " generation "
                    + std::to_string(st.generation) + " after "
                    + st.last_failure);
      (requested ? log::info : log::warn)(
        std::string{self->actor_name()} + " restarted as generation "
        + std::to_string(st.generation) + " after " + st.last_failure);
      detail::start_child(self, spec);
      detail::report(self, root);
    });
    detail::start_child(self, spec);
    detail::report(self, root);
    return detail::front_behavior<Iface>(self, typename Iface::signatures{});
  };
  return parent->spawn<impl, caf::linked>(std::move(ctx), std::move(name),
                                          typename impl::init_fn{init});
}

/// The usual service: a traced child whose state is `State` (which has a
/// `service_info info` member, filled here) and whose behavior comes from
/// `behavior`; children are named "NAME~GENERATION" in traces.
template <class Iface, class State>
service_factory make_service(std::string name,
                             std::function<typename Iface::behavior_type(
                               traced_actor<State, typename Iface::base>*)>
                               behavior) {
  using impl = traced_actor<State, typename Iface::base>;
  return [name, behavior](const node_context_ptr& ctx) -> service_launcher {
    return [name, behavior, ctx](caf::local_actor* parent,
                                 const supervisor_actor& root) -> caf::actor {
      service_spec<Iface> spec;
      spec.name = name;
      spec.spawn = [name, behavior](caf::local_actor* front,
                                    const node_context_ptr& c,
                                    uint32_t generation) -> Iface {
        auto init = [name, behavior, generation](impl* self) {
          auto& info = self->state.info;
          info.name = name;
          info.node = self->context().node;
          info.generation = generation;
          info.started_ns = io::trace_sink::now_ns();
          return behavior(self);
        };
        // Blocking work (solves, file syncs, sockets) on a thread of its
        // own when the node says so (darwin.detached), so that the other
        // services keep the shared scheduler threads.
        auto label = name + "~" + std::to_string(generation);
        const auto& d = c->detached;
        if (std::find(d.begin(), d.end(), name) != d.end())
          return front->spawn<impl, caf::detached>(
            c, std::move(label), typename impl::init_fn{init});
        return front->spawn<impl>(c, std::move(label),
                                  typename impl::init_fn{init});
      };
      return caf::actor_cast<caf::actor>(
        spawn_supervised<Iface>(parent, ctx, std::move(spec), root));
    };
  };
}

} // namespace darwin
