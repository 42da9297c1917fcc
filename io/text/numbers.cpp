#include "io/text/numbers.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace darwin::io {

namespace {

// Decimal notation only: strtod also reads hex ("0x10" is 16, "0x1p4" too)
// and "inf" or "nan", which no darwin protocol means (#38 S17).
bool decimal(std::string_view t) {
  std::size_t i = 0;
  auto digits = [&] {
    const std::size_t from = i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9')
      ++i;
    return i - from;
  };
  if (i < t.size() && (t[i] == '+' || t[i] == '-'))
    ++i;
  std::size_t mantissa = digits();
  if (i < t.size() && t[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0)
    return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-'))
      ++i;
    if (digits() == 0)
      return false;
  }
  return i == t.size();
}

} // namespace

std::optional<double> to_double(std::string_view text) {
  if (text.empty() || text.size() > 64 || !decimal(text))
    return std::nullopt;
  const std::string s{text}; // strtod needs the terminating zero
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)
      || std::isspace(static_cast<unsigned char>(s.front())))
    return std::nullopt;
  return v;
}

std::optional<long long> to_integer(std::string_view text) {
  if (text.empty() || text.size() > 32)
    return std::nullopt;
  const std::string s{text};
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE
      || std::isspace(static_cast<unsigned char>(s.front())))
    return std::nullopt;
  return v;
}

std::string format_mm(double x_m, double y_m, double z_m) {
  std::string out = "(";
  for (double v : {x_m, y_m, z_m}) {
    const double mm = v * 1e3;
    char buf[32];
    if (std::isfinite(mm) && std::abs(mm) < 1e7)
      std::snprintf(buf, sizeof buf, "%.1f", mm);
    else
      std::snprintf(buf, sizeof buf, "%.4g", mm);
    out += (out.size() > 1 ? " " : "") + std::string{buf};
  }
  return out + ") mm";
}

std::string visible(std::string_view text, bool keep_lines) {
  // Control characters as \xNN: an echoed escape sequence must not move a
  // terminal's cursor, clear its screen or set its title.
  std::string shown;
  shown.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 || c == 0x7f) && !(keep_lines && (c == '\n' || c == '\t'))) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      shown += hex;
    } else {
      shown += ch;
    }
  }
  return shown;
}

std::string quoted(std::string_view text) {
  if (text.size() <= 40)
    return "'" + visible(text) + "'";
  return "'" + visible(text.substr(0, 37)) + "...'";
}

double parse_double(std::string_view text, const std::string& what) {
  if (auto v = to_double(text))
    return *v;
  throw std::invalid_argument(what + " must be a number, not " + quoted(text));
}

long long parse_integer(std::string_view text, const std::string& what,
                        long long lo, long long hi) {
  auto v = to_integer(text);
  if (v && *v >= lo && *v <= hi)
    return *v;
  throw std::invalid_argument(what + " must be an integer from "
                              + std::to_string(lo) + " to " + std::to_string(hi)
                              + ", not " + quoted(text));
}

} // namespace darwin::io
