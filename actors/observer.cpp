/// @file
/// observer (docs/observer.md): one user goal at a time through the pure
/// core io::observer::goal. This actor only carries the core's commands to
/// the services (OPC, memory, PMP, grasp, align, robot_io) and their answers
/// back, sends the goal's progress to its client, keeps its deadline.

#include <algorithm>
#include <chrono>

#include <caf/typed_event_based_actor.hpp>

#include "actors/acting_common.hpp"
#include "actors/cell_messages.hpp"
#include "actors/hubs.hpp"
#include "actors/lookup.hpp"
#include "actors/observer_internal.hpp"
#include "actors/observer_messages.hpp"
#include "actors/observer_requests.hpp"
#include "actors/plan_messages.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/hubs/vocabulary_file.hpp"
#include "io/observer/goal.hpp"
#include "io/robot/align.hpp"

namespace darwin {

using namespace acting;
using namespace observer_messages;
using namespace observer_detail;

void observer_detail::perform(observer_impl* self, const node_context_ptr& ctx,
                              std::optional<ob::command> c) {
  if (!c)
    return;
  const uint32_t id = self->state.current;
  double& robot_s = self->state.robot_s;
  // A PMP reply (a reach, a push) or a gripper's: its robot time counts.
  auto pmp_done = for_goal<pmp_reply>(
    self, ctx, id, [&robot_s, what = c->text](ob::goal& g, pmp_reply& r) {
      robot_s += r.motion_s;
      return g.on_primitive(pmp_outcome(r, what));
    });
  auto gripper_done = for_goal<gripper_state>(
    self, ctx, id, [&robot_s](ob::goal& g, gripper_state& s) {
      robot_s += s.motion_s;
      return g.on_primitive(ob::outcome::success());
    });
  using k = ob::command::kind;
  switch (c->what) {
  case k::look:
    look(self, ctx, id);
    return;
  case k::look_from_rest:
    look_from_rest(self, ctx, id);
    return;
  case k::ask_plan:
    ask_for_goal<svc::memory>(self, ctx, false,
                              for_goal<plan>(self, ctx, id,
                                             [](ob::goal& g, plan& p) {
                                               return g.on_plan(result_of(p));
                                             }),
                              request_of(c->query));
    return;
  case k::reach:
    ask_for_goal<svc::pmp>(self, ctx, true, pmp_done,
                           reach_tcp(*self->state.bundle, c->to_m, c->object));
    return;
  case k::push:
    ask_for_goal<svc::pmp>(self, ctx, true, pmp_done,
                           push_of(*c, *self->state.bundle));
    return;
  case k::grasp:
    ask_for_goal<svc::grasp>(self, ctx, true, gripper_done, grasp_atom::value,
                             c->object);
    return;
  case k::release:
    ask_for_goal<svc::grasp>(self, ctx, true, gripper_done,
                             release_atom::value);
    return;
  case k::close_hand:
    ask_for_goal<svc::robot_io>(self, ctx, true, gripper_done,
                                gripper_command{gripper_action::close});
    return;
  case k::align:
    ask_for_goal<svc::align>(
      self, ctx, true,
      for_goal<align_report>(self, ctx, id,
                             [&robot_s](ob::goal& g, align_report& r) {
                               robot_s += r.motion_s;
                               return g.on_primitive(align_outcome(r));
                             }),
      align_atom::value, c->object, c->target);
    return;
  case k::propose: {
    hub_code body{hub_kind::body, "", {}, 0};
    for (int u : c->query.body)
      body.units.push_back(static_cast<uint16_t>(u));
    ask_for_goal<svc::hubs>(
      self, ctx, false,
      for_goal<hub_code>(
        self, ctx, id,
        [](ob::goal& g, hub_code& h) {
          return g.on_proposals({h.units.begin(), h.units.end()});
        }),
      explore_atom::value, body);
    return;
  }
  case k::ask_user:
    // The prompt went out with the reports; no answer in time gives up.
    self->state.asking = true;
    ++self->state.prompts;
    if (self->state.client_gone) {
      give_up_unanswerable(self, ctx);
      return;
    }
    self->delayed_send(self, options_of(ctx).answer_timeout,
                       deadline_atom::value, id, self->state.prompts);
    return;
  }
}

namespace {

observer_actor::behavior_type observer_behavior(observer_impl* self,
                                                node_context_ptr ctx) {
  self->set_down_handler(
    [self, ctx](caf::down_msg& m) { on_client_down(self, ctx, m); });
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](const user_goal& g,
                caf::actor progress_to) -> caf::result<goal_accepted> {
      auto& st = self->state;
      if (st.goal && (!st.goal->finished() || st.storing))
        return make_error(errc::busy,
                          "the observer is busy with goal "
                            + std::to_string(st.current)
                            + (st.storing ? " (storing what it learnt)" : "")
                            + "; one goal at a time");
      auto fresh = std::make_unique<ob::goal>(*st.vocab, st.options);
      ob::command first;
      try {
        first = fresh->start(g.verb, g.nouns);
      } catch (const std::invalid_argument& e) {
        return make_error(errc::unknown_word, e.what());
      }
      st.goal = std::move(fresh);
      st.current = st.next_id++;
      st.client = std::move(progress_to);
      st.client_gone = false;
      if (st.client)
        self->monitor(st.client);
      st.robot_s = 0;
      st.asking = false;
      st.learning = false;
      st.started = std::chrono::steady_clock::now();
      goal_accepted a{st.current, g.verb};
      for (const auto& n : g.nouns)
        a.text += " " + n;
      st.text = a.text;
      st.pending.reset();
      st.asking_reward = false;
      resume_arm(self, ctx); // a stop before may have left it latched
      auto rp = self->make_response_promise<goal_accepted>();
      rp.deliver(a); // before any progress
      self->delayed_send(self, options_of(ctx).goal_timeout,
                         deadline_atom::value, st.current);
      flush(self, ctx);
      perform(self, ctx, first);
      return rp;
    },
    [self](watch_atom, caf::actor w) {
      auto& ws = self->state.watchers;
      if (!w || std::find(ws.begin(), ws.end(), w) != ws.end())
        return;
      if (ws.size() >= max_watchers)
        ws.erase(ws.begin());
      ws.push_back(std::move(w));
    },
    [self, ctx](const user_answer& a) {
      if (on_reward_answer(self, ctx, a))
        return;
      auto& st = self->state;
      // Only while the user is asked: an answer never stands in for
      // another primitive's outcome.
      if (!st.goal || st.goal->finished() || a.goal != st.current || !st.asking)
        return;
      std::optional<ob::command> next;
      if (a.kind == answer_kind::fixed) {
        st.asking = false;
        next = st.goal->on_primitive(ob::outcome::success());
      } else if (a.kind == answer_kind::give_up) {
        st.asking = false;
        next = st.goal->on_primitive(
          ob::outcome::failure(errc::cancelled, "the user typed 0"));
      } else {
        goal_progress p{st.current,
                        progress_kind::prompt,
                        0,
                        false,
                        "type 1 (the scene is fixed) or 0 (give up), not '"
                          + answer_words(a) + "'",
                        {},
                        prompt_kind::help};
        send_progress(st, st.client, p);
        return;
      }
      flush(self, ctx);
      perform(self, ctx, std::move(next));
    },
    [self, ctx](stop_atom) { return interrupt(self, ctx); },
    [self, ctx](deadline_atom, uint32_t id, uint32_t prompt) {
      if (on_reward_timeout(self, ctx, id, prompt))
        return;
      auto& st = self->state;
      if (!st.goal || st.current != id || st.goal->finished() || !st.asking
          || prompt != st.prompts)
        return;
      st.asking = false;
      const auto s = std::chrono::duration_cast<std::chrono::seconds>(
                       options_of(ctx).answer_timeout)
                       .count();
      auto next = st.goal->on_primitive(ob::outcome::failure(
        errc::timeout, "no answer within " + std::to_string(s) + " s"));
      flush(self, ctx);
      perform(self, ctx, std::move(next));
    },
    [self, ctx](deadline_atom, uint32_t id) {
      auto& st = self->state;
      if (!st.goal || st.current != id || st.goal->finished())
        return;
      st.goal->on_deadline();
      flush(self, ctx);
    },
  };
}

service_launcher observer_launcher(const node_context_ptr& ctx) {
  auto shared = load_cell(ctx);
  const auto path = ctx->options<hubs_options>().vocabulary_path();
  auto vocab =
    std::make_shared<const neural::vocabulary>(io::load_vocabulary(path));
  const auto options = goal_options_of(options_of(ctx), *shared);
  ob::goal probe(*vocab, options); // the body states are all there
  auto init = [shared, vocab, options, ctx](observer_impl* self) {
    self->state.bundle = shared;
    self->state.vocab = vocab;
    self->state.options = options;
    self->state.incarnation =
      std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::system_clock::now().time_since_epoch())
        .count();
    return observer_behavior(self, ctx);
  };
  return make_service<observer_actor, observer_state>(svc::observer::name,
                                                      init)(ctx);
}

} // namespace

service_descriptor observer_descriptor() {
  return describe_service<svc::observer, observer_options>(
    "one user goal at a time, planned from memory and run "
    "through the cell's services; failures, exploration, learning "
    "(docs/observer.md)",
    observer_launcher, in_cell::yes);
}

} // namespace darwin
