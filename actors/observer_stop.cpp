/// @file
/// The observer's `stop` (docs/observer.md, A goal's life): the running goal
/// fails, "interrupted by the user", at once; robot_io halts the arm (the cell
/// within one control period) and takes no motion until the goal's last
/// request is back, so that a grasp or an alignment caught between two
/// motions does not go on.

#include <cstdio>

#include <caf/typed_event_based_actor.hpp>

#include "actors/lookup.hpp"
#include "actors/observer_internal.hpp"
#include "actors/observer_requests.hpp"
#include "actors/services.hpp"

namespace darwin::observer_detail {

namespace {

std::string where_text(const joint_state& s) {
  std::string out;
  for (double q : s.q) {
    char b[24];
    std::snprintf(b, sizeof b, "%s%.1f", out.empty() ? "" : " ",
                  q * 180.0 / 3.14159265358979323846);
    out += b;
  }
  return "the arm halted at joints " + out + " deg";
}

} // namespace

void resume_arm(observer_impl* self, const node_context_ptr&) {
  self->state.interrupted = 0;
  lookup<svc::robot_io>(
    self,
    [self](const svc::robot_io::handle& r) {
      self->send(r, resume_atom::value);
    },
    [](const caf::error&) {}); // no robot_io: nothing is latched
}

caf::result<std::string> interrupt(observer_impl* self,
                                   const node_context_ptr& ctx) {
  auto& st = self->state;
  std::string what = "no goal was running";
  if (st.goal && st.goal->on_interrupt()) {
    what =
      "goal " + std::to_string(st.current) + " (" + st.text + ") interrupted";
    // A request of the goal is out unless it waited for the user: the arm
    // moves again when that request is back (for_goal drops it).
    if (!st.asking)
      st.interrupted = st.current;
    st.asking = false;
    flush(self, ctx);
  }
  auto rp = self->make_response_promise<std::string>();
  ask<svc::robot_io>(
    self, ask_options{},
    [self, ctx, rp, what](joint_state& s) mutable {
      if (self->state.interrupted == 0)
        resume_arm(self, ctx);
      rp.deliver(what + "; " + where_text(s));
    },
    [self, ctx, rp, what](caf::error& e) mutable {
      if (self->state.interrupted == 0)
        resume_arm(self, ctx);
      rp.deliver(what + "; the arm could not be halted: " + describe(e));
    },
    stop_atom::value);
  return rp;
}

// The goal's console went away (a remote console that disconnected): a
// prompt it waits at, or reaches later, can get no answer, and the goal
// gives up at once instead of holding every other console off with
// `busy` until the answer timeout (#38 S11). A goal that asks nothing
// runs on to its end.
void on_client_down(observer_impl* self, const node_context_ptr& ctx,
                    const caf::down_msg& m) {
  auto& st = self->state;
  if (!st.client || m.source != st.client.address())
    return;
  st.client_gone = true;
  if (st.asking_reward) {
    on_reward_timeout(self, ctx, st.current, st.prompts);
    return;
  }
  give_up_unanswerable(self, ctx);
}

void give_up_unanswerable(observer_impl* self, const node_context_ptr& ctx) {
  auto& st = self->state;
  if (!st.goal || st.goal->finished() || !st.asking)
    return;
  st.asking = false;
  auto next = st.goal->on_primitive(ob::outcome::failure(
    errc::cancelled, "its console went away while it asked for help"));
  flush(self, ctx);
  perform(self, ctx, std::move(next));
}

} // namespace darwin::observer_detail
