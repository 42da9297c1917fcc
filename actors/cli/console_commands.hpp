#pragma once
/// @file
/// The console's words as data: each command's word, how many arguments it
/// takes, its usage and help line. The console actor dispatches through
/// this table; `help` and the one-line messages for malformed lines come
/// from it. Pure (no CAF): tested on its own.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace darwin::cli {

struct command_spec {
  std::string word;
  std::size_t min_args = 0;
  std::size_t max_args = 0; ///< `many`: no upper bound
  std::string usage;        ///< "reach X Y Z"
  std::string help;         ///< one line (wrapped by help_text)
  static constexpr std::size_t many = static_cast<std::size_t>(-1);
};

/// Every console command, in the order `help` lists them.
const std::vector<command_spec>& console_commands();

/// The command spelled `word` (any case; `exit` is `quit`), if any.
const command_spec* find_command(const std::string& word);

/// A console line split into words. A line starting with `!` is expected
/// to fail (scripts replaying deliberate errors): its outcome is inverted.
struct console_line {
  bool expect_failure = false;
  bool comment = false; ///< `# ...`: nothing to do
  std::vector<std::string> words;
};
console_line split_line(const std::string& line);

/// What a script says when some of its lines failed: "N command(s) [of
/// SOURCE] failed (line a, b); a line expected to fail starts with '!'".
std::string failed_lines_text(const std::vector<std::size_t>& lines,
                              const std::string& source = {});

/// Why `n` arguments do not fit `c` ("'reach' takes 3 arguments, got 2:
/// reach X Y Z"), or nothing when they fit.
std::optional<std::string> argument_error(const command_spec& c, std::size_t n);

/// What to say of a word that is neither a command nor a verb: the closest
/// command or verb if it looks like a typo, and what is expected.
std::string unknown_word(const std::string& word,
                         const std::vector<std::string>& verbs);

/// `help`: every command (and the goal form, with the verbs); `help WORD`:
/// that command's usage and help, or nothing for a word that is none.
std::string help_text(const std::vector<std::string>& verbs);
std::optional<std::string> help_text(const std::string& word);

} // namespace darwin::cli
