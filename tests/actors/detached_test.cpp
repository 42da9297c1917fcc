// Blocking work off the shared scheduler threads (darwin.detached): with two
// services blocked for seconds on a node of two scheduler threads, the
// directory still answers a ping at once when they are detached, and only
// after one of them ends when they are not. Real threads (not the test
// scheduler); the checks are on order, not on time.

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include <caf/actor_system.hpp>
#include <caf/scoped_actor.hpp>

#include "actors/supervisor.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

using namespace darwin;

namespace {

std::atomic<int> started{0};
std::atomic<int> finished{0};

struct sleepy_state {
  service_info info;
};

using sleepy_impl = traced_actor<sleepy_state, opc_actor::base>;

// A service whose request blocks its thread for 3 s, as a long solve or a
// slow controller would.
opc_actor::behavior_type sleepy(sleepy_impl* self) {
  return {
    [self](ping_atom) { return self->state.info; },
    [](scene_atom) {
      ++started;
      std::this_thread::sleep_for(std::chrono::seconds(3));
      ++finished;
      return scene{};
    },
    [](known_atom) { return scene{}; },
  };
}

struct two_threads : node_config {
  two_threads() { set("scheduler.max-threads", 2); }
};

// The number of blocked requests that had ended when the ping came back.
int ended_before_ping(bool detached) {
  started = 0;
  finished = 0;
  two_threads cfg;
  caf::actor_system sys{cfg};
  auto ctx = std::make_shared<node_context>();
  ctx->node = "busy";
  ctx->request_timeout = std::chrono::seconds(30);
  if (detached)
    ctx->detached = {"sleepy1", "sleepy2"};
  service_table table{
    {"sleepy1", make_service<opc_actor, sleepy_state>("sleepy1", sleepy)},
    {"sleepy2", make_service<opc_actor, sleepy_state>("sleepy2", sleepy)}};
  auto node = start_node(sys, ctx, {"sleepy1", "sleepy2"}, table);
  caf::scoped_actor self{sys};
  auto lookup = [&](const std::string& name) {
    // The root registers its services once it runs: ask until it has.
    caf::actor a;
    for (int k = 0; k < 1000 && !a; ++k) {
      self
        ->request(node.directory, std::chrono::seconds(30), lookup_atom::value,
                  name)
        .receive([&](caf::actor& x) { a = x; }, [](caf::error&) {});
      if (!a)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!a)
      caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
    REQUIRE(a);
    return caf::actor_cast<opc_actor>(a);
  };
  auto s1 = lookup("sleepy1");
  auto s2 = lookup("sleepy2");
  self->send(s1, scene_atom::value);
  self->send(s2, scene_atom::value);
  for (int k = 0; k < 2000 && started < 2; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  REQUIRE(started == 2);
  int ended = -1;
  const auto t0 = std::chrono::steady_clock::now();
  self->request(node.directory, std::chrono::seconds(30), ping_atom::value)
    .receive([&](service_info&) { ended = finished; }, [](caf::error&) {});
  const auto ms = std::chrono::duration<double, std::milli>(
                    std::chrono::steady_clock::now() - t0)
                    .count();
  WARN((detached ? "detached" : "cooperative")
       << ": the directory's ping took " << ms << " ms with two services "
       << "blocked");
  for (int k = 0; k < 2000 && finished < 2; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
  return ended;
}

} // namespace

TEST_CASE("with two services blocked for seconds, a node answers a ping at "
          "once when they are detached, and only after one ends when not",
          "[detached]") {
  CHECK(ended_before_ping(true) == 0);
  CHECK(ended_before_ping(false) >= 1);
}
