/// @file
/// observer (docs/observer.md): one user goal at a time through the pure
/// core io::observer::goal. This actor only carries the core's commands to
/// the services (OPC, memory, PMP, grasp, align) and their answers back,
/// sends the goal's progress to whoever gave it, and keeps its deadline.

#include <chrono>

#include <caf/typed_event_based_actor.hpp>

#include "actors/acting_common.hpp"
#include "actors/cell_messages.hpp"
#include "actors/observer_messages.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/hubs/vocabulary_file.hpp"
#include "io/observer/goal.hpp"
#include "io/robot/align.hpp"

namespace darwin {

namespace {

namespace ob = io::observer;
using namespace acting;
using namespace observer_messages;

struct observer_state {
  service_info info;
  std::shared_ptr<const cell_bundle> bundle;
  std::shared_ptr<const neural::vocabulary> vocab;
  ob::goal_options options;
  std::unique_ptr<ob::goal> goal;
  uint32_t next_id = 1;
  uint32_t current = 0;
  caf::actor client;    ///< who gave the goal: its progress goes there
  bool asking = false;  ///< the user was asked: user_answer answers
  uint32_t prompts = 0; ///< prompts of this goal: the answer timer's id
  double robot_s = 0;   ///< the goal's motions, robot time
  std::chrono::steady_clock::time_point started;
  /// This generation's start (ns since the epoch): with the node and the
  /// goal's number, the idempotency key of what a goal learnt.
  int64_t incarnation = 0;
  bool learning = false; ///< the goal's experience was taken
  bool storing = false;  ///< and memory has not answered yet: busy
};

using observer_impl = traced_actor<observer_state, observer_actor::base>;

void perform(observer_impl* self, const node_context_ptr& ctx,
             std::optional<ob::command> c);

void store_experience(observer_impl* self, const node_context_ptr& ctx,
                      episode e, const std::string& what, goal_progress end,
                      int attempt);

// Sends the core's new reports to the goal's client. When the goal has
// ended with something learnt, its last report (done or failed) waits
// until memory acknowledged the new episode (or refused it).
void flush(observer_impl* self, const node_context_ptr& ctx) {
  auto& st = self->state;
  if (!st.goal)
    return;
  const double wall =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - st.started)
      .count();
  auto reports = st.goal->take_reports();
  std::optional<ob::experience> learnt;
  std::string why_not;
  bool say_why_not = false;
  if (st.goal->finished() && !st.learning && !reports.empty()) {
    learnt = st.goal->learnt(&why_not);
    // A goal that explored and learnt nothing says why, before its end.
    say_why_not =
      !learnt && st.goal->explorations() > 0 && st.options.learn
      && (st.goal->now() == ob::state::done || st.options.store_failures);
  }
  std::optional<goal_progress> end;
  if (learnt) {
    st.learning = true;
    st.storing = true;
    end = progress_of(st.current, std::move(reports.back()), st.robot_s, wall);
    reports.pop_back();
  }
  for (std::size_t i = 0; i < reports.size(); ++i) {
    if (!st.client)
      break;
    if (say_why_not && i + 1 == reports.size())
      caf::anon_send(
        st.client, goal_progress{st.current, "learnt", 0, false, why_not, {}});
    caf::anon_send(st.client, progress_of(st.current, std::move(reports[i]),
                                          st.robot_s, wall));
  }
  if (!learnt)
    return;
  episode e;
  e.note = learnt->note;
  e.key = ctx->node + "/observer@" + std::to_string(st.incarnation) + "/goal "
          + std::to_string(st.current);
  std::string what = std::to_string(learnt->rows.size()) + " rows, "
                     + std::to_string(learnt->action_events)
                     + " actions, reward " + std::to_string(learnt->reward)
                     + (learnt->summary.empty() ? "" : "; " + learnt->summary);
  try {
    for (int n : neural::memory::encode(learnt->rows))
      e.active.push_back(static_cast<uint16_t>(n));
  } catch (const std::exception& err) {
    goal_progress p{st.current,
                    "learnt",
                    0,
                    false,
                    std::string("the experience does not fit the sheet: ")
                      + err.what(),
                    {}};
    st.storing = false;
    if (st.client) {
      caf::anon_send(st.client, p);
      caf::anon_send(st.client, *end);
    }
    return;
  }
  store_experience(self, ctx, std::move(e), what, std::move(*end), 0);
}

// Stores what the goal learnt through the memory service, then tells the
// client and sends the goal's end. A lost store (memory crashed or timed
// out) is tried once more with the same key: memory stores it once.
void store_experience(observer_impl* self, const node_context_ptr& ctx,
                      episode e, const std::string& what, goal_progress end,
                      int attempt) {
  auto client = self->state.client;
  const uint32_t goal = end.goal;
  auto tell = [self, client, end](goal_progress p) {
    self->state.storing = false;
    if (client) {
      caf::anon_send(client, std::move(p));
      caf::anon_send(client, end);
    }
  };
  auto on_error = [self, ctx, e, what, end, attempt, tell,
                   goal](caf::error& err) {
    if (attempt == 0 && is_loss(err)) {
      store_experience(self, ctx, e, what, end, 1);
      return;
    }
    tell(
      {goal,
       "learnt",
       0,
       false,
       "memory did not store the experience (" + what + "): " + describe(err),
       {}});
  };
  self
    ->request(caf::actor_cast<caf::actor>(*ctx->directory),
              ctx->request_timeout, lookup_atom::value, std::string{"memory"})
    .then(
      [self, ctx, e, what, tell, goal, on_error](caf::actor a) mutable {
        self
          ->request(caf::actor_cast<memory_actor>(a), ctx->request_timeout,
                    store_atom::value, e)
          .then(
            [tell, what, goal](uint32_t id) {
              tell({goal,
                    "learnt",
                    0,
                    true,
                    "stored the experience as episode " + std::to_string(id)
                      + " (" + what + ")",
                    {}});
            },
            on_error);
      },
      on_error);
}

// A reply handler for goal `id`: hands the reply (a T) to the core with f
// and performs the command it returns; a late reply, for a goal that
// ended, is dropped.
template <class T, class F>
auto for_goal(observer_impl* self, const node_context_ptr& ctx, uint32_t id,
              F f) {
  return [self, ctx, id, f](T& x) mutable {
    auto& st = self->state;
    if (!st.goal || st.current != id || st.goal->finished())
      return;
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

// Asks `name` through the directory; the reply goes to on_reply, an error
// to the core as a loss or a failed primitive.
template <class Handle, class OnReply, class... Ts>
void ask(observer_impl* self, const node_context_ptr& ctx,
         const std::string& name, bool primitive, OnReply on_reply,
         Ts... msgs) {
  const uint32_t id = self->state.current;
  auto on_error = for_goal<caf::error>(
    self, ctx, id, [name, primitive](ob::goal& g, caf::error& e) {
      const std::string why = name + ": " + describe(e);
      if (!primitive || is_loss(e))
        return g.on_lost(why);
      return g.on_primitive(ob::outcome::failure(code_name(e), why));
    });
  self
    ->request(caf::actor_cast<caf::actor>(*ctx->directory),
              ctx->request_timeout, lookup_atom::value, name)
    .then(
      [self, ctx, on_reply, on_error, msgs...](caf::actor a) mutable {
        // A primitive (a grasp, an insertion) makes many requests of its
        // own: it may take four request timeouts before it counts as lost.
        self
          ->request(caf::actor_cast<Handle>(a), 4 * ctx->request_timeout,
                    msgs...)
          .then(on_reply, on_error);
      },
      on_error);
}

void perform(observer_impl* self, const node_context_ptr& ctx,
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
    ask<opc_actor>(self, ctx, "opc", false,
                   for_goal<scene>(self, ctx, id,
                                   [self](ob::goal& g, scene& s) {
                                     return g.on_scene(
                                       seen_of(s, self->state.bundle->models));
                                   }),
                   scene_atom::value);
    return;
  case k::ask_plan:
    ask<memory_actor>(self, ctx, "memory", false,
                      for_goal<plan>(self, ctx, id,
                                     [](ob::goal& g, plan& p) {
                                       return g.on_plan(answer_of(p));
                                     }),
                      request_of(c->query));
    return;
  case k::reach:
    ask<pmp_actor>(self, ctx, "pmp", true, pmp_done,
                   reach_tcp(*self->state.bundle, c->to_m, c->object));
    return;
  case k::push:
    ask<pmp_actor>(self, ctx, "pmp", true, pmp_done,
                   push_of(*c, *self->state.bundle));
    return;
  case k::grasp:
    ask<grasp_actor>(self, ctx, "grasp", true, gripper_done, grasp_atom::value,
                     c->object);
    return;
  case k::release:
    ask<grasp_actor>(self, ctx, "grasp", true, gripper_done,
                     release_atom::value);
    return;
  case k::align:
    ask<align_actor>(
      self, ctx, "align", true,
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
    ask<hubs_actor>(self, ctx, "hubs", false,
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
    self->delayed_send(self, ctx->observer_answer_timeout, deadline_atom::value,
                       id, ++self->state.prompts);
    return;
  }
}

observer_actor::behavior_type observer_behavior(observer_impl* self,
                                                node_context_ptr ctx) {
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
      st.robot_s = 0;
      st.asking = false;
      st.learning = false;
      st.started = std::chrono::steady_clock::now();
      goal_accepted a{st.current, g.verb};
      for (const auto& n : g.nouns)
        a.text += " " + n;
      auto rp = self->make_response_promise<goal_accepted>();
      rp.deliver(a); // before any progress
      self->delayed_send(self, ctx->observer_goal_timeout, deadline_atom::value,
                         st.current);
      flush(self, ctx);
      perform(self, ctx, first);
      return rp;
    },
    [self, ctx](const user_answer& a) {
      auto& st = self->state;
      // Only while the user is asked: an answer never stands in for
      // another primitive's outcome.
      if (!st.goal || st.goal->finished() || a.goal != st.current || !st.asking)
        return;
      std::optional<ob::command> next;
      if (a.text == "1" || a.text == "0")
        st.asking = false;
      if (a.text == "1")
        next = st.goal->on_primitive(ob::outcome::success());
      else if (a.text == "0")
        next = st.goal->on_primitive(
          ob::outcome::failure("cancelled", "the user typed 0"));
      else {
        goal_progress p{st.current,
                        "prompt",
                        0,
                        false,
                        "type 1 (the scene is fixed) or 0 (give up), not '"
                          + a.text + "'",
                        {}};
        caf::anon_send(st.client, p);
        return;
      }
      flush(self, ctx);
      perform(self, ctx, std::move(next));
    },
    [self, ctx](deadline_atom, uint32_t id, uint32_t prompt) {
      auto& st = self->state;
      if (!st.goal || st.current != id || st.goal->finished() || !st.asking
          || prompt != st.prompts)
        return;
      st.asking = false;
      const auto s = std::chrono::duration_cast<std::chrono::seconds>(
                       ctx->observer_answer_timeout)
                       .count();
      auto next = st.goal->on_primitive(ob::outcome::failure(
        "timeout", "no answer within " + std::to_string(s) + " s"));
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

} // namespace

service_factory observer_service() {
  return [](const node_context_ptr& ctx) -> service_launcher {
    auto shared = load_cell(ctx);
    const auto path = ctx->hubs_vocabulary.empty()
                        ? io::default_vocabulary_path()
                        : ctx->hubs_vocabulary;
    auto vocab =
      std::make_shared<const neural::vocabulary>(io::load_vocabulary(path));
    ob::goal_options options;
    options.max_resumes = static_cast<int>(ctx->observer_max_resumes);
    options.explore = ctx->observer_explore;
    options.explore_seed = ctx->observer_explore_seed;
    options.learn = ctx->observer_learn;
    options.store_failures = ctx->observer_store_failures;
    options.reach_min_m = shared->workspace_min.head<2>();
    options.reach_max_m = shared->workspace_max.head<2>();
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
    return make_service<observer_actor, observer_state>("observer", init)(ctx);
  };
}

} // namespace darwin
