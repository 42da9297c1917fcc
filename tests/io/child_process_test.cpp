// io::child_process: `darwin launch`'s children (fork/exec, output read as
// lines, exit status, stopping with SIGTERM then SIGKILL).

#include <poll.h>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <sys/wait.h>

#include "io/process/child_process.hpp"

using darwin::io::child_process;

namespace {

// Reads the child's lines until its output ends and it is reaped: at most
// `looks` polls of 100 ms (a bound on tries; a healthy child ends in a few).
std::vector<std::string> run_to_end(child_process& c, int& status,
                                    int looks = 300) {
  std::vector<std::string> lines;
  bool ended = false;
  for (int i = 0; i < looks && (c.output() >= 0 || !ended); ++i) {
    if (c.output() >= 0) {
      pollfd f{c.output(), POLLIN, 0};
      poll(&f, 1, 100);
      c.drain([&](const std::string& l) { lines.push_back(l); });
    } else if (!ended) {
      poll(nullptr, 0, 100); // its output has ended, it has not yet
    }
    ended = ended || c.reap(status);
  }
  REQUIRE(ended);
  return lines;
}

} // namespace

TEST_CASE("a child's output comes back line by line, the last one without "
          "its newline too, and its exit status",
          "[io][process]") {
  child_process c;
  c.start({"/bin/sh", "-c", "echo one; echo two >&2; printf three; exit 3"},
          false);
  REQUIRE(c.running());
  int status = 0;
  const auto lines = run_to_end(c, status);
  CHECK(lines == std::vector<std::string>{"one", "two", "three"});
  CHECK_FALSE(c.running());
  CHECK(darwin::io::exit_text(status) == "exited with 3");
}

TEST_CASE("a program that cannot run exits 127 and says why", "[io][process]") {
  child_process c;
  c.start({"/nonexistent/darwin-test-program"}, false);
  int status = 0;
  const auto lines = run_to_end(c, status);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].find("cannot run /nonexistent/darwin-test-program") == 0);
  CHECK(darwin::io::exit_text(status) == "exited with 127");
}

TEST_CASE("a killed child is told apart from one that exited",
          "[io][process]") {
  child_process c;
  c.start({"/bin/sh", "-c", "kill -9 $$"}, false);
  int status = 0;
  run_to_end(c, status);
  CHECK(darwin::io::exit_text(status) == "killed by signal 9 (Killed)");
}

TEST_CASE("stopping children: SIGTERM, then SIGKILL for one that ignores it",
          "[io][process]") {
  child_process polite, stubborn;
  polite.start({"/bin/sh", "-c",
                "trap 'echo bye; exit 0' TERM; "
                "echo ready; while :; do sleep 0.05; done"},
               false);
  stubborn.start({"/bin/sh", "-c",
                  "trap '' TERM; echo ready; "
                  "while :; do sleep 0.05; done"},
                 false);
  // Both have set their traps (they said so) before they are stopped.
  for (auto* c : {&polite, &stubborn}) {
    std::string first;
    for (int i = 0; i < 300 && first.empty(); ++i) {
      pollfd f{c->output(), POLLIN, 0};
      poll(&f, 1, 100);
      c->drain([&](const std::string& l) { first = l; });
    }
    REQUIRE(first == "ready");
  }
  std::vector<std::string> said;
  std::vector<std::size_t> killed;
  darwin::io::stop_children(
    {&polite, &stubborn}, std::chrono::milliseconds(2000),
    [&](std::size_t k, const std::string& l) {
      said.push_back(std::to_string(k) + " " + l);
    },
    [&](std::size_t k) { killed.push_back(k); });
  CHECK_FALSE(polite.running());
  CHECK_FALSE(stubborn.running());
  CHECK(said == std::vector<std::string>{"0 bye"});
  CHECK(killed == std::vector<std::size_t>{1});
}

TEST_CASE("a child started while the last one runs is refused",
          "[io][process]") {
  child_process c;
  c.start({"/bin/sh", "-c", "sleep 30"}, false);
  CHECK_THROWS_WITH(c.start({"/bin/true"}, false),
                    Catch::Contains("still runs"));
  darwin::io::stop_children(
    {&c}, std::chrono::milliseconds(2000),
    [](std::size_t, const std::string&) {}, [](std::size_t) {});
  CHECK_FALSE(c.running());
}
