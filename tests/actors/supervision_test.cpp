#include <algorithm>

#include <catch2/catch.hpp>

#include "actors/supervisor.hpp"
#include "fixture.hpp"
#include "io/trace/trace_sink.hpp"

using namespace darwin;
using darwin::test::node_fixture;

namespace {

// A service for these tests: doubles positive numbers, throws on negative
// ones (a bug), and never answers zero (a hang).
using crashy_actor =
  caf::typed_actor<ping_iface, caf::replies_to<int32_t>::with<int32_t>>;

struct crashy_state {
  service_info info;
  caf::typed_response_promise<int32_t> hung;
};

using crashy_impl = traced_actor<crashy_state, crashy_actor::base>;

crashy_actor::behavior_type crashy(crashy_impl* self) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self](int32_t x) -> caf::result<int32_t> {
      if (x < 0)
        throw std::runtime_error("negative input");
      if (x == 0) {
        self->state.hung = self->make_response_promise<int32_t>();
        return self->state.hung;
      }
      return 2 * x;
    },
  };
}

service_table crashy_table() {
  return {
    {"crashy", make_service<crashy_actor, crashy_state>("crashy", crashy)}};
}

uint32_t generation_of(node_fixture& f, const crashy_actor& a) {
  auto info = f.ask<service_info>(a, ping_atom::value);
  REQUIRE(info);
  return info->generation;
}

child_report report_of(node_fixture& f, const std::string& name) {
  auto r = f.ask<node_report>(f.node.root, report_atom::value);
  REQUIRE(r);
  auto i = std::find_if(r->children.begin(), r->children.end(),
                        [&](const child_report& c) { return c.name == name; });
  REQUIRE(i != r->children.end());
  return *i;
}

} // namespace

SCENARIO("a supervised actor that throws is restarted under the same name",
         "[actors][supervisor]") {
  GIVEN("a node with a supervised service") {
    node_fixture f{crashy_table(), {"crashy"}, 3, true};
    auto a = f.lookup<crashy_actor>("crashy");
    REQUIRE(generation_of(f, a) == 0);
    WHEN("a request makes it throw") {
      auto r = f.ask<int32_t>(a, int32_t{-1});
      THEN("that request fails with a clear error") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::internal));
        CHECK_THAT(describe(r.error()),
                   Catch::Contains("crashy generation 0 failed"));
      }
      AND_THEN("the same name answers again, from a new generation") {
        auto again = f.lookup<crashy_actor>("crashy");
        CHECK(again == a);
        auto ok = f.ask<int32_t>(again, int32_t{21});
        REQUIRE(ok);
        CHECK(*ok == 42);
        CHECK(generation_of(f, again) == 1);
        auto rep = report_of(f, "crashy");
        CHECK(rep.alive);
        CHECK(rep.restarts == 1);
        CHECK_THAT(rep.last_failure, Catch::Contains("runtime_error"));
      }
      AND_THEN("the restart shows in the trace") {
        f.ctx->sink->flush();
        auto records = io::read_trace(f.trace_path);
        auto restart = std::find_if(
          records.begin(), records.end(), [](const trace_record& x) {
            return x.kind == "event" && x.type == "restart";
          });
        REQUIRE(restart != records.end());
        CHECK_THAT(restart->content, Catch::Contains("crashy generation 1"));
        CHECK(std::any_of(
          records.begin(), records.end(), [](const trace_record& x) {
            return x.receiver.rfind("crashy~0#", 0) == 0 && x.content == "-1";
          }));
      }
    }
  }
}

SCENARIO("requests queued behind a crash are re-sent, not lost",
         "[actors][supervisor]") {
  GIVEN("a supervised service") {
    node_fixture f{crashy_table(), {"crashy"}};
    auto a = f.lookup<crashy_actor>("crashy");
    WHEN("two good requests are queued behind one that crashes it") {
      auto bad = f.self->request(a, std::chrono::seconds(1), int32_t{-1});
      auto good1 = f.self->request(a, std::chrono::seconds(1), int32_t{1});
      auto good2 = f.self->request(a, std::chrono::seconds(1), int32_t{2});
      f.run();
      THEN("only the crashing request fails") {
        bool bad_failed = false;
        bad.receive([](int32_t) {}, [&](caf::error&) { bad_failed = true; });
        int32_t r1 = 0, r2 = 0;
        good1.receive([&](int32_t x) { r1 = x; }, [](caf::error&) {});
        good2.receive([&](int32_t x) { r2 = x; }, [](caf::error&) {});
        CHECK(bad_failed);
        CHECK(r1 == 2);
        CHECK(r2 == 4);
      }
    }
  }
}

SCENARIO("a crash loop escalates after the restart-intensity limit",
         "[actors][supervisor]") {
  GIVEN("a service allowed 3 restarts within 10 s") {
    node_fixture f{crashy_table(), {"crashy"}, 3};
    auto a = f.lookup<crashy_actor>("crashy");
    WHEN("it crashes 3 times") {
      for (int i = 0; i < 3; ++i)
        CHECK_FALSE(f.ask<int32_t>(a, int32_t{-1}));
      THEN("it is still restarted") {
        CHECK(generation_of(f, a) == 3);
        CHECK_FALSE(report_of(f, "crashy").escalated);
      }
      AND_WHEN("it crashes a 4th time within the window") {
        CHECK_FALSE(f.ask<int32_t>(a, int32_t{-1}));
        THEN("the supervisor escalates and reports it") {
          auto rep = report_of(f, "crashy");
          CHECK(rep.escalated);
          CHECK_FALSE(rep.alive);
          CHECK(rep.restarts == 3);
        }
        AND_THEN("requests fail at once with a clear error") {
          auto r = f.ask<int32_t>(a, int32_t{5});
          REQUIRE_FALSE(r);
          CHECK(is(r.error(), errc::escalated));
          CHECK_THAT(describe(r.error()),
                     Catch::Contains("crashy is out of service after 3 "
                                     "restarts"));
        }
      }
    }
    WHEN("its crashes are further apart than the window") {
      for (int i = 0; i < 6; ++i) {
        CHECK_FALSE(f.ask<int32_t>(a, int32_t{-1}));
        f.sched.advance_time(std::chrono::seconds(11));
      }
      THEN("it never escalates") {
        CHECK_FALSE(report_of(f, "crashy").escalated);
        CHECK(generation_of(f, a) == 6);
      }
    }
  }
}

SCENARIO("a request to a dead or hung actor fails within its timeout",
         "[actors][supervisor]") {
  GIVEN("a node with a supervised service") {
    node_fixture f{crashy_table(), {"crashy"}};
    auto a = f.lookup<crashy_actor>("crashy");
    WHEN("the service never answers") {
      auto r = f.ask<int32_t>(a, int32_t{0});
      THEN("the request times out with an error instead of hanging") {
        REQUIRE_FALSE(r);
        CHECK(r.error() == caf::sec::request_timeout);
      }
    }
    WHEN("the actor it asks is dead") {
      // (A function-based actor without arguments trips UBSan inside
      // CAF 0.17.6's init_fun_factory: it dereferences an empty tuple.)
      auto plain = f.sys.spawn(
        [](caf::event_based_actor*, int32_t offset) -> caf::behavior {
          return {[offset](int32_t x) { return x + offset; }};
        },
        int32_t{0});
      caf::anon_send_exit(plain, caf::exit_reason::kill);
      f.run();
      auto r = f.ask<int32_t>(plain, int32_t{1});
      THEN("the request fails at once") {
        REQUIRE_FALSE(r);
        CHECK(r.error() == caf::sec::request_receiver_down);
      }
    }
  }
}

TEST_CASE("the directory names what it does not know", "[actors]") {
  node_fixture f{crashy_table(), {"crashy"}};
  auto r =
    f.ask<caf::actor>(f.node.directory, lookup_atom::value, std::string{"pmp"});
  REQUIRE_FALSE(r);
  CHECK(is(r.error(), errc::not_found));
  CHECK_THAT(describe(r.error()),
             Catch::Contains("no actor named 'pmp' on node test")
               && Catch::Contains("crashy"));
  auto names =
    f.ask<std::vector<std::string>>(f.node.directory, lookup_atom::value);
  REQUIRE(names);
  CHECK(*names
        == std::vector<std::string>{"crashy", "directory", "supervisor"});
}

TEST_CASE("every name the directory knows answers ping", "[actors]") {
  node_fixture f{crashy_table(), {"crashy"}};
  auto names =
    f.ask<std::vector<std::string>>(f.node.directory, lookup_atom::value);
  REQUIRE(names);
  for (const auto& n : *names) {
    auto a = f.ask<caf::actor>(f.node.directory, lookup_atom::value, n);
    REQUIRE(a);
    auto info = f.ask<service_info>(
      caf::actor_cast<caf::typed_actor<ping_iface>>(*a), ping_atom::value);
    INFO(n);
    REQUIRE(info);
    CHECK(info->name == n);
    CHECK(info->node == "test");
  }
}
