#pragma once
/// @file
/// The observer's options (actors/observer.cpp, docs/observer.md).

#include <chrono>
#include <cstdint>

#include "actors/options.hpp"
#include "io/observer/goal.hpp"

namespace darwin {

struct observer_options {
  /// How long one user goal may take, from its words to done or failed.
  option_duration goal_timeout = std::chrono::seconds(300);
  /// Steps run again after a lost (crashed, restarted, timed-out) service,
  /// per goal.
  uint32_t max_resumes = 2;
  io::observer::explore_policy explore = io::observer::explore_policy::help;
  uint32_t explore_seed = 1; ///< random exploration: its choices' seed
  option_duration answer_timeout = std::chrono::seconds(120);
  bool learn = true;           ///< a goal done after exploring is stored
  bool store_failures = false; ///< a failed goal's trace is stored too
  bool ask_reward = false;     ///< the user is asked before a store

  template <class F>
  void each(F&& f) {
    f(goal_timeout, {"observer.goal-timeout",
                     "how long one user goal may take before it fails"});
    f(max_resumes,
      option_meta{"observer.max-resumes",
                  "steps run again after a lost (crashed, restarted, "
                  "timed-out) service, per goal"}
        .in(0, 100));
    f(explore,
      {"observer.explore",
       "when memory has no plan after a failed step: help asks the user (1: "
       "the scene is fixed and the failed step runs again, 0: give up; "
       "twice per goal at most), quit fails the goal with the reason, "
       "propose tries the body->action map's actions for the failed state "
       "(each once per goal, help last), random chooses among quitting, "
       "help and those actions (docs/observer.md)"});
    f(explore_seed,
      {"observer.explore-seed",
       "the seed of random's choices: the same seed, the same choices"});
    f(answer_timeout, {"observer.answer-timeout",
                       "how long a prompt waits for the user; then the goal "
                       "gives up with that reason"});
    f(learn, {"observer.learn", "a goal done after exploring is stored in "
                                "memory as a new episode"});
    f(store_failures, {"observer.store-failures",
                       "a failed goal's trace is stored too, with the "
                       "highest energy"});
    f(ask_reward,
      {"observer.ask-reward",
       "before what a goal learnt is stored, the user is asked for its "
       "reward: a whole number from 0 to 40 (lower is better; 41 marks a "
       "failed goal), or - for the "
       "self-reward; no answer within the answer timeout keeps the "
       "self-reward"});
  }
};

} // namespace darwin
