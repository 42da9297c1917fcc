#pragma once
/// @file
/// The recall's due queue (docs/memory_and_hubs.md, Memory): the inactive
/// units waiting to be evaluated, keyed by how far their lane's summed growth
/// bound must rise before they can cross zero. A bucketed priority queue
/// over one monotone clock, O(1) per push; its own header so that it is
/// tested alone (tests/neural/due_queue_test.cpp).

#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace darwin::neural::memory {

/// Every unit's key and list link, shared by the due queues of a recall (a
/// unit waits in one queue at a time).
struct due_links {
  explicit due_links(int units)
    : key(static_cast<std::size_t>(units))
    , next(static_cast<std::size_t>(units)) {}
  std::vector<float> key;
  std::vector<int> next;
};

/// The units waiting to be evaluated, by key, for one lane of the recall:
/// its summed growth bound G only grows, and a unit is due once G reaches
/// its key. Buckets of 1 / per_unit in a ring of `buckets` (beyond it, one
/// overflow list), each a list threaded through next, so a push is O(1)
/// and a drain visits the buckets G passed; the least key of G's bucket is
/// kept, so a drain with nothing due costs a comparison (a lane whose G
/// grows slowly keeps its bucket for many steps).
///
/// Contract: keys are >= 0, a unit is in at most one queue of its links at
/// a time, and the G given to drain never decreases. drain(G) moves out
/// exactly the units whose key <= G, in an order fixed by the pushes, when G
/// is at most a ring (buckets / per_unit) ahead of the last drain's; a larger
/// jump (or a G that is not finite) drains a ring per call. When
/// may_be_due(G) is false, no unit is due.
class due_queue {
public:
  /// Buckets of 1 / per_unit of key; `buckets` a power of two.
  due_queue(due_links& links, float per_unit, long buckets)
    : per_unit_(per_unit)
    , ring_(buckets)
    , key_(links.key.data())
    , next_(links.next.data())
    , head_(static_cast<std::size_t>(buckets), -1) {}

  void push(int i, float key) {
    key_[static_cast<std::size_t>(i)] = key;
    const float b = key * per_unit_; // keys are >= 0: truncation = floor
    if (b >= static_cast<float>(base_ + ring_)) {
      link(over_, i);
      over_min_ = std::min(over_min_, key);
      return;
    }
    const long at = std::max(base_, static_cast<long>(b));
    if (at == base_)
      base_min_ = std::min(base_min_, key);
    link(head_[slot(at)], i);
  }

  /// Whether a drain at G may find a unit due (false: none is).
  bool may_be_due(float G) const {
    return G * per_unit_ >= static_cast<float>(base_ + 1) || G >= base_min_;
  }

  /// Moves every unit whose key <= G to `out` (in a fixed order).
  void drain(float G, std::vector<int>& out) {
    // G's bucket, at most a ring ahead (a G that is not finite, from
    // parameters that let u grow without bound, ends the drain too).
    const float b = G * per_unit_;
    const long last = b < static_cast<float>(base_ + ring_)
                        ? static_cast<long>(b)
                        : base_ + ring_;
    for (;; ++base_) {
      // Refilled once the overflow's least key is half a ring ahead, and
      // then everything that fits the ring: at least half a ring of
      // buckets passes before the next refill (refilling whenever that key
      // entered the ring re-pushed the whole overflow at every bucket when
      // many keys lay just beyond it: plan requests 12 -> 38 ms).
      if (over_ >= 0
          && over_min_ * per_unit_ < static_cast<float>(base_ + ring_ / 2))
        refill();
      int& h = head_[slot(base_)];
      int keep = -1;
      float kept_min = std::numeric_limits<float>::infinity();
      for (int i = h; i >= 0;) {
        const int n = next_[static_cast<std::size_t>(i)];
        const float k = key_[static_cast<std::size_t>(i)];
        if (k <= G) {
          out.push_back(i);
        } else {
          link(keep, i);
          kept_min = std::min(kept_min, k);
        }
        i = n;
      }
      h = -1;
      if (base_ >= last) {
        h = keep;
        base_min_ = kept_min;
        return;
      }
      // The next bucket is scanned before its least key is used.
      base_min_ = std::numeric_limits<float>::infinity();
      for (int i = keep; i >= 0;) { // not due after all: G's bucket
        const int n = next_[static_cast<std::size_t>(i)];
        link(head_[slot(last)], i);
        i = n;
      }
    }
  }

private:
  std::size_t slot(long b) const {
    return static_cast<std::size_t>(b & (ring_ - 1));
  }
  void link(int& head, int i) {
    next_[static_cast<std::size_t>(i)] = head;
    head = i;
  }
  void refill() { // the overflow entries that fit in the ring now
    int i = over_;
    over_ = -1;
    over_min_ = std::numeric_limits<float>::infinity();
    while (i >= 0) {
      const int n = next_[static_cast<std::size_t>(i)];
      push(i, key_[static_cast<std::size_t>(i)]);
      i = n;
    }
  }

  float per_unit_;
  long ring_, base_ = 0;
  float* key_;
  int* next_;
  std::vector<int> head_;
  int over_ = -1;
  float over_min_ = std::numeric_limits<float>::infinity();
  float base_min_ = -1; // least key in bucket base_ (-1: not scanned yet)
};

} // namespace darwin::neural::memory
