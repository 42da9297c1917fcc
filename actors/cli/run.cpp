/// @file
/// `darwin run`: boot a node from a deployment file, serve its console on
/// stdin (or a script) and, if configured, the PMP text RPC.

#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <memory>
#include <pthread.h>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include <caf/actor_system.hpp>
#include <caf/io/middleman.hpp>
#include <caf/openssl/publish.hpp>
#include <caf/scoped_actor.hpp>
#include <caf/send.hpp>

#include "actors/cli/cli.hpp"
#include "actors/cli/console.hpp"
#include "actors/cli/console_commands.hpp"
#include "actors/cli/line_input.hpp"
#include "actors/cli/remote_console.hpp"
#include "actors/node.hpp"
#include "actors/pmp.hpp"
#include "io/files/token.hpp"
#include "io/log/log.hpp"
#include "io/rpc/line_server.hpp"
#include "io/rpc/pmp_text.hpp"
#include "io/text/numbers.hpp"
#include "io/trace/trace_sink.hpp"

namespace darwin::cli {

namespace {

struct run_options {
  std::string deployment;
  std::string node;
  std::string trace;
  std::string script;
  bool wait = false;
  bool long_help = false;
};

// The PMP text RPC if configured: each connection is one session of the
// original PMP protocol; a REA becomes a pmp_request through the directory.
std::unique_ptr<io::line_server> start_pmp_rpc(caf::actor_system& sys,
                                               const node_handles& node,
                                               const node_context_ptr& ctx) {
  const auto& o = ctx->options<pmp_options>();
  if (o.rpc_port == 0)
    return nullptr;
  std::string token;
  if (!o.rpc_token_file.empty())
    token = io::read_token(o.rpc_token_file);
  if (!io::is_loopback(o.rpc_host)) {
    if (token.empty())
      throw std::runtime_error(
        "darwin.pmp.rpc-host " + o.rpc_host
        + " is not a loopback address: the PMP RPC listens there only with "
          "darwin.pmp.rpc-token-file set");
    log::warn("the PMP text RPC listens on " + o.rpc_host
              + ", not a loopback address: anyone who reaches it can "
                "simulate reaches; execution needs AUTH");
  }
  auto rpc = std::make_unique<io::line_server>(
    o.rpc_host, o.rpc_port, [&sys, node, ctx, token] {
      auto session = std::make_shared<io::pmp_text_session>(
        [&sys, node, ctx](const io::pmp_command& cmd) {
          return blocking_pmp(sys, node, ctx, cmd);
        },
        token);
      return [session](const std::string& line) {
        auto reply = session->handle(line);
        const bool last = session->wrong_tokens() >= io::max_wrong_tokens;
        if (last)
          reply += "; " + std::to_string(io::max_wrong_tokens)
                   + " wrong tokens: connection closed";
        return io::line_reply{std::move(reply), last};
      };
    });
  std::cout << "PMP text RPC on " << o.rpc_host << ":" << rpc->port()
            << " ('darwin rpc pmp --port " << rpc->port() << "')" << std::endl;
  return rpc;
}

// A node of a deployment listens for its peers on darwin.net.host:port:
// its directory is what they connect to.
void publish_node(caf::actor_system& sys, const node_handles& node,
                  const node_context_ptr& ctx) {
  if (ctx->net_port == 0)
    return;
  auto port = ctx->tls()
                ? caf::openssl::publish(node.directory, ctx->net_port,
                                        ctx->net_host.c_str(), true)
                : sys.middleman().publish(node.directory, ctx->net_port,
                                          ctx->net_host.c_str(), true);
  if (!port)
    throw std::runtime_error(
      "node '" + ctx->node + "' cannot listen on " + ctx->net_host + ":"
      + std::to_string(ctx->net_port) + ": " + caf::to_string(port.error()));
  log::info("node '" + ctx->node + "' listens for its peers on " + ctx->net_host
            + ":" + std::to_string(*port)
            + (ctx->tls() ? " (TLS, certificates in " + ctx->net_tls_dir + ")"
                          : " (plain TCP)"));
}

// Before the console's first line: wait (at most darwin.net.peer-wait) until
// every peer is up, so that a script's goal does not race the peers.
void wait_for_peers(caf::actor_system& sys, const node_handles& node,
                    const node_context_ptr& ctx) {
  if (ctx->peers.empty())
    return;
  caf::scoped_actor self{sys};
  const auto deadline = std::chrono::steady_clock::now() + ctx->net_peer_wait;
  std::vector<peer_status> peers;
  for (;;) {
    self->request(node.directory, ctx->request_timeout, peers_atom::value)
      .receive([&](std::vector<peer_status>& xs) { peers = std::move(xs); },
               [&](caf::error&) { peers.clear(); });
    std::string away;
    for (const auto& p : peers)
      if (p.state != "up")
        away += (away.empty() ? "" : ", ") + p.node + " (" + p.state
                + (p.reason.empty() ? "" : ": " + p.reason) + ")";
    if (away.empty() && !peers.empty()) {
      log::info("all " + std::to_string(peers.size()) + " peer(s) up");
      return;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      log::warn("peers not up after darwin.net.peer-wait: " + away
                + "; going on (their services answer 'unavailable' until "
                  "they join)");
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

int run_node(const run_options& o, const CLI::App& cmd,
             std::vector<std::string> caf_args) {
  if (!o.trace.empty())
    caf_args.push_back("--darwin.trace=" + o.trace);
  if (o.long_help)
    caf_args.push_back("--long-help");
  if (o.deployment.empty() && caf_args.empty())
    throw usage_error("give --deployment FILE (e.g. "
                      "config/deployments/single_node.ini)");
  for (const auto& a : caf_args)
    if (a.rfind("--darwin.", 0) != 0 && a.rfind("--caf.", 0) != 0
        && a != "--long-help")
      throw usage_error(unknown_option(cmd, a)
                        + "; node options are --darwin.NAME=VALUE ('darwin "
                          "run --long-help' lists them)");
  node_config cfg;
  auto msg = load_config(cfg, caf_args, o.deployment, o.node);
  if (msg == "help")
    return 0;
  if (msg.rfind(unknown_node_option, 0) == 0)
    throw usage_error(msg); // exit 2, as any misspelt option
  if (!msg.empty())
    throw std::runtime_error(msg);
  node_context_ptr ctx = make_context(cfg);
  std::ifstream script_file;
  if (!o.script.empty()) {
    script_file.open(o.script);
    if (!script_file)
      throw std::runtime_error("cannot open script '" + o.script + "'");
  }
  std::istream& in = o.script.empty() ? std::cin : script_file;
  // Block the stop signals before CAF starts its threads, so that --wait
  // can take them with sigwait.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  if (o.wait)
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::vector<std::size_t> failed; // the input's line numbers
  {
    caf::actor_system sys{cfg};
    node_handles node = start_node(sys, ctx, cfg.values.actors);
    log::info("darwin node '" + ctx->node + "' up with "
              + std::to_string(cfg.values.actors.size()) + " service(s)");
    try {
      publish_node(sys, node, ctx);
      wait_for_peers(sys, node, ctx);
      auto rpc = start_pmp_rpc(sys, node, ctx);
      auto remote = start_remote_console(sys, node, ctx);
      console_session con{sys, node, ctx, std::cout};
      con.run("status");
      line_input input{in, o.script.empty() && stdin_is_terminal(), "darwin> "};
      // At a terminal, lines are read while one runs: `stop` typed during a
      // goal is run at once; the others wait their turn. A script's and a
      // pipe's lines run one after the other.
      auto is = [](const char* word) {
        return [word](const std::string& line) {
          const auto l = split_line(line);
          return !l.words.empty() && find_command(l.words[0]) != nullptr
                 && find_command(l.words[0])->word == word;
        };
      };
      std::optional<line_reader> reader;
      if (input.terminal())
        reader.emplace(input, is("quit"));
      std::function<std::optional<std::string>()> urgent;
      if (reader)
        urgent = [&reader, stop = is("stop")] { return reader->take_if(stop); };
      std::size_t number = 0;
      for (std::string line; reader ? reader->next(line) : input.next(line);) {
        ++number;
        if (!input.terminal()) {
          const auto l = split_line(line);
          if (l.comment || l.words.empty())
            continue; // a script's blank lines and comments
          if (!o.script.empty())
            std::cout << "> " << io::visible(line) << "\n";
        }
        const auto r = con.run(line, urgent);
        if (!r.ok)
          failed.push_back(number);
        if (r.quit)
          break;
      }
      if (o.wait) {
        log::info("waiting for SIGINT or SIGTERM");
        int sig = 0;
        sigwait(&stop_signals, &sig);
        log::info("stopping on signal " + std::to_string(sig));
      }
    } catch (const std::exception&) {
      caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
      throw;
    }
    caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
  }
  if (ctx->sink) {
    ctx->sink->flush();
    std::string what = "trace: " + std::to_string(ctx->sink->recorded())
                       + " message(s) -> " + cfg.values.trace;
    if (ctx->sink->dropped() > 0)
      what += " (" + std::to_string(ctx->sink->dropped()) + " dropped)";
    log::info(what);
  }
  if (!failed.empty() && !(o.script.empty() && stdin_is_terminal())) {
    std::cerr << "darwin run: "
              << failed_lines_text(failed,
                                   o.script.empty() ? "stdin" : o.script)
              << "\n";
    return 1;
  }
  return 0;
}

} // namespace

void add_run(CLI::App& app, action& act) {
  auto o = std::make_shared<run_options>();
  auto* run = app.add_subcommand(
    "run", "Boot a node from a deployment file (CAF INI) and read console "
           "commands from stdin (or --script) until 'quit' or end of input.");
  run->add_option("-d,--deployment", o->deployment,
                  "the deployment file, e.g. "
                  "config/deployments/single_node.ini");
  run->add_option("-n,--node", o->node,
                  "the node to run, for a deployment file of several nodes "
                  "([node.NAME] sections; docs/distribution.md)");
  run->add_option("--trace", o->trace,
                  "record every message as JSON lines in FILE "
                  "(same as --darwin.trace=FILE)");
  run->add_option("--script", o->script,
                  "read console commands from FILE instead of stdin; exits 1 "
                  "when one failed (a line expected to fail starts with "
                  "'!')");
  run->add_flag("--wait", o->wait,
                "after the console's input ends, stay up until SIGINT or "
                "SIGTERM");
  run->add_flag("--long-help", o->long_help,
                "list every node option (--darwin.NAME=VALUE) with its "
                "default, then exit");
  run->footer("Node options: --darwin.NAME=VALUE overrides the deployment "
              "file (e.g. --darwin.world.seed=3); 'darwin run --long-help' "
              "lists them, docs/running.md explains them. Console "
              "commands: 'help' at the prompt, or docs/console.md.");
  run->allow_extras(); // --darwin.NAME=VALUE, checked by run_node
  run->callback([o, run, &act] {
    act = [o, run] { return run_node(*o, *run, run->remaining()); };
  });
}

} // namespace darwin::cli
