#pragma once
/// @file
/// Episodes shaped like the real ones, for capacity tests and benchmarks:
/// a seeded vocabulary of object-hub codes and body-hub outcome codes, and
/// episodes of 1-6 actions, each followed by its body state, then
/// terminate, a self-reward (#actions / 2 + 2) and the two goal rows
/// (docs/memory_and_hubs.md, The sheet). Every episode has its own (verb,
/// object, length), so its 2-row goal cue is its own.

#include <cstdint>
#include <random>
#include <vector>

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

} // namespace darwin::neural::memory
