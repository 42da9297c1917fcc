// The simulated controller protects the arm as a real one would: limits,
// credentials, one client in control at a time, scene names only.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <sys/stat.h>

#include "io/files/token.hpp"
#include "io/net/endpoint.hpp"
#include "io/robot/controller_client.hpp"
#include "io/robot/controller_session.hpp"
#include "io/robot/posture.hpp"
#include "io/robot/robot_config.hpp"
#include "io/rpc/line_server.hpp"
#include "io/text/base64.hpp"

using namespace darwin;
using Catch::Contains;
using Catch::StartsWith;

namespace {

const std::string token = "sesame-0123456789";

std::shared_ptr<io::sim_cell> make_cell(double lease_timeout_s = 30) {
  auto c = std::make_shared<io::sim_cell>(
    io::sim_cell{io::load_scene("fuse_box", 0),
                 io::load_camera(io::camera_path("carmine")),
                 {},
                 0,
                 {token, false, lease_timeout_s}});
  return c;
}

/// "pts t q1..qn" for the arm's current joints with joint 0 set to `j0`.
std::string point(const io::sim_cell& c, double t, double j0) {
  std::ostringstream o;
  o.precision(17);
  o << "pts " << t;
  auto q = c.cell.joints();
  q[0] = j0;
  for (Eigen::Index i = 0; i < q.size(); ++i)
    o << ' ' << q[i];
  return o.str();
}

} // namespace

TEST_CASE("the controller refuses over-limit and badly timed trajectories, "
          "naming joint, point and limit",
          "[io][controller]") {
  auto cell = make_cell();
  io::controller_session s{cell};
  REQUIRE_THAT(s.handle("hello " + token), Contains(" control"));
  const double q0 = cell->cell.joints()[0];
  const auto before = cell->cell.joints();

  // A tester's trajectory: joint 1 from where it is to 3.1 rad in 1 ms.
  CHECK(s.handle("traj 2") == "ok");
  CHECK(s.handle(point(*cell, 0, q0)) == "ok 1");
  CHECK_THAT(s.handle(point(*cell, 0.001, 3.1)),
             StartsWith("err invalid_argument point 2: joint_1 velocity")
               && Contains("over its limit"));
  CHECK(cell->cell.joints() == before); // nothing moved towards it

  // Times going backwards, equal, not finite, far beyond any trajectory.
  CHECK(s.handle("traj 3") == "ok");
  CHECK(s.handle(point(*cell, 0, q0)) == "ok 1");
  CHECK(s.handle(point(*cell, 0.1, q0 + 0.001)) == "ok 2");
  CHECK_THAT(s.handle(point(*cell, 0.05, q0 + 0.002)),
             Contains("point 3: time 0.05 s does not come after point 2's "
                      "0.1 s"));
  CHECK(s.handle("traj 2") == "ok");
  CHECK_THAT(s.handle(point(*cell, 1e308, q0)),
             Contains("point 1: time 1e+308 s is outside 0-3600 s"));
  CHECK(s.handle("traj 2") == "ok");
  CHECK_THAT(s.handle(point(*cell, 0, q0) + " nan"),
             StartsWith("err invalid_argument"));
  CHECK(s.handle("traj 1") == "ok");
  CHECK_THAT(s.handle("pts 0 nan 0 0 0 0 0"),
             Contains("point 1 needs a time and 6 joint values"));

  // A start away from where the arm is.
  CHECK(s.handle("traj 2") == "ok");
  CHECK_THAT(s.handle(point(*cell, 0, q0 + 0.5)),
             Contains("point 1: the trajectory starts")
               && Contains("joint_1's position"));

  // Within the velocity limit but an abrupt change of speed.
  io::trajectory_check chk{io::limits_of(cell->cell.robot().chain), before};
  const auto lim = io::limits_of(cell->cell.robot().chain);
  Eigen::VectorXd q = before;
  chk.add(0, q);
  q[0] += 0.5 * lim.velocity[0] * 0.01;
  chk.add(0.01, q); // half the velocity limit, at once from rest: 5 x a_max
  q[0] -= 0.5 * lim.velocity[0] * 0.01;
  CHECK_THROWS_WITH(chk.add(0.02, q), Contains("point 3: joint_1 acceleration")
                                        && Contains("rad/s^2 over its limit"));

  // A position outside the URDF limits.
  io::trajectory_check pos{lim, before};
  pos.add(0, before);
  Eigen::VectorXd far = before;
  far[1] = lim.upper[1] + 0.1;
  CHECK_THROWS_WITH(pos.add(100, far), Contains("point 2: joint_2 at")
                                         && Contains("outside its limits"));
}

TEST_CASE("a smooth trajectory within the limits is run", "[io][controller]") {
  auto cell = make_cell();
  io::controller_session s{cell};
  REQUIRE_THAT(s.handle("hello " + token), Contains(" control"));
  auto start = cell->cell.joints();
  Eigen::VectorXd goal = start;
  goal[0] += 0.3;
  auto traj =
    io::time_path({start, goal}, io::limits_of(cell->cell.robot().chain));
  CHECK(s.handle("traj " + std::to_string(traj.t.size())) == "ok");
  std::ostringstream o;
  o.precision(17);
  o << "pts";
  for (std::size_t k = 0; k < traj.t.size(); ++k) {
    o << ' ' << traj.t[k];
    for (Eigen::Index i = 0; i < traj.q[k].size(); ++i)
      o << ' ' << traj.q[k][i];
  }
  CHECK(s.handle(o.str()) == "ok " + std::to_string(traj.t.size()));
  CHECK_THAT(s.handle("end"), StartsWith("ok state"));
  CHECK(cell->cell.joints()[0] == Approx(goal[0]).margin(1e-6));
}

TEST_CASE("motion needs the token, without it a connection only reads",
          "[io][controller]") {
  auto cell = make_cell();
  io::controller_session anon{cell};
  CHECK_THAT(anon.handle("hello"), Contains("read-only"));
  CHECK_THAT(anon.handle("state"), StartsWith("ok state"));
  for (const char* motion :
       {"traj 2", "pts 0 0 0 0 0 0 0", "end", "move 0 0 0 0 0 0", "stop",
        "grip close", "grip open", "load fuse_box 1"})
    CHECK_THAT(anon.handle(motion), StartsWith("err unauthorized"));
  CHECK_THAT(anon.handle("grip stop"), StartsWith("ok grip"));
  io::controller_session wrong{cell};
  CHECK_THAT(wrong.handle("hello guess"),
             StartsWith("err unauthorized wrong token"));
  CHECK_THAT(wrong.handle("move 0 0 0 0 0 0"), StartsWith("err unauthorized"));
}

TEST_CASE("hostile: a wrong hello drops motion control (#38 S4)",
          "[io][controller]") {
  auto cell = make_cell();
  io::controller_session s{cell};
  REQUIRE_THAT(s.handle("hello " + token), Contains(" control"));
  CHECK_THAT(s.handle("hello wrong"),
             StartsWith("err unauthorized wrong token"));
  // Before: the next move ran on the first hello's rights.
  CHECK_THAT(s.handle("move 0 0 0 0 0 0"), StartsWith("err unauthorized"));
  io::controller_session other{cell};
  CHECK_THAT(other.handle("hello " + token), Contains(" control"));
  // Each wrong hello counts: the server closes the connection at the
  // third (#38 S14).
  CHECK(s.wrong_tokens() == 1);
  s.handle("hello again-wrong");
  s.handle("hello " + token); // a right one does not reset the count
  s.handle("hello wrong-3");
  CHECK(s.wrong_tokens() == io::max_wrong_tokens);
}

TEST_CASE("hostile: load by path reads regular scene-sized files only and "
          "never echoes one (#38 S18)",
          "[io][controller]") {
  auto cell = make_cell();
  cell->policy.allow_scene_paths = true;
  io::controller_session s{cell};
  REQUIRE_THAT(s.handle("hello " + token), Contains(" control"));
  const auto dir = std::filesystem::temp_directory_path()
                   / ("darwin_load_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto fifo = (dir / "fifo").string();
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // Before: a FIFO blocked the server's one thread for every client.
  CHECK_THAT(s.handle("load " + fifo + " 1"),
             StartsWith("err not_found scene file") && Contains("regular"));
  CHECK_THAT(s.handle("load /dev/zero 1"), Contains("not a regular file"));
  CHECK_THAT(s.handle("load " + dir.string() + " 1"),
             Contains("not a regular file"));
  {
    std::ofstream big{dir / "big.json"};
    big << std::string(2 * 1024 * 1024, ' ');
  }
  CHECK_THAT(s.handle("load " + (dir / "big.json").string() + " 1"),
             Contains("over 1024 KiB"));
  {
    std::ofstream secret{dir / "secret.json"};
    secret << "hunter2 is the password\n";
  }
  const auto no_scene =
    s.handle("load " + (dir / "secret.json").string() + " 1");
  CHECK_THAT(no_scene, StartsWith("err invalid_argument scene file"));
  CHECK_THAT(no_scene, !Contains("hunter2") && !Contains("'h'"));
  // A real scene by path still loads.
  CHECK_THAT(
    s.handle("load " + io::config_directory() + "/scenes/fuse_box.json 1"),
    StartsWith("ok load"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("hostile: a move to the limits runs or is refused with the arm "
          "still (#38 S5)",
          "[io][controller]") {
  auto cell = make_cell();
  io::controller_session s{cell};
  REQUIRE_THAT(s.handle("hello " + token), Contains(" control"));
  const auto& chain = cell->cell.robot().chain;
  // `move` to every joint's lower limit plus `by` rad.
  auto move_to_lower = [&](double by) {
    std::ostringstream o;
    o.precision(17);
    o << "move";
    for (const auto& j : chain.joints())
      o << ' ' << j.lower + by;
    return o.str();
  };
  // Before: "err hardware_failure the commanded point leaves the URDF
  // limits", and the arm ended within 1e-3 rad of them.
  CHECK_THAT(s.handle(move_to_lower(0)), StartsWith("ok state"));
  for (std::size_t i = 0; i < chain.dof(); ++i)
    CHECK(cell->cell.joints()[static_cast<Eigen::Index>(i)]
          == Approx(chain.joints()[i].lower).margin(1e-6));
  const auto before = cell->cell.joints();
  CHECK_THAT(s.handle(move_to_lower(-1e-3)),
             StartsWith("err invalid_argument move refused"));
  CHECK((cell->cell.joints() - before).norm() < 1e-12);
}

TEST_CASE("one client at a time holds motion control", "[io][controller]") {
  auto cell = make_cell();
  auto first = std::make_unique<io::controller_session>(cell);
  io::controller_session second{cell};
  CHECK_THAT(first->handle("hello " + token), Contains(" control"));
  CHECK_THAT(second.handle("hello " + token),
             Contains("read-only (motion control is held by client 1)"));
  CHECK(first->handle("traj 2") == "ok");
  // The second's motion in the middle of the first's trajectory.
  CHECK_THAT(second.handle("move 0 0 0 0 0 0"),
             StartsWith("err busy move refused: motion control is held by "
                        "client 1"));
  CHECK_THAT(second.handle("traj 3"), StartsWith("err busy"));
  CHECK_THAT(second.handle("state"), StartsWith("ok state"));
  CHECK(first->handle("stop").rfind("ok state", 0) == 0);
  first.reset(); // the holder disconnects: the lease is free
  const auto q = cell->cell.joints();
  std::ostringstream m;
  m.precision(17);
  m << "move";
  for (Eigen::Index i = 0; i < q.size(); ++i)
    m << ' ' << q[i] + (i == 0 ? 0.05 : 0.0);
  CHECK_THAT(second.handle(m.str()), StartsWith("ok state"));
}

TEST_CASE("an idle holder loses motion control after the lease timeout",
          "[io][controller]") {
  auto cell = make_cell(0.05);
  io::controller_session first{cell}, second{cell};
  CHECK_THAT(first.handle("hello " + token), Contains(" control"));
  CHECK_THAT(second.handle("hello " + token), Contains("read-only"));
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  CHECK_THAT(second.handle("stop"), StartsWith("ok state"));
  CHECK_THAT(first.handle("stop"), StartsWith("err busy"));
}

TEST_CASE("move checks its values, load takes scene names only",
          "[io][controller]") {
  auto cell = make_cell();
  io::controller_session s{cell};
  REQUIRE_THAT(s.handle("hello " + token), Contains(" control"));
  CHECK_THAT(s.handle("move 0 0 0 0 0 0 0"),
             Contains("move takes 6 joint values"));
  CHECK_THAT(s.handle("move 0 0 0 0 0"), Contains("move takes 6 joint values"));
  CHECK_THAT(s.handle("move 0 0 0 0 0 1e308"), Contains("move refused"));
  CHECK_THAT(s.handle("load /etc/passwd 1"),
             StartsWith("err invalid_argument load takes a scene name")
               && Contains("--allow-scene-paths"));
  CHECK_THAT(s.handle("load ../scenes/fuse_box 1"),
             Contains("not '../scenes/fuse_box'"));
  CHECK_THAT(s.handle("load nosuchscene 1"), StartsWith("err not_found"));
  CHECK_THAT(s.handle("load fuse_box -1"), Contains("seed must be"));
  CHECK_THAT(s.handle("load fuse_box 2"), StartsWith("ok load"));
  CHECK_THAT(s.handle(std::string(100, 'x')),
             Contains("unknown command 'xxxxxxxx") && Contains("...'"));
}

TEST_CASE("a token file is refused when it is short, shared or not a file, "
          "naming the file and what to do",
          "[io][controller]") {
  const std::string dir = "/tmp/darwin_tokens_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text,
                   std::filesystem::perms mode) {
    const auto p = dir + "/" + name;
    std::ofstream{p} << text;
    std::filesystem::permissions(p, mode,
                                 std::filesystem::perm_options::replace);
    return p;
  };
  const auto owner =
    std::filesystem::perms::owner_read | std::filesystem::perms::owner_write;
  const auto good = write("good", "0123456789abcdef\n", owner);
  CHECK(io::read_token(good) == "0123456789abcdef");
  const auto short_one = write("short", "x\n", owner);
  CHECK_THROWS_WITH(io::read_token(short_one), Contains(short_one)
                                                 && Contains("1 characters")
                                                 && Contains("at least 16"));
  const auto shared = write("shared", "0123456789abcdef",
                            owner | std::filesystem::perms::group_read);
  CHECK_THROWS_WITH(io::read_token(shared), Contains("chmod 600"));
  const auto sub = dir + "/a_directory";
  std::filesystem::create_directories(sub);
  std::filesystem::permissions(sub, std::filesystem::perms::owner_all,
                               std::filesystem::perm_options::replace);
  CHECK_THROWS_WITH(io::read_token(sub), Contains("not a regular file"));
  // What darwin writes itself passes its own check.
  CHECK(io::ensure_token(dir + "/made").size() == 32);
  std::filesystem::remove_all(dir);
}
