#pragma once
/// @file
/// Credentials for motion: a token in a file only its owner can read. The
/// robot controller (darwin controller-sim) and the PMP text RPC give
/// motion control only to a client that presents it (docs/protocols.md).

#include <cstddef>
#include <string>

namespace darwin::io {

/// $DARWIN_TOKEN_FILE, else $XDG_CONFIG_HOME/darwin/controller.token, else
/// $HOME/.config/darwin/controller.token.
std::string default_token_path();

/// The shortest token read_token accepts: 16 hex digits are 64 bits, far
/// beyond guessing over a socket (darwin writes 32).
inline constexpr std::size_t min_token_length = 16;

/// The token in `path`. Throws std::runtime_error naming the file when it
/// is missing, not a regular file, readable or writable by group or others
/// ("chmod 600"), empty, holds more than one word, or a token shorter than
/// min_token_length.
std::string read_token(const std::string& path);

/// The token in `path`; when the file does not exist, creates it (and its
/// directory, mode 0700) with 32 random hex digits, mode 0600.
std::string ensure_token(const std::string& path);

/// Compares two tokens in time independent of where they differ.
bool same_token(const std::string& a, const std::string& b);

} // namespace darwin::io
