#pragma once
/// @file
/// What the observer core's tests share: a goal, a memory that plans for it
/// (the real planner), a scene, and a cell that answers the primitives.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/hubs/vocabulary_file.hpp"
#include "io/observer/goal.hpp"
#include "neural/memory/episodic_memory.hpp"
#include "neural/memory/planner.hpp"
#include "neural/memory/schemas.hpp"

namespace darwin::test::observer_core {

using namespace darwin::io::observer;
namespace mm = darwin::neural::memory;
using kind = command::kind;

inline const neural::vocabulary& vocab() {
  static const auto v = io::load_vocabulary(io::default_vocabulary_path());
  return v;
}

// A goal, a memory that plans for it, a scene, and a cell that answers the
// primitives (all succeed unless `act` says otherwise).
struct cell {
  goal g;
  mm::episodic_memory mem;
  std::vector<seen_object> scene = {
    {"fuse#1", "fuse", {0.55, -0.05, 0.02}, 0.3},
    {"stan#1", "stan", {0.60, 0.15, 0.0}, 0.0}};
  std::function<outcome(const command&)> act = [](const command&) {
    return outcome::success();
  };
  // The body->action map, as the vocabulary pairs it (the hubs' neural
  // map is tested with the hubs).
  std::function<std::vector<int>(const std::vector<int>&)> propose =
    [](const std::vector<int>& body) {
      for (const auto& e : vocab().explore)
        if (e.body == body)
          return e.actions;
      return std::vector<int>{};
    };
  // The arm went to its rest posture (look_from_rest): what the camera
  // sees then.
  std::function<void(std::vector<seen_object>&)> at_rest =
    [](std::vector<seen_object>&) {};
  std::vector<command> done;       // every command, in order
  std::vector<plan_query> queries; // what memory was asked

  explicit cell(std::vector<std::vector<mm::sheet_row>> episodes,
                goal_options o = {})
    : g(vocab(), o) {
    for (const auto& e : episodes)
      mem.store(mm::encode(e));
  }

  plan_result answer(const plan_query& q) { return mm::make_plan(mem, q); }

  // Answers commands until the goal ends (at most `limit` of them).
  void run(std::optional<command> c, int limit = 100) {
    for (int i = 0; c && i < limit; ++i) {
      done.push_back(*c);
      if (c->what == kind::look)
        c = g.on_scene(scene);
      else if (c->what == kind::look_from_rest) {
        at_rest(scene);
        c = g.on_scene(scene);
      } else if (c->what == kind::ask_plan) {
        queries.push_back(c->query);
        c = g.on_plan(answer(c->query));
      } else if (c->what == kind::propose)
        c = g.on_proposals(propose(c->query.body));
      else
        c = g.on_primitive(act(*c));
    }
  }

  std::vector<kind> kinds() const {
    std::vector<kind> out;
    for (const auto& c : done)
      out.push_back(c.what);
    return out;
  }
};

inline std::vector<report::kind> kinds_of(const std::vector<report>& rs) {
  std::vector<report::kind> out;
  for (const auto& r : rs)
    out.push_back(r.what);
  return out;
}

} // namespace darwin::test::observer_core
