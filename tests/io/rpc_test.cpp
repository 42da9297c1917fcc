#include <sstream>

#include <catch2/catch.hpp>

#include "io/rpc/line_server.hpp"
#include "io/rpc/pmp_text.hpp"

using namespace darwin::io;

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
           "REA)\n221 1 1.000 2.000 3.000 10.000 -20.500 ok\n");
}

TEST_CASE("the line client reports a refused connection", "[io][rpc]") {
  std::istringstream in{"REA\n"};
  std::ostringstream out;
  CHECK(run_line_client("127.0.0.1", 1, in, out, false) == 2);
}
