#pragma once
/// @file
/// The remote console's options (actors/cli/remote_console.cpp).

#include <cstdint>
#include <string>

#include "actors/options.hpp"

namespace darwin {

struct console_options {
  std::string host = "127.0.0.1";
  uint16_t port = 0; ///< 0: no remote console (unless any_port)
  /// Listen on a port the kernel chooses (the log says which).
  bool any_port = false;
  /// The token a remote console sends first (AUTH); needed for a host
  /// other than loopback.
  std::string token_file;

  template <class F>
  void each(F&& f) {
    f(host, {"console.host", "address of the remote console (a non-loopback "
                             "host is refused without console.token-file)"});
    f(port,
      option_meta{"console.port", "port of the remote console, 'darwin console "
                                  "--connect HOST:PORT' (0: off)"}
        .in(0, 65535));
    f(any_port, {"console.any-port",
                 "listen on a port the kernel chooses, said in the log "
                 "('remote console on HOST:PORT'): for tests and for "
                 "several nodes on one machine (console.port is then "
                 "ignored)"});
    f(token_file,
      {"console.token-file", "token file (mode 600) a remote console must "
                             "send with AUTH before its first command"});
  }
};

} // namespace darwin
