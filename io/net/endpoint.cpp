#include "io/net/endpoint.hpp"

#include <stdexcept>

namespace darwin::io {

std::pair<std::string, uint16_t> parse_endpoint(const std::string& text) {
  std::string t = text;
  if (t.rfind("tcp://", 0) == 0)
    t = t.substr(6);
  auto colon = t.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == t.size())
    throw std::invalid_argument("'" + text
                                + "' is not an endpoint (tcp://HOST:PORT)");
  try {
    std::size_t used = 0;
    int port = std::stoi(t.substr(colon + 1), &used);
    if (used != t.size() - colon - 1 || port <= 0 || port > 65535)
      throw std::invalid_argument("port");
    return {t.substr(0, colon), static_cast<uint16_t>(port)};
  } catch (const std::exception&) {
    throw std::invalid_argument("'" + text + "': the port must be 1-65535");
  }
}

} // namespace darwin::io
