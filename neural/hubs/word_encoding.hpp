#pragma once
/// @file
/// Words to binary stimulus vectors (docs/memory_and_hubs.md, Hubs,
/// manual 7.3.1).

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace darwin::neural {

/// Thrown for a word that has no encoding (empty, no known letter, or a
/// character that is not a letter).
class unencodable_word : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

/// The letter-by-position code of the original observer: 20 letter slots in
/// English frequency order, 6 positions, so a 120-d binary vector with
/// s[pos * 20 + slot(letter)] = 1. Letters without a slot (b k v x q z)
/// keep their position but set nothing. Only the first `positions` letters
/// count: longer words are truncated, never overflowed.
class word_encoder {
public:
  static constexpr std::string_view default_alphabet = "etaoinshrdlcumwfgypj";
  static constexpr std::size_t default_positions = 6;

  explicit word_encoder(std::string alphabet = std::string{default_alphabet},
                        std::size_t positions = default_positions);

  /// Length of the stimulus vector: positions * alphabet size.
  std::size_t size() const noexcept { return positions_ * alphabet_.size(); }

  /// Active unit indices of `word`, ascending; throws unencodable_word.
  std::vector<std::size_t> active_units(std::string_view word) const;

  /// The dense stimulus vector of `word`; throws unencodable_word.
  Eigen::VectorXd encode(std::string_view word) const;

private:
  std::string alphabet_;
  std::size_t positions_;
  int slot_[26];
};

} // namespace darwin::neural
