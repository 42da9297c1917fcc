/// @file
/// The observer's progress to its client and what a goal learnt
/// (docs/observer.md, Learning): the experience, its reward (the self-
/// reward, or the user's with darwin.observer.ask-reward), stored through
/// the memory service with an idempotency key before the goal's end.

#include <cstdlib>

#include <caf/typed_event_based_actor.hpp>

#include "actors/observer_internal.hpp"
#include "actors/observer_messages.hpp"
#include "actors/services.hpp"
#include "io/log/log.hpp"
#include "neural/memory/schemas.hpp"

namespace darwin::observer_detail {

using namespace observer_messages;

namespace {

void store_experience(observer_impl* self, const node_context_ptr& ctx,
                      episode e, const std::string& what, goal_progress end,
                      int attempt);

// Encodes the experience and stores it; the goal's end follows memory's
// answer.
void store(observer_impl* self, const node_context_ptr& ctx,
           const ob::experience& x, goal_progress end, const std::string& how) {
  auto& st = self->state;
  episode e;
  e.note = x.note;
  e.key = ctx->node + "/observer@" + std::to_string(st.incarnation) + "/goal "
          + std::to_string(st.current);
  std::string what = std::to_string(x.rows.size()) + " rows, "
                     + std::to_string(x.action_events) + " actions, reward "
                     + std::to_string(x.reward) + how
                     + (x.summary.empty() ? "" : "; " + x.summary);
  try {
    for (int n : neural::memory::encode(x.rows))
      e.active.push_back(static_cast<uint16_t>(n));
  } catch (const std::exception& err) {
    goal_progress p{st.current,
                    progress_kind::learnt,
                    0,
                    false,
                    std::string("the experience does not fit the sheet: ")
                      + err.what(),
                    {}};
    st.storing = false;
    if (st.client) {
      send_progress(st, st.client, p);
      send_progress(st, st.client, end);
    }
    return;
  }
  store_experience(self, ctx, std::move(e), what, std::move(end), 0);
}

std::string reward_prompt(const ob::experience& x, const std::string& goal) {
  return "the reward for what '" + goal + "' learnt ("
         + std::to_string(x.action_events)
         + " actions): a whole number from 0 to 40, lower is better, or - "
           "for the self-reward "
         + std::to_string(x.reward);
}

// What a finished goal learnt: asked a reward for, or stored at once.
void learn(observer_impl* self, const node_context_ptr& ctx, ob::experience x,
           goal_progress end) {
  auto& st = self->state;
  if (!options_of(ctx).ask_reward) {
    store(self, ctx, x, std::move(end), "");
    return;
  }
  const std::string text = reward_prompt(x, st.text);
  st.pending = std::move(x);
  st.pending_end = std::move(end);
  st.asking_reward = true;
  if (st.client)
    send_progress(st, st.client,
                  goal_progress{st.current,
                                progress_kind::prompt,
                                0,
                                true,
                                text,
                                {},
                                prompt_kind::reward});
  self->delayed_send(self, options_of(ctx).answer_timeout, deadline_atom::value,
                     st.current, ++st.prompts);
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
      send_progress(self->state, client, p);
      send_progress(self->state, client, end);
    }
  };
  auto on_error = [self, ctx, e, what, end, attempt, tell,
                   goal](caf::error& err) {
    if (attempt == 0 && is_loss(err)) {
      log::warn("observer: the store of goal " + std::to_string(goal)
                + "'s experience was lost (" + describe(err)
                + "): trying once more with the same key (" + e.key + ")");
      store_experience(self, ctx, e, what, end, 1);
      return;
    }
    tell(
      {goal,
       progress_kind::learnt,
       0,
       false,
       "memory did not store the experience (" + what + "): " + describe(err),
       {}});
  };
  ask<svc::memory>(
    self, ask_options{},
    [tell, what, goal](uint32_t id) {
      tell({goal,
            progress_kind::learnt,
            0,
            true,
            "stored the experience as episode " + std::to_string(id) + " ("
              + what + ")",
            {}});
    },
    on_error, store_atom::value, e);
}

} // namespace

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
    // A goal that explored and learnt nothing says why, before its end;
    // so does a failed one when failures are stored.
    say_why_not =
      !learnt && st.options.learn
      && (st.goal->now() == ob::state::failed ? st.options.store_failures
                                              : st.goal->explorations() > 0);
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
      send_progress(
        st, st.client,
        goal_progress{
          st.current, progress_kind::learnt, 0, false, why_not, {}});
    send_progress(
      st, st.client,
      progress_of(st.current, std::move(reports[i]), st.robot_s, wall));
  }
  if (!learnt)
    return;
  learn(self, ctx, std::move(*learnt), std::move(*end));
}

bool on_reward_answer(observer_impl* self, const node_context_ptr& ctx,
                      const user_answer& a) {
  auto& st = self->state;
  if (!st.asking_reward || a.goal != st.current || !st.pending)
    return false;
  auto& x = *st.pending;
  std::string how;
  if (a.kind != answer_kind::self_reward) {
    const long r = a.reward;
    if (a.kind != answer_kind::reward || r < 0
        || r >= neural::memory::failure_reward) {
      if (st.client)
        send_progress(st, st.client,
                      goal_progress{st.current,
                                    progress_kind::prompt,
                                    0,
                                    false,
                                    "type a whole number from 0 to 40, or - "
                                    "for the self-reward "
                                      + std::to_string(x.reward) + ", not '"
                                      + answer_words(a) + "'",
                                    {},
                                    prompt_kind::reward});
      return true;
    }
    // The user's reward takes the self-reward's row (tag 45, as NewAsm).
    for (auto& row : x.rows)
      if (row.kind == neural::memory::row_kind::reward) {
        row.kind = neural::memory::row_kind::user_reward;
        row.payload = {static_cast<int>(r)};
      }
    x.reward = static_cast<int>(r);
    how = " typed";
  }
  st.asking_reward = false;
  auto learnt = std::move(*st.pending);
  st.pending.reset();
  store(self, ctx, learnt, std::move(st.pending_end), how);
  return true;
}

bool on_reward_timeout(observer_impl* self, const node_context_ptr& ctx,
                       uint32_t goal, uint32_t prompt) {
  auto& st = self->state;
  if (!st.asking_reward || goal != st.current || prompt != st.prompts
      || !st.pending)
    return false;
  st.asking_reward = false;
  auto learnt = std::move(*st.pending);
  st.pending.reset();
  store(self, ctx, learnt, std::move(st.pending_end),
        " (no answer in time: the self-reward)");
  return true;
}

} // namespace darwin::observer_detail
