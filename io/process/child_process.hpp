#pragma once
/// @file
/// Child processes for `darwin launch` (POSIX fork/exec, no CAF): a child
/// either shares this terminal (stdin, stdout, stderr) or has its stdin on
/// /dev/null, its stdout and stderr in a pipe read here line by line, and a
/// process group of its own (Ctrl-C at the terminal reaches this process
/// only, which then stops its children in order).

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include <sys/types.h>

namespace darwin::io {

class child_process {
public:
  child_process() = default;
  child_process(const child_process&) = delete;
  child_process& operator=(const child_process&) = delete;
  child_process(child_process&& other) noexcept;
  child_process& operator=(child_process&& other) noexcept;
  /// Closes the pipe; a child still running is left running.
  ~child_process();

  /// Starts args[0] (a path) with args. `terminal`: the child shares this
  /// process's stdin, stdout and stderr; else its output is read here.
  /// Throws std::runtime_error naming the failing call; a program that
  /// cannot be executed exits 127 after saying why on its output.
  void start(const std::vector<std::string>& args, bool terminal);

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }
  /// The read end of the child's output (-1: none, or at its end).
  int output() const { return out_; }

  /// Reads what the child wrote without blocking: each complete line to
  /// `line` (without its newline). At the end of the output the last
  /// partial line is handed too and output() becomes -1.
  void drain(const std::function<void(const std::string&)>& line);

  /// Without blocking: true when the child has ended (its wait status in
  /// `status`; running() is false from then on).
  bool reap(int& status);

  /// Blocks until the child has ended (its wait status in `status`).
  void wait(int& status);

  /// Sends `sig` to the child (when it runs).
  void signal(int sig) const;

private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::string partial_;
};

/// "exited with 3", "killed by signal 9 (Killed)".
std::string exit_text(int status);

/// SIGTERM to every running child, then waits (their output drained into
/// `line`, child by child) until all have ended; a child still running
/// after `grace` gets SIGKILL and its name through `killed`.
void stop_children(
  std::vector<child_process*> children, std::chrono::milliseconds grace,
  const std::function<void(std::size_t child, const std::string&)>& line,
  const std::function<void(std::size_t child)>& killed);

/// The path of this process's executable (/proc/self/exe).
std::string self_executable();

} // namespace darwin::io
