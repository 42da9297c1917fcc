// A node process whose memory service stores episodes one after another,
// printing "acked K" as each store is acknowledged (the memory acknowledges
// only once the new version is on disk). memory_kill_test.sh kills it with
// SIGKILL in the middle and checks what is on disk.
//   memory_writer DIR COUNT
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include <caf/actor_system.hpp>
#include <caf/scoped_actor.hpp>
#include <caf/send.hpp>

#include "actors/memory.hpp"
#include "actors/node.hpp"
#include "messages/registry.hpp"
#include "neural/memory/sheet.hpp"
#include "neural/memory/synthetic.hpp"

using namespace darwin;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: memory_writer DIR COUNT\n";
    return 2;
  }
  const int count = std::atoi(argv[2]);
  node_config cfg;
  cfg.set("logger.verbosity", caf::atom("quiet"));
  auto ctx = std::make_shared<node_context>();
  ctx->node = "writer";
  ctx->options<memory_options>().dir = argv[1];
  ctx->options<memory_options>().initial = "fuse_box";
  ctx->request_timeout = std::chrono::seconds(60);
  caf::actor_system sys{cfg};
  auto node = start_node(sys, ctx, {"memory"});
  caf::scoped_actor self{sys};
  // The services register as they start: ask until memory is there.
  caf::actor mem;
  std::string why;
  for (int k = 0; k < 1000 && !mem; ++k) {
    self
      ->request(node.directory, ctx->request_timeout, lookup_atom::value,
                std::string{"memory"})
      .receive([&](caf::actor& a) { mem = a; },
               [&](caf::error& e) { why = describe(e); });
    if (!mem)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!mem) {
    std::cerr << why << "\n";
    return 1;
  }
  neural::memory::synthetic_world w{17};
  int acked = 0;
  for (const auto& rows : w.episodes(count)) {
    episode e;
    for (int u : neural::memory::encode(rows))
      e.active.push_back(static_cast<uint16_t>(u));
    e.note = "writer " + std::to_string(acked + 1);
    bool ok = false;
    self
      ->request(caf::actor_cast<memory_actor>(mem), ctx->request_timeout,
                store_atom::value, e)
      .receive([&](uint32_t) { ok = true; },
               [&](caf::error& err) { std::cerr << describe(err) << "\n"; });
    if (!ok)
      return 1;
    std::cout << "acked " << ++acked << std::endl;
  }
  caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
  return 0;
}
