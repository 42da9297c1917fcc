#pragma once
/// @file
/// What actors/node_config.cpp and actors/config_file.cpp share: every
/// option's row by key, and the checks of a deployment file and of CAF's
/// parser that CAF does not make itself. Internal to the actors layer.

#include <map>
#include <string>
#include <vector>

#include <caf/error.hpp>

#include "actors/node.hpp"
#include "actors/option_table.hpp"

namespace darwin::config_detail {

/// An option's row, or a group ("pmp" of "pmp.robot").
struct table_entry {
  option_row row;
  bool group = false;
};

/// Every option and group by key ("pmp.rpc-port", "pmp").
const std::map<std::string, table_entry>& option_table();

/// Why deployment file `path` cannot be read as written, which CAF's parser
/// reports as a bare parser_error or not at all: a UTF-8 byte-order mark,
/// Windows line ends, a NUL byte (CAF drops the rest of its line), a
/// section twice (the second would silently override the first); or "".
std::string check_file_text(const std::string& path);

/// Why the darwin options of deployment file `path` have values of the
/// wrong kind or range (after check_file_text's reasons) (CAF would drop them
/// without a word), or "".
std::string check_file_types(const std::string& path);

/// CAF's parser error as a user would say it, naming the option and what is
/// wrong with its value.
std::string describe_parse_error(const caf::error& err);

/// The values of the file's nested sections ([darwin.pmp]) as command-line
/// options (CAF 0.17.6 reads [darwin] but silently skips them).
std::vector<std::string> nested_sections_as_args(const std::string& path);

/// `--darwin.X=true` / `=false` of a boolean option as CAF's bare flag (or
/// nothing).
void bools_as_flags(std::vector<std::string>& args);

/// Where block `b`'s values live in a context: the node's own options are
/// its base, every other block one struct of its option set.
void* storage_of(node_context& c, const option_block& b);

/// Every integer within its range, every duration positive, every choice
/// one of its names, then each block's own rules: "" or what is wrong.
std::string check_values(node_config& cfg);

} // namespace darwin::config_detail
