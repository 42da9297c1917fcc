#pragma once
/// @file
/// A blocking client of a line protocol (one request line, one reply line),
/// with a deadline on every exchange: the one TCP client under the
/// darwin-controller client (io/robot/controller_client.hpp) and `darwin rpc`
/// (run_line_client in io/rpc/line_server.hpp).

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace darwin::io {

/// The connection could not be made, went away, or a reply did not come in
/// time; what() says which ("refused the connection: ...", "went away:
/// ...", "did not answer within 500 ms"), without the address. The
/// connection is closed: the next exchange needs connect() again.
class line_error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class line_client {
public:
  /// `timeout` zero: no deadline (an interactive session).
  line_client(std::string host, uint16_t port,
              std::chrono::milliseconds timeout);
  ~line_client();
  line_client(const line_client&) = delete;
  line_client& operator=(const line_client&) = delete;

  void connect();
  bool connected() const;
  /// Sends `line` (a newline is added) and returns the reply without its
  /// newline.
  std::string exchange(const std::string& line);
  /// Sends `line` (a newline is added) without waiting for a reply.
  void send(const std::string& line);
  /// The next line the peer sent, without its newline.
  std::string read_line();
  void close();
  /// "host:port"
  const std::string& address() const { return address_; }

private:
  struct impl;
  std::unique_ptr<impl> p_;
  std::string address_;
};

} // namespace darwin::io
