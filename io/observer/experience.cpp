#include "io/observer/experience.hpp"

#include <algorithm>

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
  experience x;
  int bodies_left_out = 0, steps_left_out = 0, futile = 0;
  // 0. An exploration that changed nothing - the step after it is the one
  // that failed, failing again with the same objects and body state - is
  // left out with that repeated failure, and so is a failed step run again
  // at once that failed the same way: memory keeps what worked.
  auto same_failure = [](const trace_entry& a, const trace_entry& b) {
    return !a.ok && !b.ok && a.action == b.action && a.objects == b.objects
           && a.body == b.body;
  };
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
  // 1. The body states of the steps that went well (not the help answers),
  // from the first on.
  for (auto& v : evs) {
    if (rows_of(evs) <= limit)
      break;
    if (v.e.ok && v.e.action != mm::act::seek_help && !v.e.body.empty()
        && v.keep_body) {
      v.keep_body = false;
      ++bodies_left_out;
    }
  }
  // 2. A failure memory's plan recovered from (no exploration between it
  // and the same step's success) with that recovery, from the first on:
  // memory knows it; the step's success stays.
  int recovered_left_out = 0;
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
    recovered_left_out += static_cast<int>(m - k);
    evs.erase(evs.begin() + static_cast<long>(k),
              evs.begin() + static_cast<long>(m));
  }
  // 3. The steps that went well before the first failure, from the first.
  while (rows_of(evs) > limit && !evs.empty() && evs.front().e.ok
         && std::any_of(evs.begin(), evs.end(),
                        [](const event& v) { return !v.e.ok; })) {
    evs.erase(evs.begin());
    ++steps_left_out;
  }
  if (rows_of(evs) > limit)
    return refuse("the experience needs " + std::to_string(rows_of(evs))
                  + " rows even summarised; the sheet holds "
                  + std::to_string(mm::rows));
  if (futile > 0)
    x.summary =
      "left out " + std::to_string(futile) + " step(s) that changed nothing";
  if (recovered_left_out > 0)
    x.summary += (x.summary.empty() ? "left out " : "; and ")
                 + std::to_string(recovered_left_out)
                 + " step(s) of a recovery memory knew";
  if (bodies_left_out + steps_left_out > 0)
    x.summary += (x.summary.empty() ? "left out " : "; and ")
                 + std::to_string(bodies_left_out)
                 + " body state(s) of steps that went well and "
                 + std::to_string(steps_left_out)
                 + " step(s) before the first failure";
  for (const auto& v : evs) {
    x.rows.push_back({mm::row_kind::action, {v.e.action}});
    if (!v.e.goal_object)
      for (const auto& o : v.e.objects)
        x.rows.push_back({mm::row_kind::object_arg, o});
    if (v.keep_body && !v.e.body.empty())
      x.rows.push_back({mm::row_kind::body_state, v.e.body});
  }
  // Every action done counts for the reward, the ones left out too.
  x.action_events =
    static_cast<int>(evs.size()) + steps_left_out + futile + recovered_left_out;
  x.failed = failed;
  x.reward = failed ? mm::failure_reward : mm::self_reward(x.action_events);
  x.rows.push_back({mm::row_kind::action, {mm::act::terminate}});
  x.rows.push_back({mm::row_kind::reward, {x.reward}});
  x.rows.push_back({mm::row_kind::root_goal, {root_action}});
  x.rows.push_back({mm::row_kind::goal_object, root_object});
  return x;
}

} // namespace darwin::io::observer
