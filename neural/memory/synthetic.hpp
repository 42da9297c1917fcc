#pragma once
/// @file
/// Episodes shaped like the real ones, for capacity tests and benchmarks:
/// a seeded vocabulary of object-hub codes and body-hub outcome codes, and
/// episodes of 1-6 actions, each followed by its body state, then
/// terminate, a self-reward (#actions / 2 + 2) and the two goal rows
/// (docs/memory_and_hubs.md, The sheet). Every episode has its own (verb,
/// object, length), so its 2-row goal cue is its own.

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "neural/memory/planner.hpp"
#include "neural/memory/sheet.hpp"

namespace darwin::neural::memory {

class synthetic_world {
public:
  explicit synthetic_world(unsigned seed, int objects = 24);

  /// `count` distinct episodes (throws std::invalid_argument above what the
  /// vocabulary allows).
  std::vector<std::vector<sheet_row>> episodes(int count);

  /// The object-hub code of object `o`.
  const std::vector<int>& object(int o) const { return objects_.at(o); }

private:
  std::mt19937 rng_;
  std::vector<std::vector<int>> objects_;
  std::vector<std::vector<int>> ok_, fail_; // body codes per action
};

/// A first plan request for a stored episode's goal (its root-goal verb,
/// its goal object), that object alone in the scene: the request the
/// benchmark and the tests send for it.
inline plan_query goal_query(const std::vector<sheet_row>& episode) {
  plan_query q;
  for (const auto& row : episode) {
    if (row.kind == row_kind::root_goal)
      q.goal_action = row.payload[0];
    if (row.kind == row_kind::goal_object)
      q.goal_object = row.payload;
  }
  q.scene = {q.goal_object};
  return q;
}

/// The right answer to a first plan request for goal (verb, object) among
/// stored `episodes`: the straight path of the one of that goal
/// anticipating the most reward (anticipated_reward, TDMemCompHub's
/// weight); empty when none. What the
/// benchmark and the tests judge plans by.
inline std::vector<plan_step>
best_stored_plan(const std::vector<std::vector<sheet_row>>& episodes, int verb,
                 const std::vector<int>& object) {
  double best_nom = -1;
  std::vector<plan_step> best;
  for (const auto& e : episodes) {
    int v = -1, rew = -1, reward_row = -1;
    std::vector<int> obj;
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (e[i].kind == row_kind::root_goal)
        v = e[i].payload[0];
      if (e[i].kind == row_kind::goal_object)
        obj = e[i].payload;
      if (e[i].kind == row_kind::reward) {
        rew = e[i].payload[0];
        reward_row = static_cast<int>(i);
      }
    }
    const double nom = anticipated_reward(rew, reward_row);
    if (v == verb && obj == object && nom > best_nom) {
      best_nom = nom;
      best = straight_path(e);
    }
  }
  return best;
}

} // namespace darwin::neural::memory
