#pragma once
/// @file
/// Base64 (RFC 4648, with padding) through OpenSSL's EVP encoder: how the
/// controller protocol carries PNG frames on a text line.

#include <cstdint>
#include <string>
#include <vector>

namespace darwin::io {

std::string base64_encode(const std::vector<uint8_t>& bytes);

/// Throws std::invalid_argument for text that is not padded base64.
std::vector<uint8_t> base64_decode(const std::string& text);

} // namespace darwin::io
