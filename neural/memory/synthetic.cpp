#include "neural/memory/synthetic.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>
#include <tuple>

namespace darwin::neural::memory {

namespace {

std::vector<int> random_code(std::mt19937& rng, int lo, int hi, int size) {
  std::vector<int> all;
  for (int i = lo; i <= hi; ++i)
    all.push_back(i);
  std::shuffle(all.begin(), all.end(), rng);
  all.resize(static_cast<std::size_t>(size));
  std::sort(all.begin(), all.end());
  return all;
}

// The verbs a user gives as goals and the actions a plan executes
// (the action slots of docs/memory_and_hubs.md, The sheet; 5 seek help and 6
// terminate are not goals).
const std::vector<int> goal_verbs = {0, 1, 2, 3, 4, 7, 9, 10, 11};
const std::vector<int> plan_actions = {0, 1, 2, 3, 4, 7, 10, 11};
constexpr int max_actions = 6;

} // namespace

synthetic_world::synthetic_world(unsigned seed, int objects)
  : rng_(seed) {
  // Object-hub codes as a trained map gives them: a winner and its map
  // neighbours, a bump of 3 consecutive neurons of the 36 that receive map
  // input; 12 objects tile the map, more overlap their neighbours by one.
  if (objects < 1 || objects > 24)
    throw std::invalid_argument("synthetic_world: 1-24 objects");
  const int stride = objects <= 12 ? 3 : 36 / objects;
  for (int o = 0; o < objects; ++o) {
    int c = std::min(33, (o * std::max(1, stride)) % 34);
    objects_.push_back({c, c + 1, c + 2});
  }
  ok_.resize(actions);
  fail_.resize(actions);
  for (int a = 0; a < actions; ++a) {
    std::uniform_int_distribution<int> size(2, 5);
    ok_[a] = random_code(rng_, 0, 41, size(rng_));
    fail_[a] = random_code(rng_, 0, 41, size(rng_));
  }
  // The original industrial observer's codes (docs/memory_and_hubs.md, The
  // sheet).
  ok_[2] = {18, 19, 23};
  fail_[2] = {20, 21, 22};
  ok_[0] = {0, 1, 24};
  fail_[0] = {3, 4};
  ok_[1] = {6, 7, 11, 28, 29, 30};
  fail_[1] = {8, 9, 10};
}

std::vector<std::vector<sheet_row>> synthetic_world::episodes(int count) {
  const int combos =
    static_cast<int>(goal_verbs.size() * objects_.size()) * max_actions;
  if (count > combos)
    throw std::invalid_argument("synthetic_world: at most "
                                + std::to_string(combos) + " episodes");
  std::set<std::tuple<int, int, int>> used;
  std::vector<std::vector<sheet_row>> out;
  std::uniform_int_distribution<std::size_t> verb(0, goal_verbs.size() - 1);
  std::uniform_int_distribution<std::size_t> act(0, plan_actions.size() - 1);
  std::uniform_int_distribution<int> obj(0,
                                         static_cast<int>(objects_.size()) - 1);
  std::uniform_int_distribution<int> len(1, max_actions);
  std::bernoulli_distribution success(0.8);
  while (static_cast<int>(out.size()) < count) {
    int a = goal_verbs[verb(rng_)], o = obj(rng_), n = len(rng_);
    if (!used.insert({a, o, n}).second)
      continue;
    std::vector<sheet_row> e;
    for (int s = 0; s < n; ++s) {
      int b = plan_actions[act(rng_)];
      e.push_back({row_kind::action, {b}});
      e.push_back({row_kind::body_state, success(rng_) ? ok_[b] : fail_[b]});
    }
    e.push_back({row_kind::action, {6}});
    e.push_back({row_kind::reward, {n / 2 + 2}});
    e.push_back({row_kind::root_goal, {a}});
    e.push_back({row_kind::goal_object, objects_[o]});
    out.push_back(std::move(e));
  }
  return out;
}

} // namespace darwin::neural::memory
