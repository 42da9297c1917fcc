#include "neural/hubs/word_encoding.hpp"

#include <algorithm>
#include <cctype>

namespace darwin::neural {

word_encoder::word_encoder(std::string alphabet, std::size_t positions)
  : alphabet_(std::move(alphabet))
  , positions_(positions) {
  if (alphabet_.empty() || positions_ == 0)
    throw std::invalid_argument("word_encoder: empty alphabet or no positions");
  std::fill(std::begin(slot_), std::end(slot_), -1);
  for (std::size_t i = 0; i < alphabet_.size(); ++i) {
    auto c = static_cast<unsigned char>(alphabet_[i]);
    if (!std::isalpha(c))
      throw std::invalid_argument("word_encoder: alphabet holds a non-letter");
    auto& s = slot_[std::tolower(c) - 'a'];
    if (s != -1)
      throw std::invalid_argument("word_encoder: letter twice in alphabet");
    s = static_cast<int>(i);
  }
}

std::vector<std::size_t>
word_encoder::active_units(std::string_view word) const {
  if (word.empty())
    throw unencodable_word("cannot encode an empty word");
  std::vector<std::size_t> out;
  for (std::size_t pos = 0; pos < word.size(); ++pos) {
    auto c = static_cast<unsigned char>(word[pos]);
    if (!std::isalpha(c) || c > 127)
      throw unencodable_word("cannot encode '" + std::string{word}
                             + "': character " + std::to_string(pos + 1)
                             + " is not a letter");
    if (pos >= positions_)
      continue; // truncated: only the first positions_ letters are coded
    auto s = slot_[std::tolower(c) - 'a'];
    if (s >= 0)
      out.push_back(pos * alphabet_.size() + static_cast<std::size_t>(s));
  }
  if (out.empty())
    throw unencodable_word("cannot encode '" + std::string{word}
                           + "': none of its letters is in the alphabet '"
                           + alphabet_ + "'");
  return out; // ascending by construction: one unit per position at most
}

Eigen::VectorXd word_encoder::encode(std::string_view word) const {
  Eigen::VectorXd s = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(size()));
  for (auto i : active_units(word))
    s[static_cast<Eigen::Index>(i)] = 1.0;
  return s;
}

} // namespace darwin::neural
