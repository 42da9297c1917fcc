/// @file
/// `darwin view --replay FILE`: a recording of the live view
/// (darwin.view.record) played in the same page, with a timeline to scrub
/// (docs/view.md). No node runs: only the page's server and the replay.

#include "actors/view.hpp"

#include <csignal>
#include <iostream>
#include <memory>
#include <pthread.h>
#include <string>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "actors/view_internal.hpp"
#include "io/log/log.hpp"
#include "io/rpc/line_server.hpp"
#include "io/view/view_log.hpp"

namespace darwin::cli {

void add_view(CLI::App& app, action& act) {
  struct options {
    std::string replay, host = "127.0.0.1", assets;
    uint16_t port = 8765;
    bool any_port = false;
    double speed = 1;
  };
  auto o = std::make_shared<options>();
  auto* v = app.add_subcommand(
    "view", "Play a recording of the live view (darwin.view.record) in its "
            "page, with a timeline to scrub; Ctrl-C ends it.");
  v->add_option("--replay", o->replay, "the recording (JSON lines)")
    ->required();
  v->add_option("--host", o->host, "address of the page (loopback only)");
  v->add_option("--port", o->port, "port of the page and its WebSocket")
    ->check(CLI::Range(1, 65535));
  v->add_flag("--any-port", o->any_port,
              "a port the kernel chooses, said in the log");
  v->add_option("--speed", o->speed, "the replay's speed (1: as recorded)")
    ->check(CLI::Range(0.05, 50.0));
  v->add_option("--assets", o->assets, "the page's directory");
  v->callback([o, &act] {
    act = [o] {
      if (!io::is_loopback(o->host))
        throw std::runtime_error("--host " + o->host
                                 + " is not a loopback address: the view "
                                   "serves loopback only");
      auto entries = io::read_view_log(o->replay);
      // Ctrl-C and SIGTERM end it, taken below by sigwait.
      sigset_t stop;
      sigemptyset(&stop);
      sigaddset(&stop, SIGINT);
      sigaddset(&stop, SIGTERM);
      pthread_sigmask(SIG_BLOCK, &stop, nullptr);
      io::view_server_options so;
      so.host = o->host;
      so.port = o->any_port ? 0 : o->port;
      so.name = "darwin replay of " + o->replay;
      so.mounts = view_detail::page_mounts(o->assets);
      io::foxglove_server server(so);
      io::view_replay replay(server, std::move(entries), view_detail::schemas(),
                             o->speed);
      const std::string at = o->host + ":" + std::to_string(server.port());
      log::info(
        "live view replay on " + at + " (the page: http://" + at + "/): "
        + std::to_string((replay.end_ns() - replay.start_ns()) / 1000000)
        + " ms of " + o->replay);
      int sig = 0;
      sigwait(&stop, &sig);
      return 0;
    };
  });
}

} // namespace darwin::cli
