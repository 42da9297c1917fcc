#include <algorithm>
#include <chrono>
#include <utility>

#include <caf/send.hpp>

#include "actors/cli/console_internal.hpp"
#include "actors/cli/console_text.hpp"
#include "io/text/numbers.hpp"
#include "io/text/words.hpp"

namespace darwin::cli::console_detail {

namespace {

// The follow timer: armed while a goal runs, re-armed at each answer of
// the observer's ping. Every second (or request-timeout, when shorter): an
// observer lost with its node is noticed at the next ping (answered by its
// restarted self, or failed at once by the node's remote front), not a
// whole request-timeout later.
void arm_follow(console_impl* self) {
  auto& st = self->state;
  ++st.epoch;
  const caf::timespan every =
    std::min(st.ctx->request_timeout, caf::timespan{std::chrono::seconds(1)});
  self->delayed_send(self, every, follow_atom::value, st.goal, st.epoch);
}

void end_goal(console_impl* self, bool ok) {
  auto& st = self->state;
  st.goal = 0;
  st.asking = false;
  ++st.epoch;
  std::exchange(st.goal_line, {}).finish(ok);
}

} // namespace

void run_goal(console_impl* self, const std::string& verb,
              std::vector<std::string> nouns, line_done d) {
  auto& st = self->state;
  if (!st.vocab_error.empty())
    return d.fail(st.vocab_error);
  if (st.goal != 0)
    return d.fail("goal " + std::to_string(st.goal)
                  + " is still running here; wait for it to end");
  with_service<svc::observer>(
    self, d, [self, d, verb, nouns](svc::observer::handle a) {
      auto obs = caf::actor_cast<observer_actor>(a);
      self
        ->request(obs, self->state.ctx->request_timeout, user_goal{verb, nouns},
                  caf::actor_cast<caf::actor>(self))
        .then(
          [self, d, obs](goal_accepted& g) {
            auto& st = self->state;
            st.goal = g.goal;
            st.asking = false;
            st.goal_line = d;
            // Who runs the goal: a later ping with another generation means
            // the observer restarted and the goal is lost.
            self->request(obs, st.ctx->request_timeout, ping_atom::value)
              .then(
                [self](service_info& i) {
                  self->state.observer_generation = i.generation;
                  self->state.observer_started_ns = i.started_ns;
                },
                [](caf::error&) {}); // the follow timer's ping says it

            arm_follow(self);
          },
          [d](caf::error& e) { d.fail(describe(e)); });
    });
}

void on_progress(console_impl* self, goal_progress& p) {
  auto& st = self->state;
  if (p.goal != st.goal || st.goal == 0)
    return; // a goal this console does not follow
  // Through the console's output: after a prompt no line is open, and the
  // goal may still end (no answer in time, its deadline).
  if (st.out->write)
    st.out->write(progress_text(p));
  if (p.kind == progress_kind::done || p.kind == progress_kind::failed) {
    end_goal(self, p.kind == progress_kind::done);
  } else if (p.kind == progress_kind::prompt) {
    st.asking = true; // the line ends; the answer is the next one
    st.prompt = p.prompt;
    // A line the observer did not take as an answer (it asks again) fails,
    // so a script's `! answer 7` holds (#38 S13).
    std::exchange(st.goal_line, {}).finish(!std::exchange(st.unclear, false));
  }
}

// The follow timer: the observer that runs the goal is still the one that
// took it; else the goal is lost and the line ends with that reason.
void on_follow(console_impl* self, uint32_t goal, uint32_t epoch) {
  auto& st = self->state;
  if (goal != st.goal || epoch != st.epoch || st.asking)
    return;
  with_service<svc::observer>(
    self, st.goal_line, [self, goal](svc::observer::handle a) {
      self
        ->request(caf::actor_cast<observer_actor>(a),
                  self->state.ctx->request_timeout, ping_atom::value)
        .then(
          [self, goal](service_info& i) {
            auto& st = self->state;
            if (goal != st.goal)
              return;
            if (i.generation != st.observer_generation
                || (st.observer_started_ns != 0
                    && i.started_ns != st.observer_started_ns)) {
              st.goal_line.write(
                "error: the observer restarted while goal "
                + std::to_string(goal) + " ran (now generation "
                + std::to_string(i.generation)
                + (i.node == st.ctx->node ? ""
                                          : " on node '" + i.node
                                              + "', which "
                                                "restarted too")
                + "): the goal is lost\n");
              end_goal(self, false);
              return;
            }
            arm_follow(self);
          },
          [self, goal](caf::error& e) {
            auto& st = self->state;
            if (goal != st.goal)
              return;
            st.goal_line.write("error: the observer does not answer while goal "
                               + std::to_string(goal) + " runs (" + describe(e)
                               + "): the goal is lost\n");
            end_goal(self, false);
          });
    });
}

// What the user typed, as the answer to the prompt the goal asks: the
// help prompt's 1 or 0, the reward prompt's number or -; anything else is
// unclear, and the observer asks again.
user_answer answer_of(prompt_kind prompt, uint32_t goal,
                      const std::string& text) {
  user_answer a{goal, answer_kind::unclear, 0, text};
  if (prompt == prompt_kind::help) {
    if (text == "1")
      a.kind = answer_kind::fixed;
    else if (text == "0")
      a.kind = answer_kind::give_up;
  } else if (prompt == prompt_kind::reward) {
    if (text == "-") {
      a.kind = answer_kind::self_reward;
    } else if (!text.empty() && text.size() < 10
               && text.find_first_not_of("0123456789") == std::string::npos) {
      a.kind = answer_kind::reward;
      a.reward = std::stoi(text);
    }
  }
  return a;
}

void answer(console_impl* self, const std::string& text, line_done d) {
  auto& st = self->state;
  if (st.goal == 0 || !st.asking)
    return d.fail("no goal is waiting for an answer");
  const uint32_t goal = st.goal;
  with_service<svc::observer>(
    self, d, [self, goal, text, d](svc::observer::handle a) {
      auto& st = self->state;
      if (st.goal != goal || !st.asking)
        return d.fail("no goal is waiting for an answer");
      st.asking = false;
      st.goal_line = d;
      const auto ans = answer_of(st.prompt, goal, text);
      st.unclear = ans.kind == answer_kind::unclear;
      caf::anon_send(a, ans);
      arm_follow(self);
    });
}

// `plan VERB NOUN [in NOUN...]`: every word through the hubs, then memory.
void plan_for(console_impl* self, const std::vector<std::string>& args,
              line_done d) {
  if (args.size() > 2 && !io::same_word(args[2], "in"))
    return d.fail("plan VERB NOUN [in NOUN...]: the third word must be 'in', "
                  "not "
                  + io::quoted(args[2]));
  if (args.size() == 3)
    return d.fail("plan VERB NOUN in NOUN...: name the scene's nouns after "
                  "'in'");
  struct acc {
    plan_request req;
    std::map<std::vector<uint16_t>, std::string> names;
    std::size_t left = 0;
    bool failed = false;
  };
  auto a = std::make_shared<acc>();
  a->left = args.size() == 2 ? 2 : args.size() - 1;
  with_service<svc::hubs>(self, d, [self, args, a, d](svc::hubs::handle h) {
    auto hubs = caf::actor_cast<hubs_actor>(h);
    auto next = [self, a, d] {
      if (--a->left > 0 || a->failed)
        return;
      auto names = a->names;
      ask<svc::memory, plan>(
        self, d, [names](plan& p) { return plan_text(p, names); }, a->req);
    };
    auto fail = [a, d](caf::error& e) {
      if (!std::exchange(a->failed, true))
        d.fail(describe(e));
    };
    self
      ->request(hubs, self->state.ctx->request_timeout, verb_atom::value,
                args[0])
      .then(
        [a, next](hub_code& c) {
          a->req.goal_action = static_cast<uint8_t>(c.units.at(0));
          next();
        },
        fail);
    self
      ->request(hubs, self->state.ctx->request_timeout, noun_atom::value,
                args[1])
      .then(
        [a, next](hub_code& c) {
          a->req.goal_object = c.units;
          a->names[c.units] = c.word;
          next();
        },
        fail);
    for (std::size_t i = 3; i < args.size(); ++i)
      self
        ->request(hubs, self->state.ctx->request_timeout, noun_atom::value,
                  args[i])
        .then(
          [a, next](hub_code& c) {
            a->names[c.units] = c.word;
            a->req.scene.push_back(c.units);
            next();
          },
          fail);
  });
}

} // namespace darwin::cli::console_detail
