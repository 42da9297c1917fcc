#pragma once
/// @file
/// Words of the proto-language compared as the manual types them ("Rea
/// FBox" = "rea fbox"): ASCII case folded; and the closest of a list of
/// words to a typo, for "did you mean" messages.

#include <cctype>
#include <cstddef>
#include <string>
#include <vector>

namespace darwin::io {

/// `s` in lower case (ASCII).
inline std::string lower(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Whether two words are the same word, case aside.
inline bool same_word(const std::string& a, const std::string& b) {
  return lower(a) == lower(b);
}

/// Levenshtein distance (insertions, deletions, substitutions).
std::size_t edit_distance(const std::string& a, const std::string& b);

/// Edit distance counting a swap of two neighbours as one edit.
std::size_t typo_distance(const std::string& a, const std::string& b);

/// The word of `candidates` closest to `word` (case aside) if it is a
/// plausible typo of it: at most max(1, length / 3) edits. Empty if none.
std::string closest_word(const std::string& word,
                         const std::vector<std::string>& candidates);

} // namespace darwin::io
