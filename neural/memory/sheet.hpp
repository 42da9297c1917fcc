#pragma once
/// @file
/// The episodic memory's 20 x 50 sheet and its row grammar
/// (docs/memory_and_hubs.md, The sheet): columns 0-41 carry hub activity,
/// columns 42-49 tag what a row means. Neuron index = row * 50 + column.

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

namespace darwin::neural::memory {

constexpr int rows = 20;
constexpr int cols = 50;
constexpr int neurons = rows * cols;
constexpr int payload_cols = 42; ///< columns 0-41
constexpr int actions = 12;      ///< action-hub slots

/// The reward column of a failed goal's trace (stored only when the
/// observer is told to store failures; the energy of the reward rows,
/// anticipated_reward in planner.hpp): the highest energy, so that any
/// success is preferred to it.
constexpr int failure_reward = payload_cols - 1;

/// What a row of an episode means, by its tag columns.
enum class row_kind : uint8_t {
  root_goal,   ///< tags 48+49: the user's verb, at a, a+12, a+24
  goal_object, ///< tags 47+49: object-hub neurons of the goal's noun
  action,      ///< tag 43: the action executed (one column, 0-11)
  body_state,  ///< tag 46: body-hub neurons after that action
  sub_goal,    ///< tag 48: a verb recalled as a sub-plan
  object_arg,  ///< tag 47: an object argument of a taught plan
  reward,      ///< tag 44: self-reward, the index of its single column
  user_reward, ///< tag 45: reward typed by the user while teaching
  /// Tags 46+48: the body-hub state reached inside an encapsulated
  /// sub-goal (the original's memories write it after a sub-goal's row).
  sub_goal_state,
  /// Tags 46+48+49: the same written with the goal tag too (once among the
  /// original's 92 tagged rows); not part of the goal's cue.
  goal_sub_goal_state,
};

const char* to_string(row_kind k);

/// One row: its meaning and its payload columns (0-41, ascending).
struct sheet_row {
  row_kind kind = row_kind::action;
  std::vector<int> payload;
};

/// Thrown when rows do not fit the sheet or a sheet has no valid reading.
class sheet_error : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

/// The active neurons of an episode made of `episode` rows (at most 20),
/// ascending. For root_goal the payload is the action index alone (it is
/// written at a, a+12 and a+24); for action, sub_goal and the rewards one
/// column. Throws sheet_error for too many rows or out-of-range payloads.
std::vector<int> encode(const std::vector<sheet_row>& episode);

/// Reads a sheet back into rows, row by row from the top; an empty row ends
/// nothing (it is skipped). Throws sheet_error for a row whose tags match
/// no kind.
std::vector<sheet_row> decode(const std::vector<int>& active);

/// The rows (0-19) of a sheet (ascending neurons) that hold every tag
/// column in `tags`; with `exact`, no other tag column either.
std::vector<int> rows_tagged(const std::vector<int>& active,
                             std::initializer_list<int> tags,
                             bool exact = false);

/// The units of a sheet in the rows its `tags` select (see rows_tagged).
std::vector<int> units_of_rows(const std::vector<int>& active,
                               std::initializer_list<int> tags,
                               bool exact = false);

/// An episode's goal cue: its root-goal and goal-object rows (tags 48+49
/// and 47+49 exactly: a body state tagged 49 too is not the goal).
inline std::vector<int> goal_rows(const std::vector<int>& active) {
  auto out = units_of_rows(active, {48, 49}, true);
  const auto object = units_of_rows(active, {47, 49}, true);
  out.insert(out.end(), object.begin(), object.end());
  std::sort(out.begin(), out.end());
  return out;
}

/// Its goal-object row alone (tags 47 and 49).
inline std::vector<int> goal_object_row(const std::vector<int>& active) {
  return units_of_rows(active, {47, 49});
}

} // namespace darwin::neural::memory
