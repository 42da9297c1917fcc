#include "actors/cli/line_input.hpp"

#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <istream>
#include <mutex>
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

struct line_reader::shared {
  std::mutex m;
  std::condition_variable cv;
  std::deque<std::string> lines;
  bool ended = false;
};

line_reader::line_reader(line_input& in,
                         std::function<bool(const std::string&)> last)
  : s_(std::make_shared<shared>()) {
  reader_ = std::thread{[s = s_, &in, last] {
    std::string line;
    bool more = true;
    while (more && in.next(line)) {
      more = !last(line);
      std::lock_guard<std::mutex> g{s->m};
      s->lines.push_back(line);
      s->cv.notify_all();
    }
    std::lock_guard<std::mutex> g{s->m};
    s->ended = true;
    s->cv.notify_all();
  }};
}

line_reader::~line_reader() {
  std::unique_lock<std::mutex> g{s_->m};
  const bool ended = s_->ended;
  g.unlock();
  if (ended)
    reader_.join();
  else
    reader_.detach(); // blocked in its read: the process ends it
}

bool line_reader::next(std::string& line) {
  std::unique_lock<std::mutex> g{s_->m};
  s_->cv.wait(g, [&] { return !s_->lines.empty() || s_->ended; });
  if (s_->lines.empty())
    return false;
  line = std::move(s_->lines.front());
  s_->lines.pop_front();
  return true;
}

std::optional<std::string>
line_reader::take_if(const std::function<bool(const std::string&)>& pred) {
  std::lock_guard<std::mutex> g{s_->m};
  for (auto i = s_->lines.begin(); i != s_->lines.end(); ++i)
    if (pred(*i)) {
      std::string line = std::move(*i);
      s_->lines.erase(i);
      return line;
    }
  return std::nullopt;
}

bool stdin_is_terminal() {
  return ::isatty(0) == 1;
}

} // namespace darwin::cli
