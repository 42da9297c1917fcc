#include "actors/cli/remote_console.hpp"

#include <stdexcept>

#include <caf/actor_system.hpp>
#include <caf/send.hpp>

#include "actors/cli/console.hpp"
#include "actors/cli/console_options.hpp"
#include "io/files/token.hpp"
#include "io/log/log.hpp"
#include "io/rpc/line_server.hpp"
#include "messages/atoms.hpp"

namespace darwin::cli {

namespace {

// Wrong AUTH lines one connection may send before it is closed: the same
// io::max_wrong_tokens as the PMP RPC's and the controller's.
using io::max_wrong_tokens;

std::string marker(bool ok) {
  return std::string(1, end_of_reply) + (ok ? " ok\n" : " fail\n");
}

} // namespace

std::unique_ptr<io::stream_server>
serve_console(caf::actor_system& sys, const node_handles& node,
              const node_context_ptr& ctx, const std::string& host,
              uint16_t port, const std::string& token) {
  auto factory = [&sys, node, ctx,
                  token](std::shared_ptr<io::stream_writer> w) {
    console_output o;
    o.write = [w](const std::string& text) { w->write(text); };
    o.done = [w](line_result r) {
      w->write(marker(r.ok));
      if (r.quit)
        w->close(); // a remote quit ends the session, not the node
    };
    auto con = spawn_console(sys, node, ctx, std::move(o));
    auto authenticated = std::make_shared<bool>(token.empty());
    auto wrong = std::make_shared<int>(0);
    w->write("darwin console of node '" + ctx->node + "'"
             + (token.empty() ? "" : ": send AUTH TOKEN first")
             + "; 'help' lists the commands\n" + marker(true));
    io::stream_session s;
    s.on_line = [con, w, token, authenticated, wrong](const std::string& line) {
      if (!*authenticated) {
        const bool auth = line.rfind("AUTH ", 0) == 0;
        if (auth && io::same_token(line.substr(5), token)) {
          *authenticated = true;
          w->write("authenticated\n" + marker(true));
        } else if (auth && ++*wrong >= max_wrong_tokens) {
          // Guessing costs a connection every few tries, not a line.
          w->write("error: " + std::to_string(max_wrong_tokens)
                   + " wrong tokens: connection closed\n" + marker(false));
          w->close();
        } else {
          w->write("error: this console needs AUTH TOKEN first (the token "
                   "in the node's darwin.console.token-file)\n"
                   + marker(false));
        }
        return;
      }
      send_line(con, line);
    };
    s.on_error = [w](const std::string& why) {
      w->write("error: " + why + "\n" + marker(false));
    };
    s.on_close = [con] { caf::anon_send(con, stop_atom::value); };
    return s;
  };
  return std::make_unique<io::stream_server>(host, port, std::move(factory));
}

std::unique_ptr<io::stream_server>
start_remote_console(caf::actor_system& sys, const node_handles& node,
                     const node_context_ptr& ctx) {
  const auto& o = ctx->options<console_options>();
  if (o.port == 0 && !o.any_port)
    return nullptr;
  std::string token;
  if (!o.token_file.empty())
    token = io::read_token(o.token_file);
  if (!io::is_loopback(o.host) && token.empty())
    throw std::runtime_error(
      "darwin.console.host " + o.host
      + " is not a loopback address: the remote console listens there only "
        "with darwin.console.token-file set");
  auto server =
    serve_console(sys, node, ctx, o.host, o.any_port ? 0 : o.port, token);
  log::info("remote console on " + o.host + ":" + std::to_string(server->port())
            + " ('darwin console --connect " + o.host + ":"
            + std::to_string(server->port()) + "')");
  return server;
}

} // namespace darwin::cli
