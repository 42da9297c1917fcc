#pragma once
/// @file
/// A front's insides (actors/supervisor.hpp tells what a front is): its
/// control messages and typed handle, how a child is started, the front's
/// state, and the forwarding of every request of the child's interface to
/// the current generation.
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

} // namespace darwin
