#include "neural/memory/schemas.hpp"

#include <algorithm>
#include <map>

namespace darwin::neural::memory {

namespace body {
const std::vector<int> search_ok{18, 19, 23}, search_fail{20, 21, 22},
  reach_ok{0, 1, 24}, reach_fail{3, 4}, grasp_ok{6, 7, 11, 28, 29, 30},
  grasp_fail{8, 9, 10};
}

const std::vector<int>& object_code(const std::string& noun) {
  static const std::map<std::string, std::vector<int>> codes = {
    {"fuse", {38, 39, 40, 41}},
    {"stan", {30, 31, 32}},
    {"comf", {12, 13, 14}},
    {"fbox", {20, 21, 22}},
  };
  auto i = codes.find(noun);
  if (i == codes.end())
    throw sheet_error("'" + noun
                      + "' is not an object of the fuse-box world (fuse, "
                        "stan, comf, fbox)");
  return i->second;
}

int self_reward(int action_events) {
  return std::clamp(std::max(0, action_events) / 2 + 2, 0, failure_reward - 1);
}

std::vector<sheet_row> basic_reach(const std::string& object) {
  return {{row_kind::action, {act::search}},
          {row_kind::body_state, body::search_ok},
          {row_kind::action, {act::reach}},
          {row_kind::body_state, body::reach_ok},
          {row_kind::action, {act::terminate}},
          {row_kind::reward, {2}},
          {row_kind::root_goal, {act::reach}},
          {row_kind::goal_object, object_code(object)}};
}

std::vector<sheet_row> fuse_box_assembly() {
  return {{row_kind::action, {act::pick_place}},
          {row_kind::object_arg, object_code("fuse")},
          {row_kind::object_arg, object_code("stan")},
          {row_kind::action, {act::align_insert}},
          {row_kind::object_arg, object_code("fuse")},
          {row_kind::object_arg, object_code("stan")},
          {row_kind::action, {act::terminate}},
          {row_kind::user_reward, {3}},
          {row_kind::root_goal, {act::assemble}},
          {row_kind::goal_object, object_code("comf")}};
}

} // namespace darwin::neural::memory
