#pragma once
/// @file
/// Writing files so that a crash never leaves them half-written, and a
/// checksum to tell a damaged file from a good one.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace darwin::io {

/// Writes `content` to `path` atomically: a temporary file in the same
/// directory, fsync, rename over `path`, fsync of the directory. Readers
/// see the old file or the new one, never a mix. Throws std::runtime_error
/// naming the path on failure (the old file is then untouched). `mode` is
/// the new file's (0600 for a private key).
void write_file_atomically(const std::string& path, std::string_view content,
                           unsigned mode = 0644);

/// Reads a whole file; throws std::runtime_error naming the path.
std::string read_file(const std::string& path);

/// 64-bit FNV-1a of `data`, as 16 hex digits.
std::string fnv1a64_hex(std::string_view data);

} // namespace darwin::io
