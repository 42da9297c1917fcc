/// @file
/// `darwin controller-sim`: the darwin-controller line protocol over a
/// simulated cell, in its own process (robot_io's TCP backend talks to it
/// as to a real controller).

#include <csignal>
#include <iostream>
#include <memory>
#include <pthread.h>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "io/files/token.hpp"
#include "io/log/log.hpp"
#include "io/robot/controller_session.hpp"
#include "io/rpc/line_server.hpp"
#include "io/vision/render.hpp"

namespace darwin::cli {

void add_controller_sim(CLI::App& app, action& act) {
  struct flags {
    std::string scene = "fuse_box", camera = "carmine", host = "127.0.0.1";
    unsigned seed = 0;
    uint16_t port = 7300;
    std::string token_file = io::default_token_path();
    bool allow_scene_paths = false;
    double lease_timeout_s = 30;
  };
  auto o = std::make_shared<flags>();
  auto* c = app.add_subcommand(
    "controller-sim",
    "Serve the darwin-controller line protocol (robot, gripper, and the "
    "camera as a simulator extension) over a simulated cell until SIGINT or "
    "SIGTERM. Prints 'listening on HOST:PORT' once it accepts connections; "
    "the protocol is in docs/protocols.md.");
  c->add_option("--scene", o->scene, "a scene in config/scenes or a path")
    ->capture_default_str();
  c->add_option("--seed", o->seed, "perturb the scene as it says")
    ->capture_default_str();
  c->add_option("--camera", o->camera, "a camera in config/cameras")
    ->capture_default_str();
  c->add_option("--host", o->host, "the address to listen on")
    ->capture_default_str();
  c->add_option("--port", o->port, "the TCP port (0: any free one)")
    ->capture_default_str();
  c->add_option("--token-file", o->token_file,
                "motion needs the token in this file (mode 600; created with "
                "a random token when missing)")
    ->capture_default_str();
  c->add_flag("--allow-scene-paths", o->allow_scene_paths,
              "let 'load' read scene files by path, not only scene names "
              "from the configuration");
  c->add_option("--lease-timeout", o->lease_timeout_s,
                "seconds without a command after which the client holding "
                "motion control loses it")
    ->check(CLI::Range(0.1, 86400.0))
    ->capture_default_str();
  c->callback([o, &act] {
    act = [o] {
      auto cell = std::make_shared<io::sim_cell>(
        io::sim_cell{io::load_scene(o->scene, o->seed),
                     io::load_camera(io::camera_path(o->camera)),
                     {},
                     0});
      cell->policy.token = io::ensure_token(o->token_file);
      cell->policy.allow_scene_paths = o->allow_scene_paths;
      cell->policy.lease_timeout_s = o->lease_timeout_s;
      if (!io::is_loopback(o->host))
        log::warn("controller-sim listens on " + o->host
                  + ", not a loopback address: anyone who reaches it can "
                    "read the arm's state and the camera; motion needs the "
                    "token in "
                  + o->token_file);
      sigset_t set;
      sigemptyset(&set);
      sigaddset(&set, SIGINT);
      sigaddset(&set, SIGTERM);
      pthread_sigmask(SIG_BLOCK, &set, nullptr); // the server thread too
      io::line_server server{
        o->host, o->port,
        [cell] {
          // Each session reports dropped trajectories and lost leases, also
          // from its destructor: its log is declared first, so it outlives
          // the session (a lambda's captures die in no stated order).
          struct logged_session {
            std::unique_ptr<log::line_stream> out =
              std::make_unique<log::line_stream>(log::level::warn);
            std::unique_ptr<io::controller_session> s;
          };
          auto h = std::make_shared<logged_session>();
          h->s = std::make_unique<io::controller_session>(cell, h->out.get());
          return [h](const std::string& line) {
            auto reply = h->s->handle(line);
            const bool last = h->s->wrong_tokens() >= io::max_wrong_tokens;
            if (last)
              reply += "; " + std::to_string(io::max_wrong_tokens)
                       + " wrong tokens: connection closed";
            return io::line_reply{std::move(reply), last};
          };
        },
        "err invalid_argument"};
      std::cout << "listening on " << o->host << ":" << server.port()
                << " (robot " << cell->cell.robot().name << ", scene "
                << o->scene << ", seed " << o->seed << ")" << std::endl;
      int sig = 0;
      sigwait(&set, &sig);
      log::info("controller-sim stopped by signal " + std::to_string(sig));
      return 0;
    };
  });
}

} // namespace darwin::cli
