#pragma once
/// @file
/// darwin's diagnostic log: node and service events, restarts and
/// escalations, warnings, connections. spdlog behind a small facade, so that
/// only io/log/log.cpp sees spdlog's (and fmt's) headers. Results a user
/// asked for (console replies, a port to connect to, reports) stay plain
/// text on stdout; the log goes to stderr and, when set, to a file.
///
///   darwin run --log-level debug --log-file node.log ...

#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace darwin::log {

enum class level { trace, debug, info, warn, error, off };

/// "trace", "debug", "info", "warn", "error", "off"; throws
/// std::invalid_argument naming the valid ones for anything else.
level parse_level(const std::string& name);
const char* to_string(level l);

struct options {
  level threshold = level::info;
  std::string file; ///< appended to when not empty (its folder must exist)
};

/// Sends records at or above the threshold to stderr (coloured on a
/// terminal) and to the file. Throws std::runtime_error naming the file when
/// it cannot be opened. May be called again to change either.
void setup(const options& o);

bool enabled(level l);
void write(level l, std::string_view message);
inline void trace(std::string_view m) {
  write(level::trace, m);
}
inline void debug(std::string_view m) {
  write(level::debug, m);
}
inline void info(std::string_view m) {
  write(level::info, m);
}
inline void warn(std::string_view m) {
  write(level::warn, m);
}
inline void error(std::string_view m) {
  write(level::error, m);
}

/// Flushes every sink (done before exit, and by error records).
void flush();

/// A std::ostream whose every line becomes one record at `l`: for code
/// that reports through an ostream (io::controller_session).
class line_stream : public std::ostream {
public:
  explicit line_stream(level l);
  ~line_stream() override;

private:
  std::unique_ptr<std::streambuf> buf_;
};

} // namespace darwin::log
