#pragma once
/// @file
/// A TCP endpoint as people write it.

#include <cstdint>
#include <string>
#include <utility>

namespace darwin::io {

/// "tcp://host:port" or "host:port" -> (host, port); throws
/// std::invalid_argument naming the text.
std::pair<std::string, uint16_t> parse_endpoint(const std::string& text);

} // namespace darwin::io
