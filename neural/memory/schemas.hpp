#pragma once
/// @file
/// The episodes darwin ships with (config/memory/): the basic reach schema
/// (the manual's numepi = 1) and the fuse-box assembly as a user teaches it
/// with NewAsm. Object-hub codes of the fuse-box world are fixed here until
/// the hubs learn them from the vocabulary and the vision descriptors.

#include <string>
#include <vector>

#include "neural/memory/sheet.hpp"

namespace darwin::neural::memory {

/// Action-hub slots (docs/memory_and_hubs.md, The sheet).
namespace act {
constexpr int reach = 0, grasp = 1, search = 2, push = 3, pick_place = 4,
              seek_help = 5, terminate = 6, stack = 7, assemble = 9,
              observe = 10, align_insert = 11;
}

/// Object-hub neurons of a noun of the fuse-box world (fuse, stan, comf,
/// fbox); throws sheet_error for another word.
const std::vector<int>& object_code(const std::string& noun);

/// Body-hub outcome codes of the industrial observer (docs/memory_and_hubs.md,
/// The sheet).
namespace body {
extern const std::vector<int> search_ok, search_fail, reach_ok, reach_fail,
  grasp_ok, grasp_fail;
}

/// The self-reward of an experience of `action_events` actions (terminate
/// not counted): the original's #actions / 2 + 2, at most 40 (41, the last
/// payload column, marks a failed goal). It is an energy the robot seeks to
/// minimise (manual 7.4: reward = energy): fewer actions, a lower value, and
/// after a failure the planner takes the memory of least energy
/// (TDMemCompBodyHub). The one place this rule lives.
int self_reward(int action_events);

/// Search, reach, terminate, reward 2; goal "rea <object>".
std::vector<sheet_row> basic_reach(const std::string& object = "fuse");

/// "asm comf": pnp fuse stan, align-and-insert fuse stan, terminate,
/// user reward 3.
std::vector<sheet_row> fuse_box_assembly();

} // namespace darwin::neural::memory
