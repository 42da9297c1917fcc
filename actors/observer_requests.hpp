#pragma once
/// @file
/// How the observer's files ask a service for the running goal: the reply
/// goes to the goal's core, whose next command is performed; a reply for a
/// goal that ended is dropped (actors/observer.cpp, observer_look.cpp).

#include <optional>

#include "actors/lookup.hpp"
#include "actors/observer_internal.hpp"
#include "actors/observer_messages.hpp"

namespace darwin::observer_detail {

/// Sends command `c` of the running goal to its service (actors/
/// observer.cpp).
void perform(observer_impl* self, const node_context_ptr& ctx,
             std::optional<ob::command> c);

/// Goal `id` still runs; else a reply of it is dropped (and, the stopped
/// goal's last request back, the arm resumed).
inline bool still_running(observer_impl* self, const node_context_ptr& ctx,
                          uint32_t id) {
  auto& st = self->state;
  if (st.goal && st.current == id && !st.goal->finished())
    return true;
  if (st.interrupted == id)
    resume_arm(self, ctx);
  return false;
}

// A reply handler for goal `id`: hands the reply (a T) to the core with f
// and performs the command it returns; a late reply, for a goal that
// ended, is dropped.
template <class T, class F>
auto for_goal(observer_impl* self, const node_context_ptr& ctx, uint32_t id,
              F f) {
  return [self, ctx, id, f](T& x) mutable {
    if (!still_running(self, ctx, id))
      return;
    auto& st = self->state;
    std::optional<ob::command> next;
    try {
      next = f(*st.goal, x);
    } catch (const std::exception& e) {
      next = st.goal->on_lost(std::string("observer: ") + e.what());
    }
    flush(self, ctx);
    perform(self, ctx, std::move(next));
  };
}

// Asks service S; the reply goes to on_reply, an error to the core as a
// loss or a failed primitive.
template <class S, class OnReply, class... Ts>
void ask_for_goal(observer_impl* self, const node_context_ptr& ctx,
                  bool primitive, OnReply on_reply, Ts... msgs) {
  const uint32_t id = self->state.current;
  auto on_error = for_goal<caf::error>(
    self, ctx, id, [primitive](ob::goal& g, caf::error& e) {
      const std::string who = std::string{S::name} + ": ";
      if (!primitive || observer_messages::is_loss(e))
        return g.on_lost(who + describe(e));
      // The outcome says the code: the service and its words.
      return g.on_primitive(ob::outcome::failure(observer_messages::code_of(e),
                                                 who + message_of(e)));
    });
  // A primitive makes many requests: four request timeouts before it is lost.
  ask<S>(self, ask_options{4 * ctx->request_timeout, errc::none, {}}, on_reply,
         on_error, msgs...);
}

/// look (actors/observer_look.cpp): the OPC's scene to goal `id`.
void look(observer_impl* self, const node_context_ptr& ctx, uint32_t id);

/// look_from_rest (actors/observer_look.cpp): the arm to its rest
/// posture unless it is there, then the OPC's scene to the goal.
void look_from_rest(observer_impl* self, const node_context_ptr& ctx,
                    uint32_t id);

} // namespace darwin::observer_detail
