// Fuzzing kept in the suite: seeded hostile lines through the PMP text RPC
// (in a session and over TCP with concurrent and dropped clients) and the
// robot controller protocol. Every reply must be one line that starts as
// the protocol says and, for a bad line, says what was wrong; nothing may
// crash or hang, and the simulated arm stays within its limits.
#include <atomic>
#include <thread>

#include <catch2/catch.hpp>

#include "fuzz_lines.hpp"
#include "io/robot/controller_client.hpp"
#include "io/robot/controller_session.hpp"
#include "io/rpc/line_server.hpp"
#include "io/rpc/pmp_text.hpp"
#include "loopback_client.hpp"

using namespace darwin;

namespace {

const std::vector<std::string> pmp_words = {
  "CACT", "BCHA", "MSIM", "TRAJ",   "WRIO",  "MICG",       "OBST",   "REA",
  "AUTH", "rea",  "micg", "MICG (", "OBST(", "AUTH t0ken", "REA REA"};

io::pmp_answer stand_in(const io::pmp_command& c) {
  if (std::abs(c.target_mm[0]) > 1500)
    throw std::runtime_error("darwin::unreachable_target: too far");
  io::pmp_answer a;
  a.success = true;
  std::copy(c.target_mm, c.target_mm + 3, a.position_mm);
  a.joints_deg = {1, 2, 3};
  return a;
}

bool pmp_reply_ok(const std::string& r) {
  return !r.empty() && r.find('\n') == std::string::npos && r.size() < 600
         && (r == "ok" || r.rfind("221 ", 0) == 0
             || (r.rfind("fail ", 0) == 0 && r.size() > 8));
}

} // namespace

TEST_CASE("fuzz: the PMP text RPC answers every line with ok, 221 or fail",
          "[io][rpc][fuzz]") {
  io::pmp_text_session s{stand_in, "t0ken"};
  fuzz::lines gen{11, pmp_words};
  int fails = 0, oks = 0;
  for (int i = 0; i < 4000; ++i) {
    auto line = gen.next();
    std::string r;
    REQUIRE_NOTHROW(r = s.handle(line));
    INFO(line.substr(0, 200));
    REQUIRE(pmp_reply_ok(r));
    (r.rfind("fail", 0) == 0 ? fails : oks) += 1;
    // The command stays well-formed whatever came.
    for (double v : s.command().target_mm)
      REQUIRE(std::isfinite(v));
  }
  CHECK(fails > 1000);
  CHECK(oks > 50);
}

TEST_CASE("fuzz: the line server with concurrent clients, dropped "
          "connections and long lines",
          "[io][rpc][fuzz]") {
  io::line_server server{
    "127.0.0.1", 0, [] {
      auto s = std::make_shared<io::pmp_text_session>(stand_in, "t0ken");
      return [s](const std::string& l) { return s->handle(l); };
    }};
  std::atomic<int> bad{0}, replies{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 4; ++c)
    clients.emplace_back([&, c] {
      fuzz::lines gen{100 + static_cast<uint64_t>(c), pmp_words};
      for (int round = 0; round < 6; ++round) {
        test::raw_client client{server.port()};
        if (client.fd < 0) {
          ++bad;
          return;
        }
        const bool drop = round % 3 == 2; // leave without reading replies
        for (int i = 0; i < 60; ++i) {
          if (!client.send(gen.next() + "\n")) {
            ++bad;
            break;
          }
          if (drop)
            continue;
          auto r = client.line();
          if (!pmp_reply_ok(r))
            ++bad;
          ++replies;
        }
      }
    });
  for (auto& t : clients)
    t.join();
  CHECK(bad == 0);
  CHECK(replies == 4 * 4 * 60);
  // Still serving.
  test::raw_client last{server.port()};
  REQUIRE(last.fd >= 0);
  REQUIRE(last.send("MICG (1 2 3)\nREA\n"));
  CHECK(last.line() == "ok");
  CHECK(last.line().rfind("221 1 1.000 2.000 3.000", 0) == 0);
}

TEST_CASE("fuzz: the controller protocol answers ok or err and keeps the arm "
          "within its limits",
          "[io][controller][fuzz]") {
  auto cell = std::make_shared<io::sim_cell>(
    io::sim_cell{io::load_scene("fuse_box", 0),
                 io::load_camera(io::camera_path("carmine")),
                 {},
                 0,
                 {"t0ken", false, 30}});
  const auto& chain = cell->cell.robot().chain;
  fuzz::lines gen{7,
                  {"hello", "hello t0ken", "state", "traj", "pts", "end",
                   "move", "stop", "grip close", "grip open", "grip stop",
                   "grip", "load fuse_box", "load", "load /etc/passwd",
                   "launch", "traj 3", "pts 0"}};
  auto first = std::make_unique<io::controller_session>(cell);
  io::controller_session second{cell};
  int errs = 0, oks = 0;
  for (int i = 0; i < 3000; ++i) {
    // Now and then the first client goes away and comes back.
    if (i % 500 == 499)
      first = std::make_unique<io::controller_session>(cell);
    auto& s = i % 3 == 0 ? second : *first;
    auto line = gen.next();
    std::string r;
    REQUIRE_NOTHROW(r = s.handle(line));
    INFO(line.substr(0, 200));
    INFO(r.substr(0, 200));
    REQUIRE(r.find('\n') == std::string::npos);
    REQUIRE(r.size() < 2000);
    const bool ok = r.rfind("ok", 0) == 0;
    REQUIRE((ok || (r.rfind("err ", 0) == 0 && r.size() > 12)));
    (ok ? oks : errs) += 1;
    const Eigen::VectorXd q = cell->cell.joints();
    REQUIRE(q.allFinite());
    REQUIRE(chain.within_limits(q));
  }
  CHECK(errs > 1000);
  CHECK(oks > 100);
}
