#pragma once
/// @file
/// Where console lines come from: a terminal with line editing and history
/// (libedit, history in ~/.darwin_history), or any stream (a script, a
/// pipe) read plainly.

#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <thread>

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

/// A terminal's lines read on their own thread, so that one typed while
/// the line before it runs can be taken out of turn (`stop`): next gives
/// the lines in order, take_if the first waiting one that `pred` accepts.
/// The thread ends at the input's end or after a line `last` accepts
/// (`quit`), and is joined then; otherwise it is left blocked in its read.
class line_reader {
public:
  line_reader(line_input& in, std::function<bool(const std::string&)> last);
  ~line_reader();
  line_reader(const line_reader&) = delete;
  line_reader& operator=(const line_reader&) = delete;

  /// The next line; false at the end of the input.
  bool next(std::string& line);
  /// The first line read and not yet taken that `pred` accepts.
  std::optional<std::string>
  take_if(const std::function<bool(const std::string&)>& pred);

private:
  struct shared;
  std::shared_ptr<shared> s_;
  std::thread reader_;
};

/// Whether stdin is a terminal.
bool stdin_is_terminal();

} // namespace darwin::cli
