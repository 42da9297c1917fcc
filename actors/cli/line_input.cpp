#include "actors/cli/line_input.hpp"

#include <cstdio>
#include <cstdlib>
#include <istream>
#include <unistd.h>

#include <editline/readline.h>

namespace darwin::cli {

line_input::line_input(std::istream& in, bool terminal, std::string prompt)
  : in_(in)
  , terminal_(terminal)
  , prompt_(std::move(prompt)) {
  if (!terminal_)
    return;
  using_history();
  stifle_history(1000);
  if (const char* home = std::getenv("HOME")) {
    history_ = std::string{home} + "/.darwin_history";
    read_history(history_.c_str()); // none yet: fine
  }
}

line_input::~line_input() {
  if (terminal_ && !history_.empty())
    write_history(history_.c_str());
}

bool line_input::next(std::string& line) {
  if (!terminal_)
    return static_cast<bool>(std::getline(in_, line));
  char* text = readline(prompt_.c_str());
  if (text == nullptr) {
    std::fputs("\n", stdout);
    return false;
  }
  line = text;
  std::free(text);
  if (line.find_first_not_of(" \t") != std::string::npos)
    add_history(line.c_str());
  return true;
}

bool stdin_is_terminal() {
  return ::isatty(0) == 1;
}

} // namespace darwin::cli
