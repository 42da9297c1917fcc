#include "io/observer/experience.hpp"

#include <algorithm>
#include <string>

#include "neural/memory/schemas.hpp"

namespace darwin::io::observer {

namespace {

namespace mm = neural::memory;

struct event {
  trace_entry e;
  bool keep_body = true;
};

std::size_t rows_of(const std::vector<event>& evs) {
  std::size_t n = 4; // terminate, reward, root goal, goal object
  for (const auto& v : evs)
    n += 1 + (v.e.goal_object ? 0 : v.e.objects.size())
         + (v.keep_body && !v.e.body.empty() ? 1 : 0);
  return n;
}

// 0. An exploration that changed nothing - the step after it is the one
// that failed, failing again with the same objects and body state - is
// left out with that repeated failure, and so is a failed step run again at
// once that failed the same way: memory keeps what worked. Returns the
// steps left out.
int drop_futile(std::vector<event>& evs) {
  auto same_failure = [](const trace_entry& a, const trace_entry& b) {
    return !a.ok && !b.ok && a.action == b.action && a.objects == b.objects
           && a.body == b.body;
  };
  int futile = 0;
  for (std::size_t k = 0; k + 1 < evs.size();) {
    if (same_failure(evs[k].e, evs[k + 1].e)) {
      evs.erase(evs.begin() + static_cast<long>(k) + 1);
      ++futile;
    } else if (k + 2 < evs.size() && evs[k + 1].e.ok
               && same_failure(evs[k].e, evs[k + 2].e)) {
      evs.erase(evs.begin() + static_cast<long>(k) + 1,
                evs.begin() + static_cast<long>(k) + 3);
      futile += 2;
    } else
      ++k;
  }
  return futile;
}

// 1. The body states of the steps that went well (not the help answers),
// from the first on, while the sheet is too small. Returns how many.
int drop_good_bodies(std::vector<event>& evs, std::size_t limit) {
  int n = 0;
  for (auto& v : evs) {
    if (rows_of(evs) <= limit)
      break;
    if (v.e.ok && v.e.action != mm::act::seek_help && !v.e.body.empty()
        && v.keep_body) {
      v.keep_body = false;
      ++n;
    }
  }
  return n;
}

// 2. A failure memory's plan recovered from (no exploration between it and
// the same step's success) with that recovery, from the first on: memory
// knows it; the step's success stays. Returns the steps left out.
int drop_recoveries(std::vector<event>& evs, std::size_t limit) {
  int n = 0;
  for (std::size_t k = 0; rows_of(evs) > limit && k < evs.size(); ++k) {
    if (evs[k].e.ok || evs[k].e.exploration)
      continue;
    std::size_t m = k + 1;
    bool explored = false;
    for (; m < evs.size(); ++m) {
      explored = explored || evs[m].e.exploration;
      if (evs[m].e.ok && evs[m].e.action == evs[k].e.action
          && evs[m].e.objects == evs[k].e.objects)
        break;
    }
    if (m == evs.size() || explored)
      continue;
    n += static_cast<int>(m - k);
    evs.erase(evs.begin() + static_cast<long>(k),
              evs.begin() + static_cast<long>(m));
  }
  return n;
}

// 3. The steps that went well before the first failure, from the first.
// Returns how many.
int drop_early_steps(std::vector<event>& evs, std::size_t limit) {
  int n = 0;
  while (rows_of(evs) > limit && !evs.empty() && evs.front().e.ok
         && std::any_of(evs.begin(), evs.end(),
                        [](const event& v) { return !v.e.ok; })) {
    evs.erase(evs.begin());
    ++n;
  }
  return n;
}

// What the summary says was left out.
std::string summary_of(int futile, int recovered, int bodies, int steps) {
  std::string s;
  if (futile > 0)
    s = "left out " + std::to_string(futile) + " step(s) that changed nothing";
  if (recovered > 0)
    s += (s.empty() ? "left out " : "; and ") + std::to_string(recovered)
         + " step(s) of a recovery memory knew";
  if (bodies + steps > 0)
    s += (s.empty() ? "left out " : "; and ") + std::to_string(bodies)
         + " body state(s) of steps that went well and " + std::to_string(steps)
         + " step(s) before the first failure";
  return s;
}

} // namespace

std::optional<experience> form_experience(const std::vector<trace_entry>& trace,
                                          int root_action,
                                          const std::vector<int>& root_object,
                                          bool failed, std::string* why_not) {
  auto refuse = [&](std::string why) -> std::optional<experience> {
    if (why_not)
      *why_not = std::move(why);
    return std::nullopt;
  };
  std::vector<event> evs;
  for (const auto& t : trace)
    if (t.action != mm::act::terminate)
      evs.push_back({t, true});
  if (evs.empty())
    return refuse("the trace holds no action");
  const auto limit = static_cast<std::size_t>(mm::rows);
  // The summarising rules, in order, each only while the sheet is too small
  // (but the first, which always applies).
  const int futile = drop_futile(evs);
  const int bodies = drop_good_bodies(evs, limit);
  const int recovered = drop_recoveries(evs, limit);
  const int steps = drop_early_steps(evs, limit);
  if (rows_of(evs) > limit)
    return refuse("the experience needs " + std::to_string(rows_of(evs))
                  + " rows even summarised; the sheet holds "
                  + std::to_string(mm::rows));
  experience x;
  x.summary = summary_of(futile, recovered, bodies, steps);
  for (const auto& v : evs) {
    x.rows.push_back({mm::row_kind::action, {v.e.action}});
    if (!v.e.goal_object)
      for (const auto& o : v.e.objects)
        x.rows.push_back({mm::row_kind::object_arg, o});
    if (v.keep_body && !v.e.body.empty())
      x.rows.push_back({mm::row_kind::body_state, v.e.body});
  }
  // Every action done counts for the reward, the ones left out too.
  x.action_events = static_cast<int>(evs.size()) + steps + futile + recovered;
  x.failed = failed;
  x.reward = failed ? mm::failure_reward : mm::self_reward(x.action_events);
  x.rows.push_back({mm::row_kind::action, {mm::act::terminate}});
  x.rows.push_back({mm::row_kind::reward, {x.reward}});
  x.rows.push_back({mm::row_kind::root_goal, {root_action}});
  x.rows.push_back({mm::row_kind::goal_object, root_object});
  return x;
}

} // namespace darwin::io::observer
