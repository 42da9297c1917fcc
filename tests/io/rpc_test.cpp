#include <algorithm>
#include <atomic>
#include <filesystem>
#include <sstream>
#include <thread>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <sys/resource.h>

#include "io/rpc/line_client.hpp"
#include "io/rpc/line_server.hpp"
#include "io/rpc/pmp_text.hpp"
#include "io/rpc/stream_server.hpp"
#include "loopback_client.hpp"

using namespace darwin::io;
using darwin::test::raw_client;

namespace {

// A PMP stand-in that answers with the target it was given.
pmp_answer echo_target(const pmp_command& c) {
  if (c.target_mm[2] > 5000)
    throw std::runtime_error("darwin::unreachable_target: too far");
  pmp_answer a;
  a.success = true;
  std::copy(c.target_mm, c.target_mm + 3, a.position_mm);
  a.joints_deg = {10, -20.5};
  return a;
}

line_handler echo_lines() {
  return [](const std::string& l) { return "echo " + l; };
}

} // namespace

TEST_CASE("the PMP text protocol replays the manual's session", "[io][rpc]") {
  pmp_text_session s{echo_target};
  CHECK(s.handle("MICG (-350 80 80)") == "ok");
  CHECK(s.handle("REA") == "221 1 -350.000 80.000 80.000 10.000 -20.500 ok");
  CHECK(s.handle("cact 21") == "ok");
  CHECK(s.command().goal_code == 21);
  CHECK(s.handle("WRIO 30") == "ok");
  CHECK(s.command().has_wrist);
  CHECK(s.handle("OBST (1, 2, 3)") == "ok");
  CHECK(s.command().via_mm[2] == 3);
}

TEST_CASE("bad PMP lines fail with a reason and change nothing", "[io][rpc]") {
  pmp_text_session s{echo_target};
  CHECK(s.handle("REA").rfind("fail REA needs a target", 0) == 0);
  CHECK(s.handle("MICG (1 2 3)") == "ok");
  CHECK(s.handle("MICG (1 2)").rfind("fail MICG needs", 0) == 0);
  CHECK(s.command().target_mm[2] == 3);
  CHECK(s.handle("MICG (1 2 nan)").rfind("fail", 0) == 0);
  CHECK(s.handle("CACT 7").rfind("fail CACT needs", 0) == 0);
  CHECK(s.handle("MSIM yes").rfind("fail MSIM needs", 0) == 0);
  CHECK(s.handle("HELLO").rfind("fail unknown command 'HELLO'", 0) == 0);
  CHECK(s.handle("").rfind("fail", 0) == 0);
  CHECK(s.handle("TRAJ 1") == "ok");
  CHECK(s.handle("REA").rfind("fail TRAJ 1 needs a via point", 0) == 0);
  CHECK(s.handle("TRAJ 0") == "ok");
  CHECK(s.handle("MICG (0 0 9000)") == "ok");
  CHECK(s.handle("REA") == "fail darwin::unreachable_target: too far");
}

TEST_CASE("hostile: a failed AUTH drops execution (#38 S3)", "[io][rpc]") {
  int executed = 0;
  pmp_text_session s{[&](const pmp_command& c) {
                       executed += c.execute;
                       return echo_target(c);
                     },
                     "good"};
  CHECK(s.handle("AUTH good") == "ok");
  CHECK(s.handle("MSIM 1") == "ok");
  CHECK(s.handle("AUTH nope").rfind("fail AUTH: wrong token", 0) == 0);
  CHECK(s.handle("MSIM 1").rfind("fail MSIM 1", 0) == 0);
  CHECK(s.handle("MICG (600 -100 250)") == "ok");
  // Before: the arm moved (the MSIM 1 of the first AUTH stood).
  CHECK(s.handle("REA").rfind("221 1 600.000", 0) == 0);
  CHECK(executed == 0);
  CHECK_FALSE(s.command().execute);
  CHECK(s.handle("AUTH good") == "ok");
  CHECK(s.handle("MSIM 1") == "ok");
  CHECK(s.handle("REA").rfind("221 1 600.000", 0) == 0);
  CHECK(executed == 1);
}

TEST_CASE("the line server serves sessions over TCP on loopback", "[io][rpc]") {
  line_server server{"127.0.0.1", 0, [] {
                       auto s = std::make_shared<pmp_text_session>(echo_target);
                       return
                         [s](const std::string& l) { return s->handle(l); };
                     }};
  REQUIRE(server.port() != 0);
  std::istringstream in{"MICG (1 2 3)\nREA\nBAD\nREA\n"};
  std::ostringstream out;
  CHECK(run_line_client("127.0.0.1", server.port(), in, out, false) == 0);
  CHECK(out.str()
        == "ok\n221 1 1.000 2.000 3.000 10.000 -20.500 ok\n"
           "fail unknown command 'BAD' (CACT BCHA MSIM TRAJ WRIO MICG OBST "
           "REA AUTH)\n221 1 1.000 2.000 3.000 10.000 -20.500 ok\n");
}

TEST_CASE("the line client reports a refused connection", "[io][rpc]") {
  std::istringstream in{"REA\n"};
  std::ostringstream out;
  CHECK(run_line_client("127.0.0.1", 1, in, out, false) == 1);
}

TEST_CASE("a listener accepts again after running out of descriptors",
          "[io][rpc]") {
  line_server server{"127.0.0.1", 0, echo_lines};
  rlimit old{};
  REQUIRE(::getrlimit(RLIMIT_NOFILE, &old) == 0);
  std::size_t open_now = 0;
  for (auto& e : std::filesystem::directory_iterator("/proc/self/fd")) {
    (void)e;
    ++open_now;
  }
  rlimit low = old;
  low.rlim_cur = open_now + 6;
  REQUIRE(::setrlimit(RLIMIT_NOFILE, &low) == 0);
  {
    // Clients take the last descriptors, so the server's accept fails with
    // EMFILE while they wait in the backlog.
    std::vector<std::unique_ptr<raw_client>> clients;
    for (int k = 0; k < 20; ++k) {
      clients.push_back(std::make_unique<raw_client>(server.port()));
      if (clients.back()->fd < 0)
        break;
    }
    // Give the server's thread several accept attempts (bounded; the check
    // below holds however many it made).
    for (int k = 0; k < 20; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(::setrlimit(RLIMIT_NOFILE, &old) == 0);
  raw_client c{server.port()};
  REQUIRE(c.fd >= 0);
  REQUIRE(c.send("still there\n"));
  CHECK(c.line() == "echo still there");
}

TEST_CASE("a line over 64 KiB is refused and the connection stays",
          "[io][rpc]") {
  line_server server{"127.0.0.1", 0, echo_lines};
  raw_client c{server.port()};
  REQUIRE(c.fd >= 0);
  REQUIRE(c.send(std::string(200 * 1024, 'x') + "\n"));
  CHECK(c.line() == "fail line too long (over 65536 bytes); ignored");
  REQUIRE(c.send("short\n"));
  CHECK(c.line() == "echo short");
}

TEST_CASE("a server's own refusals speak its protocol, and a handler may "
          "close the connection after its reply",
          "[io][rpc]") {
  line_server server{"127.0.0.1", 0,
                     [] {
                       return [](const std::string& l) {
                         return line_reply{"bye " + l, l == "quit"};
                       };
                     },
                     "err invalid_argument"};
  raw_client c{server.port()};
  REQUIRE(c.fd >= 0);
  REQUIRE(c.send(std::string(70 * 1024, 'x') + "\n"));
  CHECK(c.line()
        == "err invalid_argument line too long (over 65536 bytes); ignored");
  REQUIRE(c.send("stay\n"));
  CHECK(c.line() == "bye stay");
  REQUIRE(c.send("quit\n"));
  CHECK(c.line() == "bye quit");
  CHECK(c.line() == ""); // then the server closed it
}

TEST_CASE("three wrong AUTH lines are counted for the server to close the "
          "connection (#38 S14)",
          "[io][rpc]") {
  pmp_text_session s{echo_target, "the-right-token-16"};
  CHECK(s.handle("AUTH nope").rfind("fail AUTH: wrong token", 0) == 0);
  CHECK(s.wrong_tokens() == 1);
  CHECK(s.handle("AUTH the-right-token-16") == "ok");
  s.handle("AUTH x");
  s.handle("AUTH y");
  CHECK(s.wrong_tokens() == max_wrong_tokens);
}

TEST_CASE("the stream server writes from any thread, in order, and drops "
          "writes after it stopped",
          "[io][rpc]") {
  std::vector<std::thread> workers;
  std::shared_ptr<stream_writer> kept;
  std::atomic<int> closed{0};
  {
    stream_server server{"127.0.0.1", 0, [&](std::shared_ptr<stream_writer> w) {
                           kept = w;
                           stream_session s;
                           // Each line is answered from another thread, in
                           // three writes.
                           s.on_line = [&workers, w](const std::string& l) {
                             workers.emplace_back([w, l] {
                               w->write("got ");
                               w->write(l);
                               w->write("\n");
                               if (l == "bye")
                                 w->close();
                             });
                           };
                           s.on_error = [w](const std::string& why) {
                             w->write(why + "\n");
                           };
                           s.on_close = [&closed] { ++closed; };
                           return s;
                         }};
    line_client c{"127.0.0.1", server.port(), std::chrono::seconds(10)};
    c.connect();
    c.send("one");
    CHECK(c.read_line() == "got one");
    c.send(std::string(100 * 1024, 'x'));
    CHECK(c.read_line() == "line too long (over 65536 bytes); ignored");
    c.send("two\r"); // a terminal's CR LF is one line end
    CHECK(c.read_line() == "got two");
    c.send("bye");
    CHECK(c.read_line() == "got bye");
    CHECK_THROWS_AS(c.read_line(), line_error); // closed after its writes
    for (auto& t : workers)
      t.join();
  }
  CHECK(closed == 1);
  kept->write("after the server stopped"); // dropped, no crash
}

TEST_CASE("a stream client that sends and never reads holds back a bounded "
          "amount: its lines wait until it reads again",
          "[io][rpc]") {
  // Every line is answered with 64 KiB; the client sends 400 lines (25 MiB
  // of answers) and reads nothing at first. Without backpressure the
  // server read all 400 and queued every answer in its own memory.
  const std::string answer(64 * 1024 - 1, 'a');
  std::atomic<int> handled{0};
  stream_server server{"127.0.0.1", 0, [&](std::shared_ptr<stream_writer> w) {
                         stream_session s;
                         s.on_line = [&, w](const std::string&) {
                           ++handled;
                           w->write(answer + "\n");
                         };
                         return s;
                       }};
  darwin::test::raw_client c{server.port()};
  REQUIRE(c.fd >= 0);
  constexpr int lines = 400;
  std::string all;
  for (int k = 0; k < lines; ++k)
    all += "help\n";
  REQUIRE(c.send(all));
  // Until the count stops moving (bounded by iterations, not by time).
  int last = -1, same = 0;
  for (int k = 0; k < 2000 && same < 50; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const int now = handled.load();
    same = now == last ? same + 1 : 0;
    last = now;
  }
  // Held back: the queue's 1 MiB plus what the kernel's socket buffers
  // take on loopback (a few MiB each way), far from the 25 MiB.
  CHECK(handled.load() < lines * 3 / 4);
  // Reading again, every answer arrives whole.
  std::vector<char> buf(1 << 20);
  std::size_t bytes = 0, ends = 0;
  while (ends < static_cast<std::size_t>(lines)) {
    const auto n = ::read(c.fd, buf.data(), buf.size());
    if (n <= 0)
      break;
    bytes += static_cast<std::size_t>(n);
    ends +=
      static_cast<std::size_t>(std::count(buf.begin(), buf.begin() + n, '\n'));
  }
  CHECK(ends == static_cast<std::size_t>(lines));
  CHECK(bytes == lines * (answer.size() + 1));
  CHECK(handled.load() == lines);
}

TEST_CASE("a listener serves 32 connections at once: the next one is told so "
          "and closed, and a place freed is taken again",
          "[io][rpc]") {
  line_server lines{"127.0.0.1", 0, [] {
                      return [](const std::string& l) { return "echo " + l; };
                    }};
  stream_server streams{"127.0.0.1", 0, [](std::shared_ptr<stream_writer> w) {
                          stream_session s;
                          s.on_line = [w](const std::string& l) {
                            w->write("echo " + l + "\n");
                          };
                          return s;
                        }};
  for (uint16_t port : {lines.port(), streams.port()}) {
    CAPTURE(port == lines.port() ? "line server" : "stream server");
    std::vector<std::unique_ptr<darwin::test::raw_client>> held;
    for (std::size_t k = 0; k < max_connections; ++k) {
      held.push_back(std::make_unique<darwin::test::raw_client>(port));
      REQUIRE(held.back()->send("x\n"));
      REQUIRE(held.back()->line() == "echo x");
    }
    darwin::test::raw_client over{port};
    REQUIRE(over.fd >= 0);
    CHECK_THAT(over.line(), Catch::Contains("too many connections (32 at "
                                            "once)"));
    CHECK(over.line().empty()); // closed
    held.pop_back();
    // The server sees the close when it reads; retry, bounded by count.
    bool served = false;
    for (int k = 0; k < 200 && !served; ++k) {
      darwin::test::raw_client again{port};
      served = again.send("y\n") && again.line() == "echo y";
      if (!served)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    CHECK(served);
  }
}

TEST_CASE("a listener on localhost binds the loopback address", "[io][rpc]") {
  line_server lines{"localhost", 0, [] {
                      return [](const std::string& l) { return "echo " + l; };
                    }};
  stream_server streams{"localhost", 0, [](std::shared_ptr<stream_writer>) {
                          return stream_session{};
                        }};
  darwin::test::raw_client c{lines.port()};
  REQUIRE(c.send("x\n"));
  CHECK(c.line() == "echo x");
  CHECK(streams.port() > 0);
}
