#include "io/text/words.hpp"

#include <algorithm>
#include <utility>

namespace darwin::io {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min(
        {row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::size_t typo_distance(const std::string& a, const std::string& b) {
  std::size_t d = edit_distance(a, b);
  for (std::size_t i = 0; i + 1 < a.size(); ++i) {
    std::string s = a;
    std::swap(s[i], s[i + 1]);
    d = std::min(d, 1 + edit_distance(s, b));
  }
  return d;
}

std::string closest_word(const std::string& word,
                         const std::vector<std::string>& candidates) {
  const auto w = lower(word);
  const std::size_t most = std::max<std::size_t>(1, w.size() / 3);
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    // Lengths further apart than `most` cannot be close: skipped, so a
    // huge token costs nothing.
    const std::size_t gap =
      w.size() > c.size() ? w.size() - c.size() : c.size() - w.size();
    if (gap > most)
      continue;
    const auto d = typo_distance(w, lower(c));
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  if (best.empty() || best_d > most)
    return {};
  return best;
}

} // namespace darwin::io
