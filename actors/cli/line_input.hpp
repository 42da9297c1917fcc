#pragma once
/// @file
/// Where console lines come from: a terminal with line editing and history
/// (libedit, history in ~/.darwin_history), or any stream (a script, a
/// pipe) read plainly.

#include <iosfwd>
#include <memory>
#include <string>

namespace darwin::cli {

class line_input {
public:
  /// Reads `in`; when it is the terminal's stdin, through libedit with
  /// `prompt`.
  line_input(std::istream& in, bool terminal, std::string prompt);
  ~line_input();
  line_input(const line_input&) = delete;
  line_input& operator=(const line_input&) = delete;

  /// The next line; false at the end of the input.
  bool next(std::string& line);
  /// Whether lines come from a terminal (echo them otherwise).
  bool terminal() const noexcept { return terminal_; }

private:
  std::istream& in_;
  bool terminal_;
  std::string prompt_;
  std::string history_;
};

/// Whether stdin is a terminal.
bool stdin_is_terminal();

} // namespace darwin::cli
