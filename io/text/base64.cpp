#include "io/text/base64.hpp"

#include <stdexcept>

#include <openssl/evp.h>

namespace darwin::io {

std::string base64_encode(const std::vector<uint8_t>& bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3), '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                bytes.data(), static_cast<int>(bytes.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

std::vector<uint8_t> base64_decode(const std::string& text) {
  if (text.size() % 4 != 0)
    throw std::invalid_argument("base64: " + std::to_string(text.size())
                                + " characters, not a multiple of 4");
  std::vector<uint8_t> out(text.size() / 4 * 3);
  const int n = EVP_DecodeBlock(
    out.data(), reinterpret_cast<const unsigned char*>(text.data()),
    static_cast<int>(text.size()));
  if (n < 0)
    throw std::invalid_argument("base64: a character outside the alphabet");
  // EVP_DecodeBlock counts the padding as zero bytes: take them off.
  std::size_t pad = 0;
  for (auto i = text.rbegin(); i != text.rend() && *i == '=' && pad < 2; ++i)
    ++pad;
  out.resize(static_cast<std::size_t>(n) - pad);
  return out;
}

} // namespace darwin::io
