#pragma once
/// @file
/// A darwin node on CAF's deterministic test scheduler: nothing runs until
/// the test says so, and timeouts fire only when triggered.

#include <cstdio>
#include <functional>
#include <string>
#include <unistd.h>

#include <caf/actor_system.hpp>
#include <caf/event_based_actor.hpp>
#include <caf/scheduler/test_coordinator.hpp>
#include <caf/scoped_actor.hpp>

#include "actors/memory.hpp"
#include "actors/node.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

// Catch2 says a goal's progress kind by name.
namespace Catch {
template <>
struct StringMaker<darwin::progress_kind> {
  static std::string convert(darwin::progress_kind k) {
    return darwin::to_string(k);
  }
};
} // namespace Catch

namespace darwin::test {

struct test_config : node_config {
  test_config() {
    set("scheduler.policy", caf::atom("testing"));
    set("logger.verbosity", caf::atom("quiet"));
  }
};

/// A node with the given services on the test scheduler.
class node_fixture {
public:
  explicit node_fixture(const service_table& table,
                        std::vector<std::string> services,
                        uint32_t max_restarts = 3, bool trace = false,
                        std::function<void(node_context&)> tweak = {})
    : sys(cfg)
    , sched(dynamic_cast<caf::scheduler::test_coordinator&>(sys.scheduler()))
    , self(sys, true) {
    auto c = std::make_shared<node_context>();
    c->node = "test";
    c->max_restarts = max_restarts;
    c->request_timeout = std::chrono::seconds(2);
    c->restart_window = std::chrono::seconds(10);
    // The hubs keep their maps beside the memory: not in the working
    // directory of the tests.
    c->options<memory_options>().dir =
      "/tmp/darwin_fixture_memory_" + std::to_string(::getpid());
    if (trace) {
      trace_path = "/tmp/darwin_trace_" + std::to_string(::getpid()) + "_"
                   + std::to_string(counter()++) + ".jsonl";
      c->sink = std::make_shared<io::trace_sink>(trace_path, "test");
    }
    if (tweak)
      tweak(*c);
    node = start_node(sys, c, services, table);
    ctx = node.context; // with its directory
    run();
  }

  ~node_fixture() {
    caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
    run();
    if (!trace_path.empty())
      std::remove(trace_path.c_str());
  }

  /// Runs every pending job; fires timeouts only if `fire_timeouts`.
  void run(bool fire_timeouts = false) {
    sched.run();
    if (fire_timeouts) {
      sched.trigger_timeouts();
      sched.run();
    }
  }

  /// Sends a request from the test, runs the node until it is answered (or
  /// its timeouts fired) and returns the answer or the error.
  template <class T, class Handle, class... Ts>
  caf::expected<T> ask(const Handle& dest, Ts&&... xs) {
    auto handle =
      self->request(dest, std::chrono::seconds(1), std::forward<Ts>(xs)...);
    run();
    if (self->mailbox().empty())
      run(true);
    caf::expected<T> result = caf::sec::request_timeout;
    handle.receive([&](T& x) { result = std::move(x); },
                   [&](caf::error& e) { result = std::move(e); });
    return result;
  }

  /// The actor serving `name`, looked up in the directory.
  template <class Handle>
  Handle lookup(const std::string& name) {
    auto a = ask<caf::actor>(node.directory, lookup_atom::value, name);
    INFO("lookup of " << name << ": " << (a ? "ok" : describe(a.error())));
    REQUIRE(a);
    return caf::actor_cast<Handle>(*a);
  }

  test_config cfg;
  caf::actor_system sys;
  caf::scheduler::test_coordinator& sched;
  caf::scoped_actor self;
  node_context_ptr ctx;
  node_handles node;
  std::string trace_path;

private:
  static int& counter() {
    static int n = 0;
    return n;
  }
};

} // namespace darwin::test
