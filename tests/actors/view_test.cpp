// The live view in a node on CAF's real scheduler, through a Foxglove
// WebSocket client over loopback: a goal typed into the view's console
// runs to done while the cell streams (actors/view.cpp, docs/view.md).

#include <set>
#include <thread>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <netinet/in.h>
#include <sys/socket.h>

#include <caf/actor_system.hpp>

#include "actors/node.hpp"
#include "actors/services.hpp"
#include "actors/view.hpp"
#include "messages/registry.hpp"
#include "observer_helpers.hpp"
#include "ws_client.hpp"

using namespace darwin;
using darwin::test::fox_client;
using json = nlohmann::json;

namespace {

struct real_config : node_config {
  real_config() {
    set("scheduler.max-threads", 2);
    set("logger.verbosity", caf::atom("quiet"));
  }
};

// A loopback port nothing listens on (bound once and let go).
uint16_t free_port() {
  int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(s);
  return ntohs(a.sin_port);
}

// Connects once the view listens (the root spawns it after start_node).
std::unique_ptr<fox_client> connect(uint16_t port) {
  for (int i = 0; i < 500; ++i) {
    try {
      return std::make_unique<fox_client>(port);
    } catch (const std::exception&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  return nullptr;
}

} // namespace

TEST_CASE("the view streams the cell while a goal typed into its console "
          "runs to done",
          "[view][actors]") {
  test::observer::temp_dir mem;
  real_config cfg;
  caf::actor_system sys{cfg};
  auto ctx = std::make_shared<node_context>();
  ctx->node = "viewed";
  test::observer::cell("fuse_box", mem.path)(*ctx);
  const uint16_t port = free_port();
  ctx->options<view_options>().port = port;
  auto services = test::observer::observer_cell;
  services.push_back("hubs");
  services.push_back("view");
  auto node = start_node(sys, ctx, services);
  auto c = connect(port);
  REQUIRE(c);
  auto ad = c->until_op("advertise");
  auto topics = fox_client::topics(ad);
  for (const char* t : {"/scene", "/tf", "/darwin/goal", "/log",
                        "/darwin/services", "/darwin/console", "/darwin/trace"})
    CHECK(topics.count(t) == 1);
  uint32_t sub = 0;
  std::map<uint32_t, std::string> by_sub;
  for (const char* t : {"/scene", "/tf", "/darwin/goal", "/darwin/services"}) {
    c->subscribe(++sub, topics[t]);
    by_sub[sub] = t;
  }
  auto sv = c->until_op("advertiseServices");
  REQUIRE(sv["services"].size() == 1);
  const uint32_t console = sv["services"][0]["id"];

  // The console is up once the view found the node's supervisor: asked
  // again until it is (a bounded number of tries).
  bool asked = false, done = false;
  json reply;
  int scenes = 0, scenes_running = 0;
  std::set<std::string> entities;
  std::set<std::string> goal_states;
  std::vector<std::string> step_states;
  double travel = 0;
  json last_tool;
  json fuse_first, fuse_last; // where the scene showed fuse#1
  uint32_t call = 0;
  c->call(console, ++call, {{"line", "asm comf"}});
  for (int i = 0; i < 200000 && !done; ++i) {
    auto f = c->read();
    if (f.text) {
      auto j = f.json();
      if (j.value("op", "") == "serviceCallFailure") {
        REQUIRE(j["message"].get<std::string>().find("not up yet")
                != std::string::npos);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        c->call(console, ++call, {{"line", "asm comf"}});
      }
      continue;
    }
    if (f.opcode() == 3) {
      reply = f.json();
      asked = true;
      continue;
    }
    const auto topic = by_sub[f.u32(1)];
    const auto j = f.json();
    if (topic == "/scene") {
      ++scenes;
      for (const auto& e : j["entities"]) {
        entities.insert(e["id"].get<std::string>());
        if (e["id"] == "object/fuse#1") {
          (fuse_first.is_null() ? fuse_first : fuse_last) =
            e["cubes"][0]["pose"]["position"];
        }
      }
      if (goal_states.count("running"))
        ++scenes_running;
    } else if (topic == "/tf") {
      for (const auto& t : j["transforms"])
        if (t["child_frame_id"] == "tool") {
          if (!last_tool.is_null()) {
            const double dx = t["translation"]["x"].get<double>()
                              - last_tool["x"].get<double>(),
                         dy = t["translation"]["y"].get<double>()
                              - last_tool["y"].get<double>(),
                         dz = t["translation"]["z"].get<double>()
                              - last_tool["z"].get<double>();
            travel += std::sqrt(dx * dx + dy * dy + dz * dz);
          }
          last_tool = t["translation"];
        }
    } else if (topic == "/darwin/goal") {
      goal_states.insert(j["state"].get<std::string>());
      if (j["state"] == "done" || j["state"] == "failed") {
        step_states.clear();
        for (const auto& s : j["steps"])
          step_states.push_back(s["state"]);
      }
    }
    // Done once the reply and the goal's end came and a scene showed the
    // fuse moved (the cell after the goal).
    if (asked && goal_states.count("done") && !fuse_last.is_null()
        && fuse_last != fuse_first)
      done = true;
  }
  caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
  REQUIRE(done);
  CHECK(reply["ok"] == true);
  CHECK(reply["text"].get<std::string>().find("observer: asm comf done")
        != std::string::npos);
  CHECK(goal_states.count("running") == 1);
  CHECK(goal_states.count("done") == 1);
  CHECK(step_states == std::vector<std::string>{"ok", "ok", "ok"});
  // The cell streamed while the arm moved (how often depends on the
  // machine's speed: at least once), and the fuse is in the stand now.
  CHECK(scenes_running >= 1);
  CHECK(travel > 0);
  const double moved =
    std::hypot(fuse_last["x"].get<double>() - fuse_first["x"].get<double>(),
               fuse_last["y"].get<double>() - fuse_first["y"].get<double>());
  CHECK(moved > 0.05);
  for (const char* e :
       {"table", "robot", "camera", "object/fuse#1", "object/stan#1"})
    CHECK(entities.count(e) == 1);
  CHECK(std::any_of(entities.begin(), entities.end(), [](const auto& e) {
    return e.rfind("seen/", 0) == 0; // vision's estimates beside the truth
  }));
}

TEST_CASE("a view on a non-loopback address is refused, naming it and the "
          "way round",
          "[view][actors]") {
  auto ctx = std::make_shared<node_context>();
  ctx->options<view_options>().host = "0.0.0.0";
  try {
    view_descriptor().factory(ctx);
    FAIL("a view on 0.0.0.0 started");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CHECK(what.find("darwin.view.host 0.0.0.0 is not a loopback address")
          != std::string::npos);
    CHECK(what.find("ssh -L 8765:127.0.0.1:8765") != std::string::npos);
  }
  ctx->options<view_options>().host = "127.0.0.1";
  ctx->options<view_options>().assets = "/nonexistent";
  CHECK_THROWS_WITH(view_descriptor().factory(ctx),
                    Catch::Contains("darwin.view.assets /nonexistent holds no "
                                    "index.html"));
}
