#pragma once
/// @file
/// A small TCP server of line-based protocols (Boost.Asio), one thread,
/// one session object per connection; and a blocking line client.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace darwin::io {

/// A handler's answer to one line: the reply line, and whether the server
/// then closes the connection (after the reply is written).
struct line_reply {
  std::string text;
  bool close = false;
  line_reply(std::string t, bool c = false) // NOLINT: a string is a reply
    : text(std::move(t))
    , close(c) {}
  line_reply(const char* t) // NOLINT
    : text(t) {}
};

/// Handles the lines of one connection: returns the reply.
using line_handler = std::function<line_reply(const std::string&)>;

/// Wrong credentials (AUTH, hello) one connection may present before it is
/// closed: guessing costs a connection every three tries.
inline constexpr int max_wrong_tokens = 3;

/// Makes the handler of a new connection (per-connection state lives in it).
using session_factory = std::function<line_handler()>;

/// Connections one listener serves at once (line_server, stream_server):
/// the one over it is told so and closed.
inline constexpr std::size_t max_connections = 32;

class line_server {
public:
  /// Binds `host:port` (port 0: any free port) and serves on a background
  /// thread. Throws std::runtime_error naming the address if it cannot bind.
  /// `refusal` starts the server's own refusals (a line too long, too many
  /// connections, a handler that threw): the protocol's word for an error
  /// ("fail" for the PMP RPC, "err invalid_argument" for the controller).
  line_server(const std::string& host, uint16_t port, session_factory f,
              std::string refusal = "fail");
  ~line_server();

  line_server(const line_server&) = delete;
  line_server& operator=(const line_server&) = delete;

  /// The bound port (useful with port 0).
  uint16_t port() const noexcept;

private:
  struct impl;
  std::unique_ptr<impl> impl_;
};

/// The address a listener binds for `host`: "localhost" is 127.0.0.1 (the
/// name passes is_loopback, and Asio's address parser takes no names).
std::string listen_address(const std::string& host);

/// True for 127.0.0.0/8, ::1 and "localhost"; false for any other address
/// (and for text that is no address).
bool is_loopback(const std::string& host);

/// Connects to host:port, sends each line of `in`, writes each reply line
/// to `out` (prefixed by "> " echo of the command when `echo`). Returns 0,
/// or 1 with a message on stderr if it cannot connect or the peer goes away.
/// `preamble`: lines sent first, neither echoed nor their replies printed
/// unless they fail (e.g. AUTH TOKEN).
int run_line_client(const std::string& host, uint16_t port, std::istream& in,
                    std::ostream& out, bool echo,
                    const std::vector<std::string>& preamble = {});

} // namespace darwin::io
