// The node's console fuzzed on a real node (threads, not the test
// scheduler: lines come from a thread outside CAF as in `darwin run`):
// hostile lines, known words with wrong, huge, negative, NaN arguments.
// Nothing crashes or hangs, and no reply is a dropped request's timeout.
#include <iostream>
#include <sstream>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <caf/actor_system.hpp>
#include <caf/send.hpp>

#include "actors/cli/console.hpp"
#include "actors/memory.hpp"
#include "actors/node.hpp"
#include "actors/pmp.hpp"
#include "actors/world.hpp"
#include "fuzz_lines.hpp"

using namespace darwin;

TEST_CASE("fuzz: the console answers every line and never times out",
          "[actors][console][fuzz]") {
  node_config cfg;
  cfg.set("scheduler.max-threads", 2);
  cfg.set("logger.verbosity", caf::atom("quiet"));
  auto ctx = std::make_shared<node_context>();
  ctx->node = "fuzz";
  ctx->request_timeout = std::chrono::seconds(20);
  ctx->options<memory_options>().dir =
    "/tmp/darwin_console_fuzz_" + std::to_string(::getpid());
  ctx->options<memory_options>().initial = "fuse_box";
  ctx->options<pmp_options>().robot = "tx90l";
  ctx->options<world_options>().seed = 3;
  std::ostringstream out;
  int lines_done = 0;
  {
    caf::actor_system sys{cfg};
    auto node = start_node(sys, ctx,
                           {"hubs", "memory", "pmp", "world", "vision", "opc",
                            "robot_io", "grasp", "align"});
    {
      cli::console_session con{sys, node, ctx, out};
      // No 'scene' (a frame through vision is slow under the sanitizers:
      // the acting tests cover it) and no 'quit'.
      fuzz::lines gen{5, {"status",        "names",          "ping",
                          "encode",        "restart",        "reach",
                          "plan",          "memory",         "grasp",
                          "insert",        "release",        "arm",
                          "help",          "ping directory", "plan asm comf in",
                          "insert fuse#1", "grasp fuse#",    "restart hubs",
                          "encode asm",    "reach 650 50"}};
      for (int i = 0; i < 1200; ++i) {
        auto line = gen.next();
        con.run(line);
        ++lines_done;
      }
    }
    caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
  }
  const auto text = out.str();
  CHECK(lines_done == 1200);
  CHECK(text.find("request_timeout") == std::string::npos);
  CHECK(text.find("unexpected_message") == std::string::npos);
  std::size_t errors = 0;
  for (std::size_t at = 0; (at = text.find("error: ", at)) != std::string::npos;
       ++at)
    ++errors;
  CHECK(errors > 500);
  // Every line of output is short: long input is quoted in part.
  std::istringstream in{text};
  for (std::string l; std::getline(in, l);)
    CHECK(l.size() < 1000);
}
