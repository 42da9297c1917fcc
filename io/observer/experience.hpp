#pragma once
/// @file
/// The present trace (MaintainTrace) and what a goal learns from it
/// (Mergence, manual 7.4; docs/observer.md, Learning): the failed plan and
/// the explorative actions, with the body state after each, become one
/// episode in the sheet's grammar. Pure; the observer's core calls it when
/// a goal ends.

#include <optional>
#include <string>
#include <vector>

#include "neural/memory/sheet.hpp"

namespace darwin::io::observer {

/// One executed action of the present (MaintainTrace).
struct trace_entry {
  int action = 0;
  std::vector<std::vector<int>> objects; ///< its objects' hub codes
  std::vector<int> body;                 ///< the body state after it
  bool ok = true;
  /// The plan's step named no object: it acted on the goal's (the basic
  /// schemas); an experience then writes no object rows for it.
  bool goal_object = false;
  /// An explorative step (the goal's, not memory's plan).
  bool exploration = false;
};

/// What a goal learnt (Mergence, manual 7.4): its present trace as one
/// episode in the sheet's grammar - every executed action with its objects
/// and the body state after it (the failed plan and the explorative
/// actions), then terminate, the self-reward and the goal rows.
struct experience {
  std::vector<neural::memory::sheet_row> rows;
  int action_events = 0; ///< actions written, terminate not counted
  int reward = 0;        ///< the reward row's column
  bool failed = false;   ///< a failed goal's trace (goal_options)
  std::string summary;   ///< what the summarising rule left out ("" none)
  std::string note;      ///< for people: "explored: seek help; rea fuse"
};

/// The trace of a goal `root_action` on `root_object` (hub codes) as an
/// episode: each executed action (its explicit objects, its body state),
/// terminate, the reward and the goal rows; `failed` writes
/// neural::memory::failure_reward. Terminate entries of the trace (sub-goals
/// end with one) are left out; one closes the episode. An exploration that
/// changed nothing (a failed entry, an entry that went well, then the
/// failed one again with the same objects and body state) is left out with
/// the repeated failure. Longer than the
/// sheet's 20 rows, it is summarised (goal::learnt says how); nothing when
/// even that does not fit or the trace holds no action, with the reason in
/// `why_not`.
std::optional<experience> form_experience(const std::vector<trace_entry>& trace,
                                          int root_action,
                                          const std::vector<int>& root_object,
                                          bool failed,
                                          std::string* why_not = nullptr);

} // namespace darwin::io::observer
