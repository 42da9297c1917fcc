#pragma once
/// @file
/// The hubs' learnt maps on disk (DIR/hubs.json beside the memory
/// versions): the word, colour and shape maps' weights, W_action, W_object
/// and W_body_action, with the fingerprint of the vocabulary they were
/// learnt from and a checksum. Written atomically.

#include <string>

#include "neural/hubs/hubs.hpp"

namespace darwin::io {

/// A fingerprint of a vocabulary (FNV-1a of its canonical JSON).
std::string fingerprint(const neural::vocabulary& v);

void save_hub_maps(const neural::hubs& h, const std::string& path);

/// Reads maps learnt from `v`; throws std::runtime_error naming the file
/// when it is damaged, of another shape, or learnt from another vocabulary.
neural::hubs load_hub_maps(const std::string& path,
                           const neural::vocabulary& v);

/// The hubs for `v`: loaded from `path` when it holds maps of this
/// vocabulary, else learnt and saved there. `learnt` tells which.
neural::hubs load_or_learn_hubs(const std::string& path,
                                const neural::vocabulary& v,
                                bool* learnt = nullptr);

} // namespace darwin::io
