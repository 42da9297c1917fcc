#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/memory.hpp"
#include "actors/services.hpp"
#include "io/memory/memory_store.hpp"
#include "neural/memory/schemas.hpp"

using namespace darwin;
using darwin::test::node_fixture;
namespace fs = std::filesystem;
namespace mm = neural::memory;

namespace {

struct temp_memory {
  std::string dir;
  temp_memory()
    : dir("/tmp/darwin_memory_actor_" + std::to_string(::getpid()) + "_"
          + std::to_string(counter()++)) {
    fs::remove_all(dir);
  }
  ~temp_memory() { fs::remove_all(dir); }
  static int& counter() {
    static int n = 0;
    return n;
  }
};

std::vector<uint16_t> u16(const std::vector<int>& v) {
  return {v.begin(), v.end()};
}

plan_request request(int verb, const std::string& noun,
                     std::vector<std::string> scene = {}) {
  plan_request r;
  r.goal_action = static_cast<uint8_t>(verb);
  r.goal_object = u16(mm::object_code(noun));
  for (auto& s : scene)
    r.scene.push_back(u16(mm::object_code(s)));
  return r;
}

std::vector<int> actions(const plan& p) {
  std::vector<int> a;
  for (auto& s : p.steps)
    a.push_back(s.action);
  return a;
}

// The experience of 7.4: search failed, sought help, searched, reached.
episode recovery() {
  using mm::row_kind;
  namespace act = mm::act;
  std::vector<mm::sheet_row> rows = {
    {row_kind::action, {act::search}},
    {row_kind::body_state, mm::body::search_fail},
    {row_kind::action, {act::seek_help}},
    {row_kind::body_state, {28, 29, 30}},
    {row_kind::action, {act::search}},
    {row_kind::body_state, mm::body::search_ok},
    {row_kind::action, {act::reach}},
    {row_kind::body_state, mm::body::reach_ok},
    {row_kind::action, {act::terminate}},
    {row_kind::reward, {4}},
    {row_kind::root_goal, {act::reach}},
    {row_kind::goal_object, mm::object_code("fuse")}};
  return {0, u16(mm::encode(rows)), "explored: seek help", {}};
}

} // namespace

SCENARIO("the memory actor plans, learns online, persists and survives a "
         "restart",
         "[actors][memory]") {
  temp_memory tmp;
  GIVEN("a node whose memory starts from the one-schema memory") {
    node_fixture f{
      builtin_services(), {"memory"}, 3, false, [&](node_context& c) {
        c.options<memory_options>().dir = tmp.dir;
        c.options<memory_options>().initial = "reach_only";
      }};
    auto mem = f.lookup<memory_actor>("memory");
    auto stats = f.ask<memory_stats>(mem, stats_atom::value);
    REQUIRE(stats);
    CHECK(stats->episodes == 1);
    CHECK(stats->version == 1);
    CHECK(stats->recall_kernels == mm::to_string(mm::recall_kernels_in_use()));
    WHEN("rea fbox is asked and its search fails with an empty scene") {
      auto first = f.ask<plan>(mem, request(mm::act::reach, "fbox"));
      REQUIRE(first);
      REQUIRE(first->found);
      CHECK(actions(*first)
            == std::vector<int>{mm::act::search, mm::act::reach,
                                mm::act::terminate});
      auto again = request(mm::act::reach, "fbox");
      again.body = u16(mm::body::search_fail);
      again.already_sent = first->sources;
      auto none = f.ask<plan>(mem, again);
      THEN("the one-schema memory has no relevant memory") {
        REQUIRE(none);
        CHECK_FALSE(none->found);
        CHECK_FALSE(none->why.empty());
      }
      AND_WHEN("the recovery is stored") {
        auto id = f.ask<uint32_t>(mem, store_atom::value, recovery());
        THEN("it is acknowledged once the new version is on disk") {
          REQUIRE(id);
          CHECK(*id == 1);
          io::memory_store disk(tmp.dir);
          CHECK(disk.current() == 2);
          CHECK(disk.load(2).episodes.size() == 2);
          CHECK(disk.info(2).note == "stored episode 1: explored: seek help");
        }
        AND_THEN("the same failure now recalls it, with no restart") {
          auto p = f.ask<plan>(mem, again);
          REQUIRE(p);
          REQUIRE(p->found);
          // It goes on after the failed search it remembers.
          CHECK(actions(*p)
                == std::vector<int>{mm::act::seek_help, mm::act::search,
                                    mm::act::reach, mm::act::terminate});
        }
        AND_THEN("a retried store with the same key stores nothing") {
          auto e = recovery();
          e.key = "test/goal 7";
          auto first = f.ask<uint32_t>(mem, store_atom::value, e);
          auto retried = f.ask<uint32_t>(mem, store_atom::value, e);
          REQUIRE(first);
          REQUIRE(retried);
          CHECK(*first == 2);
          CHECK(*retried == 2);
          io::memory_store disk(tmp.dir);
          CHECK(disk.load(disk.current()).episodes.size() == 3);
          CHECK(disk.load(disk.current()).episodes[2].key == "test/goal 7");
          AND_WHEN("the memory restarts") {
            auto ok = f.ask<bool>(f.node.root, restart_atom::value,
                                  std::string{"memory"});
            REQUIRE(ok);
            f.run();
            auto third = f.ask<uint32_t>(mem, store_atom::value, e);
            THEN("the key is still known") {
              REQUIRE(third);
              CHECK(*third == 2);
              io::memory_store after(tmp.dir);
              CHECK(after.load(after.current()).episodes.size() == 3);
            }
          }
        }
        AND_THEN("a restarted memory still knows it") {
          auto ok = f.ask<bool>(f.node.root, restart_atom::value,
                                std::string{"memory"});
          REQUIRE(ok);
          auto s = f.ask<memory_stats>(mem, stats_atom::value);
          REQUIRE(s);
          CHECK(s->episodes == 2);
          CHECK(s->version == 2);
          auto p = f.ask<plan>(mem, again);
          REQUIRE(p);
          CHECK(p->found);
        }
      }
    }
    WHEN("an episode that does not read as a sheet is stored") {
      episode bad{0, {43, 44, 45, 46}, "nonsense", {}};
      auto r = f.ask<uint32_t>(mem, store_atom::value, bad);
      THEN("it is refused by name and nothing changes") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::invalid_argument));
        CHECK_THAT(describe(r.error()), Catch::Contains("cannot store"));
        CHECK(f.ask<memory_stats>(mem, stats_atom::value)->episodes == 1);
      }
    }
    WHEN("the memory directory cannot be written") {
      fs::remove_all(tmp.dir);
      auto r = f.ask<uint32_t>(mem, store_atom::value, recovery());
      THEN("the store fails, says so, and the memory is unchanged") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::persist_failed));
        CHECK(f.ask<memory_stats>(mem, stats_atom::value)->episodes == 1);
      }
    }
    WHEN("a request names neurons off the hubs") {
      auto req = request(mm::act::reach, "fuse");
      req.goal_object = {77};
      auto r = f.ask<plan>(mem, req);
      THEN("it is refused") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::invalid_argument));
      }
    }
  }
}

TEST_CASE("a node refuses to start on a damaged memory", "[actors][memory]") {
  temp_memory tmp;
  {
    io::memory_store st(tmp.dir, true);
    st.save({{{mm::encode(mm::basic_reach()), "x", {}}}, {}}, "one");
  }
  std::ofstream(tmp.dir + "/v000001.json") << "{ broken";
  auto ctx = std::make_shared<node_context>();
  ctx->options<memory_options>().dir = tmp.dir;
  CHECK_THROWS_WITH(memory_descriptor().factory(ctx),
                    Catch::Contains("v000001.json")
                      && Catch::Contains("not valid JSON"));
}
