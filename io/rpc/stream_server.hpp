#pragma once
/// @file
/// A TCP server of streaming line sessions (Boost.Asio, one thread): lines
/// in, text out at any time from any thread. The remote console
/// (`darwin.console.port`) runs on it: a goal's story and the observer's
/// prompts reach the client while its command runs.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace darwin::io {

/// What one connection may hold back in the server: replies to a client
/// that sends and does not read. Above pause_reading_at waiting bytes its
/// lines are read no more until they fall to resume_reading_at; above
/// drop_at (text written while no line came: a goal's story) the
/// connection is closed.
struct stream_limits {
  static constexpr std::size_t pause_reading_at = 1 << 20;
  static constexpr std::size_t resume_reading_at = 256 << 10;
  static constexpr std::size_t drop_at = 16 << 20;
};

/// Writes to one connection, from any thread. Text is sent in the order
/// written; after the peer left or the server stopped, writes are dropped.
class stream_writer {
public:
  virtual ~stream_writer() = default;
  virtual void write(std::string text) = 0;
  /// Closes the connection once what was written is sent.
  virtual void close() = 0;
};

/// What one connection does with its lines (called on the server's thread).
struct stream_session {
  std::function<void(const std::string& line)> on_line;
  /// A line over the server's limit (64 KiB): dropped, `why` says so.
  std::function<void(const std::string& why)> on_error;
  /// The peer went away or the server stops.
  std::function<void()> on_close;
};

/// Makes the session of a new connection, given its writer.
using stream_factory =
  std::function<stream_session(std::shared_ptr<stream_writer>)>;

class stream_server {
public:
  /// Binds `host:port` (port 0: any free port) and serves on a background
  /// thread. Throws std::runtime_error naming the address if it cannot bind.
  stream_server(const std::string& host, uint16_t port, stream_factory f);
  /// Stops serving: every session's on_close runs, later writes are dropped.
  ~stream_server();

  stream_server(const stream_server&) = delete;
  stream_server& operator=(const stream_server&) = delete;

  uint16_t port() const noexcept;

private:
  struct impl;
  std::unique_ptr<impl> impl_;
};

} // namespace darwin::io
