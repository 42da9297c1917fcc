/// @file
/// `darwin rpc pmp`: a text RPC client for the PMP (like the original's
/// `yarp rpc /PMP/PMPreply:io`): each stdin line out, each reply printed.

#include <iostream>
#include <memory>
#include <string>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "io/files/token.hpp"
#include "io/rpc/line_server.hpp"

namespace darwin::cli {

void add_rpc(CLI::App& app, action& act) {
  struct options {
    std::string host = "127.0.0.1";
    uint16_t port = 10500;
    std::string token_file;
  };
  auto o = std::make_shared<options>();
  auto* rpc = app.add_subcommand("rpc", "Text RPC clients of a running node.");
  rpc->require_subcommand(1);
  auto* pmp = rpc->add_subcommand(
    "pmp", "Send each stdin line to the node's PMP text RPC (darwin.pmp."
           "rpc-port) and print each reply; the protocol is in "
           "docs/protocols.md.");
  pmp->add_option("--host", o->host, "the node's host")->capture_default_str();
  pmp->add_option("--port", o->port, "the node's PMP RPC port")
    ->check(CLI::Range(1, 65535))
    ->capture_default_str();
  pmp->add_option("--token-file", o->token_file,
                  "send AUTH with the token in FILE first (execution on the "
                  "robot, MSIM 1, needs it)");
  pmp->callback([o, &act] {
    act = [o] {
      std::vector<std::string> preamble;
      if (!o->token_file.empty())
        preamble.push_back("AUTH " + io::read_token(o->token_file));
      return io::run_line_client(o->host, o->port, std::cin, std::cout,
                                 !::isatty(0), preamble);
    };
  });
}

} // namespace darwin::cli
