#pragma once
/// @file
/// The hubs' vocabulary file (config/hubs/vocabulary.json): verbs and
/// their action slots, nouns with their colour, shape and object-hub
/// neurons, and the body->action exploration table.

#include <string>

#include "neural/hubs/hubs.hpp"

namespace darwin::io {

/// Reads and validates a vocabulary; throws std::runtime_error naming the
/// file and the entry at fault.
neural::vocabulary load_vocabulary(const std::string& path);

/// config/hubs/vocabulary.json of the configuration directory.
std::string default_vocabulary_path();

} // namespace darwin::io
