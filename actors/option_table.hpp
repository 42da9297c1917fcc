#pragma once
/// @file
/// Every node option as a row (key, kind, range or choices, default, help),
/// made from the option blocks (actors/options.hpp): the node's checks,
/// `darwin options` and the table in docs/running.md read these rows.
/// No CAF here.

#include <cstdint>
#include <string>
#include <vector>

#include "actors/options.hpp"

namespace darwin {

/// What an option's value is.
enum class option_kind {
  string,
  integer,
  boolean,
  duration,
  string_list,
  choice
};

struct option_row {
  std::string key; ///< after "darwin."
  option_kind kind = option_kind::string;
  int64_t min = 0, max = 0;         ///< an integer's range
  std::vector<std::string> choices; ///< a choice's names
  std::string default_text;         ///< as a deployment file writes it
  std::string help;
};

/// The rows of `blocks`, in their order (each block's defaults).
std::vector<option_row> option_rows(const std::vector<option_block>& blocks);

/// What a value of `row` must be, for errors: "a whole number from 0 to
/// 65535", "one of help, quit, propose, random".
std::string describe_value(const option_row& row);

/// A duration as a deployment file writes it: "5s", "500ms".
std::string duration_text(option_duration d);

/// One service for the table of services: its name and what it is for.
struct service_row {
  std::string name;
  std::string summary;
};

/// The options and services as docs/running.md shows them (Markdown), and
/// as `darwin options` prints them.
std::string options_markdown(const std::vector<option_row>& rows,
                             const std::vector<service_row>& services);

/// The lines of docs/running.md between the generated table's markers, or
/// "" when the markers are missing.
std::string generated_part(const std::string& doc);

/// Marks around the generated part of docs/running.md.
constexpr const char* options_begin_mark =
  "<!-- options: written by 'darwin options --markdown', do not edit -->";
constexpr const char* options_end_mark = "<!-- options end -->";

} // namespace darwin
