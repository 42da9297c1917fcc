#pragma once
/// @file
/// The remote console (`darwin.console.port`): each TCP connection gets a
/// console actor of its own; its replies, the goal's story and the
/// observer's prompts stream back as they come. After each line's command
/// the server sends one marker line, "\x1e ok" or "\x1e fail"; `darwin
/// console --connect` waits for it before the next line (docs/protocols.md).

#include <memory>
#include <string>

#include <caf/fwd.hpp>

#include "actors/node.hpp"
#include "io/rpc/stream_server.hpp"

namespace darwin::cli {

/// First byte of the line that ends a command's reply.
constexpr char end_of_reply = '\x1e';

/// Listens on ctx->console_host:console_port (port 0 in the options means
/// off: returns null). Throws std::runtime_error for a non-loopback host
/// without a token file, or an address it cannot bind.
std::unique_ptr<io::stream_server>
start_remote_console(caf::actor_system& sys, const node_handles& node,
                     const node_context_ptr& ctx);

/// Serves the remote console on host:port (port 0: any free one) with
/// `token` (empty: none asked); what start_remote_console runs, and tests.
std::unique_ptr<io::stream_server>
serve_console(caf::actor_system& sys, const node_handles& node,
              const node_context_ptr& ctx, const std::string& host,
              uint16_t port, const std::string& token);

} // namespace darwin::cli
