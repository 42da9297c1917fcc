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
#include "actors/traced.hpp"
#include "io/log/log.hpp"
#include "messages/interfaces.hpp"
#include "messages/registry.hpp"

namespace darwin {

/// A front's control messages, added to the child's interface.
using front_control =
  caf::typed_actor<caf::replies_to<restart_atom>::with<bool>,
                   caf::replies_to<fault_atom>::with<bool>>;

/// The typed handle of a front for interface `Iface`.
template <class Iface>
using front_actor = typename Iface::template extend_with<front_control>;

/// How to start (and restart) the actor behind a service.
template <class Iface>
struct service_spec {
  std::string name;
  /// Spawns generation `generation` of the child (not linked: the front
  /// monitors it).
  std::function<Iface(caf::local_actor* parent, const node_context_ptr& ctx,
                      uint32_t generation)>
    spawn;
};

template <class Iface>
struct front_state {
  Iface child;                ///< current generation, null while down
  caf::actor_addr child_addr; ///< to recognise its exit message
  bool child_down = false;    ///< it bounced a request: exit is on its way
  /// The child to stop when the front ends. Not a link: an exit message
  /// from an old generation would arrive after its down message and could
  /// not be told from a shutdown.
  std::shared_ptr<caf::actor> stop_on_exit = std::make_shared<caf::actor>();
  uint32_t generation = 0;
  std::deque<caf::actor_clock::time_point> restarts;
  bool escalated = false;
  bool restart_requested = false;
  uint32_t total_restarts = 0;
  std::string last_failure;
  /// Requests waiting for a child: how to send them, how to fail them.
  std::vector<std::pair<std::function<void()>, std::function<void(caf::error)>>>
    pending;
};

namespace detail {

template <class Iface>
using front_impl =
  traced_actor<front_state<Iface>, typename front_actor<Iface>::base>;

template <class Iface>
caf::error escalated_error(front_impl<Iface>* self) {
  auto& st = self->state;
  return make_error(errc::escalated,
                    std::string{self->actor_name()}
                      + " is out of service after "
                      + std::to_string(self->context().max_restarts)
                      + " restarts within the restart window; last failure: "
                      + st.last_failure);
}

/// Runs `job` now if a child serves, else queues it for the next one.
template <class Iface>
void dispatch(front_impl<Iface>* self, std::function<void()> job,
              std::function<void(caf::error)> fail) {
  auto& st = self->state;
  if (st.escalated)
    return fail(escalated_error(self));
  if (st.child && !st.child_down)
    return job();
  st.pending.emplace_back(std::move(job), std::move(fail));
}

template <class Iface, class Sig>
struct forward_case;

// Request/response signatures: forward with request(...).then(...).
template <class Iface, class... In, class... Out>
struct forward_case<Iface, caf::typed_mpi<caf::detail::type_list<In...>,
                                          caf::output_tuple<Out...>>> {
  static auto make(front_impl<Iface>* self) {
    return [self](In&... xs) -> caf::result<Out...> {
      auto rp = self->template make_response_promise<Out...>();
      auto args = std::make_tuple(std::move(xs)...);
      send_job(self, std::move(args), rp, 0);
      return rp;
    };
  }

  using promise = caf::typed_response_promise<Out...>;

  static void send_job(front_impl<Iface>* self, std::tuple<In...> args,
                       promise rp, int attempt) {
    auto job = [self, args, rp, attempt]() mutable {
      auto& st = self->state;
      auto gen = st.generation;
      auto on_value = [rp](Out&... ys) mutable {
        rp.deliver(std::move(ys)...);
      };
      auto on_error = [self, args, rp, attempt, gen](caf::error& e) mutable {
        // Never processed by the dead child: safe to resend to the next.
        // If that child is still the current one, its exit message is on
        // the way: mark it down so that the job waits for the restart.
        if (e == caf::sec::request_receiver_down && attempt < 3) {
          if (gen == self->state.generation)
            self->state.child_down = true;
          return send_job(self, std::move(args), rp, attempt + 1);
        }
        if (e.category() == caf::atom("system")
            && e != caf::sec::request_timeout) {
          rp.deliver(make_error(errc::internal,
                                std::string{self->actor_name()} + " generation "
                                  + std::to_string(gen)
                                  + " failed while handling this request: "
                                  + describe(e)));
          return;
        }
        rp.deliver(std::move(e));
      };
      std::apply(
        [&](auto&... a) {
          self->request(st.child, self->context().request_timeout, a...)
            .then(std::move(on_value), std::move(on_error));
        },
        args);
    };
    dispatch<Iface>(self, std::move(job),
                    [rp](caf::error e) mutable { rp.deliver(std::move(e)); });
  }
};

// Asynchronous signatures (reacts_to): forward with send.
template <class Iface, class... In>
struct forward_case<Iface, caf::typed_mpi<caf::detail::type_list<In...>,
                                          caf::output_tuple<void>>> {
  static auto make(front_impl<Iface>* self) {
    return [self](In&... xs) {
      auto args = std::make_tuple(std::move(xs)...);
      dispatch<Iface>(
        self,
        [self, args]() mutable {
          std::apply([&](auto&... a) { self->send(self->state.child, a...); },
                     args);
        },
        [](caf::error) {});
    };
  }
};

template <class Iface>
void report(front_impl<Iface>* self, const supervisor_actor& root) {
  auto& st = self->state;
  child_report r;
  r.name = self->actor_name();
  r.restarts = st.total_restarts;
  r.alive = static_cast<bool>(st.child);
  r.escalated = st.escalated;
  r.last_failure = st.last_failure;
  self->send(root, std::move(r));
}

template <class Iface>
void start_child(front_impl<Iface>* self, const service_spec<Iface>& spec) {
  auto& st = self->state;
  st.child = spec.spawn(self, self->context_ptr(), st.generation);
  st.child_addr = st.child.address();
  *st.stop_on_exit = caf::actor_cast<caf::actor>(st.child);
  self->monitor(st.child);
  st.child_down = false;
  auto jobs = std::move(st.pending);
  st.pending.clear();
  for (auto& job : jobs)
    job.first();
}

template <class Iface, class... Sigs>
typename front_actor<Iface>::behavior_type
front_behavior(front_impl<Iface>* self, caf::detail::type_list<Sigs...>) {
  return {
    forward_case<Iface, Sigs>::make(self)...,
    [self](restart_atom) {
      auto& st = self->state;
      if (!st.child)
        return false;
      st.restart_requested = true;
      self->send_exit(st.child, caf::exit_reason::kill);
      return true;
    },
    [self](fault_atom) {
      // The root supervisor lets this through only with darwin.debug.faults:
      // the child ends with an error, as when it throws.
      auto& st = self->state;
      if (!st.child)
        return false;
      self->send_exit(st.child, make_error(errc::internal,
                                           "debug fault injected into "
                                             + std::string{self->actor_name()}
                                             + " generation "
                                             + std::to_string(st.generation)));
      return true;
    },
  };
}

} // namespace detail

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
