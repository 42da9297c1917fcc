#pragma once
/// @file
/// What the observer's files share (actors/observer.cpp: goals and their
/// commands; actors/observer_learning.cpp: the progress sent to the
/// client, and what a goal learnt - asked a reward for, stored;
/// actors/observer_stop.cpp: stop).

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "actors/acting_common.hpp"
#include "actors/observer.hpp"
#include "actors/supervisor.hpp"
#include "io/observer/goal.hpp"
#include "messages/interfaces.hpp"

namespace darwin::observer_detail {

namespace ob = io::observer;

struct observer_state {
  service_info info;
  std::shared_ptr<const acting::cell_bundle> bundle;
  std::shared_ptr<const neural::vocabulary> vocab;
  ob::goal_options options;
  std::unique_ptr<ob::goal> goal;
  uint32_t next_id = 1;
  uint32_t current = 0;
  std::string text;    ///< the goal as understood ("rea fuse")
  caf::actor client;   ///< who gave the goal: its progress goes there
  bool asking = false; ///< the user was asked: user_answer answers
  /// The client (its console) went away: nobody is left to answer a
  /// prompt, which then gives up at once.
  bool client_gone = false;
  uint32_t prompts = 0; ///< prompts of this goal: the answer timer's id
  double robot_s = 0;   ///< the goal's motions, robot time
  std::chrono::steady_clock::time_point started;
  /// This generation's start (ns since the epoch): with the node and the
  /// goal's number, the idempotency key of what a goal learnt.
  int64_t incarnation = 0;
  bool learning = false; ///< the goal's experience was taken
  bool storing = false;  ///< and memory has not answered yet: busy
  /// What the goal learnt while the user is asked for its reward
  /// (darwin.observer.ask-reward), and the goal's last report, held back.
  std::optional<ob::experience> pending;
  goal_progress pending_end;
  bool asking_reward = false;
  /// The goal the user stopped while a request of it was out: robot_io
  /// resumes motion when that request is back (0: none).
  uint32_t interrupted = 0;
  /// Who else sees every goal's progress (the live view): the newest few,
  /// each once.
  std::vector<caf::actor> watchers;
};

/// The most watchers an observer keeps (a restarted view asks anew).
constexpr std::size_t max_watchers = 8;

/// Sends a goal's progress to `to` (its client) and to every watcher.
inline void send_progress(const observer_state& st, const caf::actor& to,
                          const goal_progress& p) {
  if (to)
    caf::anon_send(to, p);
  for (const auto& w : st.watchers)
    if (w != to)
      caf::anon_send(w, p);
}

using observer_impl = traced_actor<observer_state, observer_actor::base>;

/// What the user typed, as said back in a prompt ("yes", "7", "-").
inline std::string answer_words(const user_answer& a) {
  switch (a.kind) {
  case answer_kind::fixed:
    return "1";
  case answer_kind::give_up:
    return "0";
  case answer_kind::reward:
    return std::to_string(a.reward);
  case answer_kind::self_reward:
    return "-";
  case answer_kind::unclear:
    return a.text;
  }
  return a.text;
}

/// The observer's options in `ctx`.
inline const observer_options& options_of(const node_context_ptr& ctx) {
  return ctx->options<observer_options>();
}

/// Sends the core's new reports to the goal's client. When the goal has
/// ended with something learnt, its last report (done or failed) waits
/// until memory acknowledged the new episode (or refused it), and, with
/// ask-reward, until the user typed its reward.
void flush(observer_impl* self, const node_context_ptr& ctx);

/// The user's answer while asked for a reward: true when it was one (taken,
/// or refused with the prompt again).
/// A prompt nobody can answer (the goal's console went away): the goal
/// gives up as if the user had typed 0 (errc::cancelled, saying why).
void give_up_unanswerable(observer_impl* self, const node_context_ptr& ctx);
/// The down message of a monitored actor: the goal's client gone marks
/// its prompts unanswerable (observer_stop.cpp).
void on_client_down(observer_impl* self, const node_context_ptr& ctx,
                    const caf::down_msg& m);

bool on_reward_answer(observer_impl* self, const node_context_ptr& ctx,
                      const user_answer& a);

/// The reward prompt's time ran out: the self-reward stays. True when that
/// prompt was the reward's.
bool on_reward_timeout(observer_impl* self, const node_context_ptr& ctx,
                       uint32_t goal, uint32_t prompt);

/// `stop` (actors/observer_stop.cpp): the running goal fails, interrupted
/// by the user, and robot_io halts the arm; replies what was stopped.
caf::result<std::string> interrupt(observer_impl* self,
                                   const node_context_ptr& ctx);

/// robot_io takes motion again (after a stop, once nothing of the stopped
/// goal is out; before a new goal).
void resume_arm(observer_impl* self, const node_context_ptr& ctx);

} // namespace darwin::observer_detail
