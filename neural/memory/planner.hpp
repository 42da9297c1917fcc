#pragma once
/// @file
/// From a request to a plan (docs/memory_and_hubs.md, Memory, the original's
/// MemControl): RememberPast builds one partial cue per stored episode from the
/// request's context and runs each through the recall dynamics; TDMemCompHub
/// lets the recalled memories of the goal compete through the object hub,
/// weighed by their anticipated reward; TDMemCompBodyHub picks the cheapest
/// memory not tried yet when a plan failed; FindOverlap/MemComb join winning
/// chunks. The answer is a plan or "no relevant memory".

#include <string>
#include <vector>

#include "neural/memory/episodic_memory.hpp"
#include "neural/memory/sheet.hpp"

namespace darwin::neural::memory {

/// The context of a plan request, in hub neurons.
struct plan_query {
  int goal_action = 0;          ///< the root verb's action slot 0-11
  std::vector<int> goal_object; ///< object-hub neurons of the goal's noun
  /// Object-hub neurons of each object in the scene (the PlaceMap).
  std::vector<std::vector<int>> scene;
  /// Body-hub neurons after a failure; empty for a first request.
  std::vector<int> body;
  /// Memories already sent for this goal (as recalled sheets), not to be
  /// sent again.
  std::vector<std::vector<int>> already_sent;
};

/// One step of a plan: an action (or an encapsulated sub-goal) and the
/// object arguments that follow it in the memory.
struct plan_step {
  int action = 0;
  bool sub_goal = false;
  std::vector<std::vector<int>> objects; ///< object-hub neurons per argument
  bool exploration = false; ///< added for a scene object no memory covers
};

/// Planner parameters (the original's values).
struct planner_params {
  recall_params recall;
  int max_memories = 15;   ///< recalled memories kept by RememberPast
  int sweeps = 5;          ///< TDMemCompHub competition sweeps
  double rate = 0.1;       ///< competition strength
  double floor = 0.25;     ///< top-down activity zeroed below this
  double win = 0.4;        ///< sum of top-down activity to win
  int explore_action = 10; ///< "observe": the exploration row's action
  /// Threads of a plan request's recalls (0: OpenMP's default, the cores).
  int threads = 0;
};

/// A recalled memory and its value.
struct recalled_memory {
  std::vector<int> sheet; ///< the recalled units
  std::vector<sheet_row> rows;
  int goal_action = -1; ///< its root goal (-1: none recalled)
  int reward = -1;      ///< reward index (-1: no reward row)
  int reward_row = -1;  ///< position of the reward row
  double value = 0;     ///< TDMemCompHub's summed top-down activity
};

/// The answer.
struct plan_result {
  bool found = false; ///< false: "no relevant memory"
  std::vector<plan_step> steps;
  int reward = -1;
  /// The winning memories (one, or two merged), as recalled.
  std::vector<std::vector<int>> sources;
  // What it took.
  int cues = 0;    ///< distinct cues run through the dynamics
  int recalls = 0; ///< recalls that brought back a readable memory
  std::vector<recalled_memory> memories; ///< every recalled candidate
  std::string why; ///< a sentence on how the answer came about
};

/// The reward a memory lets the robot anticipate if it re-enacts it
/// (TDMemCompHub's weight, manual 7.3.1; the goal's own memory is the one
/// with the most): the manual's stored number is an energy the robot
/// minimises (7.4, figure 21: fewer actions, a lower number, a greater
/// reward), so the anticipated reward falls as the energy rises, from 1 at
/// energy 0 to 0 at failure_reward, and is spread over the memory's steps
/// as the original's value per step `nom = (rew+1)/(0.5 R)` was (R: the
/// reward row's place). A failed goal's trace (energy failure_reward) and a
/// memory without a reward row anticipate nothing, so they never win over
/// one whose goal succeeded, whatever their numbers. The one place this
/// rule lives (the original's (rew+1) made a higher energy worth more).
double anticipated_reward(int energy, int reward_row);

/// Reads the plan part of a sheet: the steps up to the reward row.
std::vector<plan_step> plan_steps(const std::vector<sheet_row>& rows);

/// A memory's plan for a first request: its steps (as plan_steps) without
/// the failures it recovered from. A step run again later in the memory
/// with another body state after it failed the first time: it and what lies
/// between (the exploration) are left out, so a learnt recovery replays as
/// its straight path (fin fail, help, fin, rea: fin, rea) until that step
/// fails again, when plan_steps_after gives the recovery.
std::vector<plan_step> straight_path(const std::vector<sheet_row>& rows);

/// The steps after the first body-state row that matches `body` (more than
/// half of each side's units shared), up to the reward row: what a memory
/// did once it had reached the state a failure left the robot in. Empty
/// when no row matches (or nothing follows it).
std::vector<plan_step> plan_steps_after(const std::vector<sheet_row>& rows,
                                        const std::vector<int>& body);

/// Whether the memory's recovery from `body` (plan_steps_after) begins by
/// running the failed step again, as it was: the memory met a failure that
/// chance made (a slip) and a retry mended it. Such a memory is sent again
/// each time that failure recurs, within the goal's budget of new plans;
/// any other is sent at most twice (its straight path, then its recovery).
bool recovery_retries(const std::vector<sheet_row>& rows,
                      const std::vector<int>& body);

/// What make_plan keeps from one plan to the next: a recall workspace for
/// each thread its parallel recalls run on (see recall_workspace). One per
/// caller that plans; not for two plans at once.
struct plan_workspace {
  std::vector<recall_workspace> recalls;
};

/// MemControl over the memory's current episodes and connectivity, its
/// recalls written into `ws`. Throws sheet_error for a goal action off the
/// action slots or a hub neuron off the payload columns.
plan_result make_plan(const episodic_memory& mem, const plan_query& q,
                      const planner_params& p, plan_workspace& ws);
/// The same through a workspace of its own (hold one to plan often).
plan_result make_plan(const episodic_memory& mem, const plan_query& q,
                      const planner_params& p = {});

} // namespace darwin::neural::memory
