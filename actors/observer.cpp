/// @file
/// observer (docs/observer.md): one user goal at a time through the pure
/// core io::observer::goal. This actor only carries the core's commands to
/// the services (OPC, memory, PMP, grasp, align) and their answers back,
/// sends the goal's progress to whoever gave it, and keeps its deadline.

#include <chrono>
#include <cstdio>

#include <caf/typed_event_based_actor.hpp>

#include "actors/acting_common.hpp"
#include "actors/cell_messages.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/hubs/vocabulary_file.hpp"
#include "io/observer/goal.hpp"
#include "io/robot/align.hpp"

namespace darwin {

namespace {

namespace ob = io::observer;
using namespace acting;

struct observer_state {
  service_info info;
  std::shared_ptr<const cell_bundle> bundle;
  std::shared_ptr<const neural::vocabulary> vocab;
  ob::goal_options options;
  std::unique_ptr<ob::goal> goal;
  uint32_t next_id = 1;
  uint32_t current = 0;
  caf::actor client;  ///< who gave the goal: its progress goes there
  double robot_s = 0; ///< the goal's motions, robot time
  std::chrono::steady_clock::time_point started;
};

using observer_impl = traced_actor<observer_state, observer_actor::base>;

std::vector<int> ints(const std::vector<uint16_t>& v) {
  return {v.begin(), v.end()};
}

std::vector<uint16_t> units(const std::vector<int>& v) {
  return {v.begin(), v.end()};
}

// Errors that mean the service was lost (crashed, restarting, gone, too
// slow), not that the primitive failed.
bool is_loss(const caf::error& e) {
  if (e.category() != errc_category)
    return true; // CAF's own: request_timeout, request_receiver_down, ...
  switch (static_cast<errc>(e.code())) {
  case errc::unavailable:
  case errc::timeout:
  case errc::escalated:
  case errc::connection_lost:
  case errc::internal:
    return true;
  default:
    return false;
  }
}

std::string code_name(const caf::error& e) {
  return e.category() == errc_category ? to_string(static_cast<errc>(e.code()))
                                       : "internal";
}

void perform(observer_impl* self, const node_context_ptr& ctx,
             std::optional<ob::command> c);

// Sends the core's new reports to the goal's client.
void flush(observer_impl* self) {
  auto& st = self->state;
  if (!st.goal)
    return;
  for (auto& r : st.goal->take_reports()) {
    goal_progress p;
    p.goal = st.current;
    p.kind = ob::to_string(r.what);
    p.depth = r.depth;
    p.ok = r.ok;
    p.text = std::move(r.text);
    p.body = units(r.body);
    if (p.kind == "done" || p.kind == "failed") {
      const double wall = std::chrono::duration<double>(
                            std::chrono::steady_clock::now() - st.started)
                            .count();
      char buf[120];
      std::snprintf(buf, sizeof buf,
                    " (robot time %.1f s, wall time %.1f s: %.1fx real time)",
                    st.robot_s, wall, wall > 0 ? st.robot_s / wall : 0.0);
      p.text += buf;
    }
    if (st.client)
      caf::anon_send(st.client, std::move(p));
  }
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
    flush(self);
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

ob::outcome pmp_outcome(const pmp_reply& r, const std::string& what) {
  if (r.success && r.executed)
    return ob::outcome::success();
  return ob::outcome::failure("not_converged",
                              "the PMP did not converge " + what);
}

void perform(observer_impl* self, const node_context_ptr& ctx,
             std::optional<ob::command> c) {
  if (!c)
    return;
  const uint32_t id = self->state.current;
  const auto& b = *self->state.bundle;
  using k = ob::command::kind;
  switch (c->what) {
  case k::look:
    ask<opc_actor>(
      self, ctx, "opc", false,
      for_goal<scene>(
        self, ctx, id,
        [](ob::goal& g, scene& s) {
          std::vector<ob::seen_object> seen;
          for (const auto& o : s.objects)
            seen.push_back(
              {o.object_id, o.object_class,
               from_pose(o.X_world_object).translation(),
               2 * std::atan2(o.X_world_object.qz, o.X_world_object.qw)});
          return g.on_scene(std::move(seen));
        }),
      scene_atom::value);
    return;
  case k::ask_plan: {
    plan_request req;
    req.goal_action = static_cast<uint8_t>(c->query.goal_action);
    req.goal_object = units(c->query.goal_object);
    for (const auto& s : c->query.scene)
      req.scene.push_back(units(s));
    req.body = units(c->query.body);
    for (const auto& s : c->query.already_sent)
      req.already_sent.push_back({0, units(s), {}});
    ask<memory_actor>(self, ctx, "memory", false,
                      for_goal<plan>(self, ctx, id,
                                     [](ob::goal& g, plan& p) {
                                       ob::plan_answer a;
                                       a.found = p.found;
                                       a.reward = p.reward;
                                       a.why = p.why;
                                       for (const auto& s : p.sources)
                                         a.sources.push_back(ints(s.active));
                                       for (const auto& s : p.steps) {
                                         ob::plan_step x;
                                         x.action = s.action;
                                         for (const auto& o : s.objects)
                                           x.objects.push_back(ints(o));
                                         x.sub_goal = s.sub_goal;
                                         x.exploration = s.exploration;
                                         a.steps.push_back(std::move(x));
                                       }
                                       return g.on_plan(a);
                                     }),
                      req);
    return;
  }
  case k::reach: {
    const std::string what = c->text;
    ask<pmp_actor>(self, ctx, "pmp", true,
                   for_goal<pmp_reply>(self, ctx, id,
                                       [self, what](ob::goal& g, pmp_reply& r) {
                                         self->state.robot_s += r.motion_s;
                                         return g.on_primitive(
                                           pmp_outcome(r, what));
                                       }),
                   reach_tcp(b, c->to_m, c->object));
    return;
  }
  case k::push: {
    pmp_request r;
    r.goal = pmp_goal::push;
    r.execute = true;
    r.object_id = c->object;
    r.target_m = vec_of(c->to_m);
    r.has_via = true;
    r.via_m = vec_of(c->from_m);
    const std::string what = c->text;
    ask<pmp_actor>(self, ctx, "pmp", true,
                   for_goal<pmp_reply>(self, ctx, id,
                                       [self, what](ob::goal& g, pmp_reply& r) {
                                         self->state.robot_s += r.motion_s;
                                         return g.on_primitive(
                                           pmp_outcome(r, what));
                                       }),
                   r);
    return;
  }
  case k::grasp:
    ask<grasp_actor>(
      self, ctx, "grasp", true,
      for_goal<gripper_state>(self, ctx, id,
                              [self](ob::goal& g, gripper_state& s) {
                                self->state.robot_s += s.motion_s;
                                return g.on_primitive(ob::outcome::success());
                              }),
      grasp_atom::value, c->object);
    return;
  case k::release:
    ask<grasp_actor>(
      self, ctx, "grasp", true,
      for_goal<gripper_state>(self, ctx, id,
                              [self](ob::goal& g, gripper_state& s) {
                                self->state.robot_s += s.motion_s;
                                return g.on_primitive(ob::outcome::success());
                              }),
      release_atom::value);
    return;
  case k::align:
    ask<align_actor>(
      self, ctx, "align", true,
      for_goal<align_report>(
        self, ctx, id,
        [self](ob::goal& g, align_report& r) {
          self->state.robot_s += r.motion_s;
          if (!r.inserted)
            return g.on_primitive(ob::outcome::failure("not_converged", r.why));
          // The simulator's truth rides along for people to check.
          std::string why = r.why;
          if (!r.released.outcome.empty()) {
            char buf[160];
            std::snprintf(
              buf, sizeof buf, "; simulator: %s %s hole %d, %.2f mm sideways",
              r.released.outcome.c_str(), r.released.holder.c_str(),
              r.released.hole, r.released.sim_sideways_error_m * 1e3);
            why += buf;
          }
          return g.on_primitive(ob::outcome::success(why));
        }),
      align_atom::value, c->object, c->target);
    return;
  case k::ask_user:
    return; // the prompt went out with the reports; user_answer answers
  }
}

observer_actor::behavior_type observer_behavior(observer_impl* self,
                                                node_context_ptr ctx) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](const user_goal& g,
                caf::actor progress_to) -> caf::result<goal_accepted> {
      auto& st = self->state;
      if (st.goal && !st.goal->finished())
        return make_error(errc::busy, "the observer is busy with goal "
                                        + std::to_string(st.current)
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
      st.started = std::chrono::steady_clock::now();
      goal_accepted a{st.current, g.verb};
      for (const auto& n : g.nouns)
        a.text += " " + n;
      auto rp = self->make_response_promise<goal_accepted>();
      rp.deliver(a); // before any progress
      self->delayed_send(self, ctx->observer_goal_timeout, deadline_atom::value,
                         st.current);
      flush(self);
      perform(self, ctx, first);
      return rp;
    },
    [self, ctx](const user_answer& a) {
      auto& st = self->state;
      if (!st.goal || st.goal->finished() || a.goal != st.current)
        return;
      std::optional<ob::command> next;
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
      flush(self);
      perform(self, ctx, std::move(next));
    },
    [self](deadline_atom, uint32_t id) {
      auto& st = self->state;
      if (!st.goal || st.current != id || st.goal->finished())
        return;
      st.goal->on_deadline();
      flush(self);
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
    ob::goal probe(*vocab, options); // the body states are all there
    auto init = [shared, vocab, options, ctx](observer_impl* self) {
      self->state.bundle = shared;
      self->state.vocab = vocab;
      self->state.options = options;
      return observer_behavior(self, ctx);
    };
    return make_service<observer_actor, observer_state>("observer", init)(ctx);
  };
}

} // namespace darwin
