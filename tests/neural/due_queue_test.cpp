// The recall's due queue alone: against a plain list of (unit, key), the
// units a drain gives are exactly those whose key the clock reached.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <vector>

#include <catch2/catch.hpp>

#include "neural/memory/due_queue.hpp"

using darwin::neural::memory::due_links;
using darwin::neural::memory::due_queue;

namespace {

constexpr float per_unit = 256;
constexpr long buckets = 1024; // a ring of 4 units of key

// The reference: the units waiting and their keys.
struct waiting {
  std::map<int, float> key;
  std::set<int> due_at(float G) const {
    std::set<int> out;
    for (auto [i, k] : key)
      if (k <= G)
        out.insert(i);
    return out;
  }
};

std::set<int> drain(due_queue& q, float G) {
  std::vector<int> out;
  q.drain(G, out);
  const std::set<int> s(out.begin(), out.end());
  REQUIRE(s.size() == out.size()); // none twice
  return s;
}

} // namespace

TEST_CASE("a drain gives exactly the units whose key the clock reached") {
  std::mt19937 rng(7);
  constexpr int units = 600;
  due_links links(units);
  due_queue q(links, per_unit, buckets);
  waiting ref;
  std::uniform_real_distribution<float> key_of(0.0f, 9.0f); // past the ring
  for (int i = 0; i < units / 2; ++i) {
    const float k = key_of(rng);
    q.push(i, k);
    ref.key[i] = k;
  }
  float G = 0;
  int idle = 0, drained = 0;
  std::uniform_real_distribution<float> tick(0.0f, 0.05f);
  std::uniform_int_distribution<int> coin(0, 3);
  for (int step = 0; step < 600; ++step) {
    G += step % 7 == 0 ? 0.0f : tick(rng); // also steps that do not move G
    const std::set<int> want = ref.due_at(G);
    if (!q.may_be_due(G)) {
      ++idle;
      CHECK(want.empty());
      continue;
    }
    const std::set<int> got = drain(q, G);
    CHECK(got == want);
    drained += static_cast<int>(got.size());
    for (int i : got)
      ref.key.erase(i);
    // As the recall does: some drained units wait again, later than now,
    // and new units arrive (keys from just above G to past the ring).
    for (int i : got)
      if (coin(rng) == 0) {
        const float k = std::max(G + key_of(rng) / 2, std::nextafter(G, 1e9f));
        q.push(i, k);
        ref.key[i] = k;
      }
    const int fresh = units / 2 + step / 2;
    if (step % 2 == 0 && fresh < units && !ref.key.count(fresh)) {
      const float k = G + key_of(rng);
      q.push(fresh, k);
      ref.key[fresh] = k;
    }
  }
  // The run exercised every path: idle drains, busy ones, and the
  // overflow refilled as the clock passed 4, then 8 units.
  CHECK(idle > 0);
  CHECK(drained > units / 2);
  CHECK(G > 9.0f);
}

TEST_CASE("two queues share the units' links, a unit waiting in one") {
  due_links links(10);
  due_queue a(links, per_unit, buckets), b(links, per_unit, buckets);
  for (int i = 0; i < 10; ++i)
    (i % 2 ? a : b).push(i, 0.1f * static_cast<float>(i));
  CHECK(drain(a, 0.55f) == std::set<int>{1, 3, 5});
  CHECK(drain(b, 0.55f) == std::set<int>{0, 2, 4});
  a.push(2, 0.6f); // unit 2 moves to a
  CHECK(drain(b, 1.0f) == std::set<int>{6, 8});
  CHECK(drain(a, 1.0f) == std::set<int>{2, 7, 9});
}

TEST_CASE("the order of a drain is fixed by the pushes") {
  auto run = [] {
    due_links links(50);
    due_queue q(links, per_unit, buckets);
    for (int i = 0; i < 50; ++i)
      q.push(i, 0.01f * static_cast<float>((i * 37) % 50));
    std::vector<int> out;
    q.drain(0.3f, out);
    q.drain(0.6f, out);
    return out;
  };
  const std::vector<int> first = run();
  CHECK(first.size() == 50);
  CHECK(run() == first);
}

TEST_CASE("a clock that jumps more than a ring drains a ring per call") {
  due_links links(3);
  due_queue q(links, per_unit, buckets);
  q.push(0, 1.0f);
  q.push(1, 5.0f);  // beyond the ring of 4 units
  q.push(2, 11.0f); // beyond two rings
  const float G = 20;
  std::set<int> all;
  for (int call = 0; call < 8 && all.size() < 3; ++call) {
    const std::set<int> got = drain(q, G);
    CHECK(got.size() <= 2); // never everything at once
    all.insert(got.begin(), got.end());
  }
  CHECK(all == std::set<int>{0, 1, 2});
  // A clock that is not finite ends the drain too.
  q.push(0, 3.0f);
  const std::set<int> got = drain(q, std::numeric_limits<float>::infinity());
  CHECK(got == std::set<int>{0});
}
