#pragma once
/// @file
/// Strict number parsing for every text edge (console, RPC, command line,
/// protocol): the whole token must be the number, doubles must be finite,
/// integers must fit. Errors name what was being read and quote the token
/// (shortened, so a huge token cannot flood a reply).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace darwin::io {

/// The number `text` spells, or nothing ("500abc", "", "nan", "1e999").
std::optional<double> to_double(std::string_view text);

/// The integer `text` spells, or nothing ("12.5", "99999999999999999999").
std::optional<long long> to_integer(std::string_view text);

/// `text` as a finite double; throws std::invalid_argument
/// "WHAT must be a number, not 'TEXT'".
double parse_double(std::string_view text, const std::string& what);

/// `text` as an integer in [lo, hi]; throws std::invalid_argument
/// "WHAT must be an integer from LO to HI, not 'TEXT'".
long long parse_integer(std::string_view text, const std::string& what,
                        long long lo, long long hi);

/// A point given in metres as people read it: "(650.0 50.0 200.0) mm"
/// (one decimal; huge or odd values in %g form, so a message stays short).
std::string format_mm(double x_m, double y_m, double z_m);
inline std::string format_mm(const Eigen::Vector3d& p_m) {
  return format_mm(p_m.x(), p_m.y(), p_m.z());
}

/// `text` with its control characters shown as \xNN, so that text from a
/// user or a peer never reaches a terminal raw (an escape sequence would
/// move its cursor or set its title); keep_lines keeps newlines and tabs.
std::string visible(std::string_view text, bool keep_lines = false);

/// `text` quoted for an error message, cut to 40 characters with "...",
/// shown visible().
std::string quoted(std::string_view text);

} // namespace darwin::io
