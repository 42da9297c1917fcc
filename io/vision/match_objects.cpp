#include "io/vision/match_objects.hpp"

#include <cstdio>
#include <limits>

namespace darwin::io {

namespace {

// The nearest known object of s's class not matched yet, within max_d:
// its index (or -1) and distance.
std::pair<int, double> nearest_unmatched(const std::vector<sighting>& known,
                                         const std::vector<bool>& used,
                                         const sighting& s, double max_d) {
  int best = -1;
  double best_d = max_d;
  for (std::size_t k = 0; k < known.size(); ++k) {
    if (used[k] || known[k].object_class != s.object_class)
      continue;
    const double d = (known[k].position_m - s.position_m).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  return {best, best_d};
}

} // namespace

match_result match_objects(const std::vector<sighting>& known,
                           const std::vector<sighting>& seen,
                           std::map<std::string, int>& counters,
                           const match_options& o,
                           std::vector<sighting>* lost) {
  match_result out;
  out.ids.assign(seen.size(), "");
  std::vector<bool> used(known.size());
  auto take = [&](std::size_t i, int k, double d, bool report) {
    used[static_cast<std::size_t>(k)] = true;
    out.ids[i] = known[static_cast<std::size_t>(k)].id;
    if (report) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "moved %s %.1f mm", out.ids[i].c_str(),
                    d * 1e3);
      out.events.push_back(buf);
    }
  };
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (auto [k, d] = nearest_unmatched(known, used, seen[i], o.same_m); k >= 0)
      take(i, k, d, d > o.moved_m);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (!out.ids[i].empty())
      continue;
    auto [k, d] = nearest_unmatched(known, used, seen[i],
                                    std::numeric_limits<double>::infinity());
    if (k >= 0) {
      take(i, k, d, true);
      continue;
    }
    if (lost != nullptr) {
      std::vector<bool> none(lost->size());
      auto [b, bd] = nearest_unmatched(*lost, none, seen[i],
                                       std::numeric_limits<double>::infinity());
      if (b >= 0) {
        out.ids[i] = (*lost)[static_cast<std::size_t>(b)].id;
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "reappeared %s %.1f mm from where it vanished",
                      out.ids[i].c_str(), bd * 1e3);
        out.events.push_back(buf);
        lost->erase(lost->begin() + b);
        continue;
      }
    }
    const auto& c = seen[i].object_class;
    out.ids[i] = c + "#" + std::to_string(++counters[c]);
    out.events.push_back("appeared " + out.ids[i]);
  }
  for (std::size_t k = 0; k < known.size(); ++k)
    if (!used[k]) {
      out.events.push_back("vanished " + known[k].id);
      if (lost != nullptr)
        lost->push_back(known[k]);
    }
  return out;
}

} // namespace darwin::io
