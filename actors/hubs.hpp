#pragma once
/// @file
/// The hubs service's options (actors/hubs.cpp).

#include <string>

#include "actors/options.hpp"

namespace darwin {

struct hubs_options {
  std::string vocabulary; ///< "": config/hubs/vocabulary.json

  /// The vocabulary file in use.
  std::string vocabulary_path() const;

  template <class F>
  void each(F&& f) {
    f(vocabulary, {"hubs.vocabulary", "the hubs' vocabulary file (\"\": "
                                      "config/hubs/vocabulary.json)"});
  }
};

} // namespace darwin
