#pragma once
/// @file
/// Words of the proto-language compared as the manual types them ("Rea
/// FBox" = "rea fbox"): ASCII case folded.

#include <cctype>
#include <string>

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

} // namespace darwin::io
