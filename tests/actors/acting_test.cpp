// Behaviour of the acting services in the simulated cell, through the
// actors (issue: acting): reach, grasp, push, pick-and-place and insert,
// each with its failure case, in-process and over the TCP controller path.

#include <cstdio>
#include <fcntl.h>
#include <mutex>
#include <sstream>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/pmp.hpp"
#include "actors/robot_io.hpp"
#include "actors/services.hpp"
#include "actors/world.hpp"
#include "io/net/endpoint.hpp"
#include "io/robot/controller_client.hpp"
#include "io/robot/controller_session.hpp"
#include "io/robot/robot_config.hpp"
#include "io/rpc/line_server.hpp"
#include "io/text/base64.hpp"

using namespace darwin;
using darwin::test::node_fixture;

namespace {

const std::vector<std::string> cell_services = {
  "world", "vision", "opc", "pmp", "robot_io", "grasp", "align"};

// The token of the tests' controllers, in a file only its owner reads.
const std::string test_token = "0123456789abcdef-test";
const std::string& test_token_file() {
  static const std::string path = [] {
    auto p = "/tmp/darwin_token_" + std::to_string(::getpid());
    std::remove(p.c_str());
    const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    REQUIRE(fd >= 0);
    REQUIRE(::write(fd, test_token.data(), test_token.size())
            == static_cast<ssize_t>(test_token.size()));
    ::close(fd);
    return p;
  }();
  return path;
}

// The fuse-box cell with the TX90L's PMP; `controller`: robot_io and vision
// through a TCP controller instead of the world service.
std::function<void(node_context&)> cell(unsigned seed,
                                        std::string controller = "") {
  return [seed, controller](node_context& c) {
    c.options<pmp_options>().robot = "tx90l";
    c.options<world_options>().scene = "fuse_box";
    c.options<world_options>().seed = seed;
    c.request_timeout = std::chrono::seconds(20);
    if (!controller.empty()) {
      c.options<robot_options>().controller = "tcp://" + controller;
      c.options<vision_options>().source = "tcp://" + controller;
      c.options<robot_options>().token_file = test_token_file();
    }
  };
}

// The first object of a class the OPC knows, or null.
const object_pose* first_of(const scene& s, const std::string& cls) {
  for (const auto& o : s.objects)
    if (o.object_class == cls)
      return &o;
  return nullptr;
}

// A controller-sim on a real socket, in this process.
// The controller's log, written by the server's session threads and read
// by the test: every write and read under one lock.
class locked_log : public std::ostream {
public:
  locked_log()
    : std::ostream(&buf_) {}
  std::string str() const {
    std::lock_guard<std::mutex> g{buf_.m};
    return buf_.text;
  }

private:
  struct buffer : std::streambuf {
    mutable std::mutex m;
    std::string text;
    int overflow(int c) override {
      if (c != traits_type::eof()) {
        std::lock_guard<std::mutex> g{m};
        text.push_back(static_cast<char>(c));
      }
      return c;
    }
    std::streamsize xsputn(const char* s, std::streamsize n) override {
      std::lock_guard<std::mutex> g{m};
      text.append(s, static_cast<std::size_t>(n));
      return n;
    }
  } buf_;
};

struct controller_fixture {
  explicit controller_fixture(unsigned seed)
    : cell(std::make_shared<io::sim_cell>(
      io::sim_cell{io::load_scene("fuse_box", seed),
                   io::load_camera(io::camera_path("carmine")),
                   {},
                   0,
                   {test_token}}))
    , server("127.0.0.1", 0, [this] {
      auto s = std::make_shared<io::controller_session>(cell, &log);
      return [s](const std::string& line) { return s->handle(line); };
    }) {}
  std::string address() const {
    return "127.0.0.1:" + std::to_string(server.port());
  }
  std::shared_ptr<io::sim_cell> cell;
  locked_log log;
  io::line_server server;
};

Eigen::Vector3d flange_of(const joint_state& s) {
  static const auto robot = io::load_robot("tx90l");
  return robot.chain
    .forward(Eigen::Map<const Eigen::VectorXd>(
      s.q.data(), static_cast<Eigen::Index>(s.q.size())))
    .translation();
}

pmp_request reach_mm(double x, double y, double z) {
  pmp_request r;
  r.execute = true;
  r.tool_down = true;
  r.target_m = {x * 1e-3, y * 1e-3, z * 1e-3};
  return r;
}

} // namespace

SCENARIO("an executed reach moves the arm through the learnt body schema",
         "[actors][acting][reach]") {
  GIVEN("the fuse-box cell") {
    node_fixture f{builtin_services(), cell_services, 3, false, cell(0)};
    auto pmp = f.lookup<pmp_actor>("pmp");
    auto rio = f.lookup<robot_io_actor>("robot_io");
    WHEN("the PMP executes a tool-down reach") {
      auto r = f.ask<pmp_reply>(pmp, reach_mm(650, 50, 200));
      THEN("the arm is there, within the network's error, tool down") {
        REQUIRE(r);
        CHECK(r->success);
        CHECK(r->executed);
        auto s = f.ask<joint_state>(rio, state_atom::value);
        REQUIRE(s);
        CHECK((flange_of(*s) - Eigen::Vector3d{0.65, 0.05, 0.2}).norm()
              < 0.002);
        // q5 = 180 deg - q2 - q3: the flange points at the table.
        CHECK(s->q[4] == Approx(M_PI - s->q[1] - s->q[2]).margin(1e-3));
      }
    }
    WHEN("the target is outside the learnt workspace") {
      auto before = f.ask<joint_state>(rio, state_atom::value);
      auto r = f.ask<pmp_reply>(pmp, reach_mm(2000, 0, 200));
      THEN("a clear error, and the arm did not move") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::unreachable_target));
        auto after = f.ask<joint_state>(rio, state_atom::value);
        REQUIRE(after);
        CHECK(after->q == before->q);
      }
    }
  }
}

SCENARIO("grasp reaches what vision sees, closes and checks, or says why not",
         "[actors][acting][grasp]") {
  GIVEN("the fuse-box cell, seed 3") {
    node_fixture f{builtin_services(), cell_services, 3, false, cell(3)};
    auto grasp = f.lookup<grasp_actor>("grasp");
    WHEN("the fuse is grasped") {
      auto g = f.ask<gripper_state>(grasp, grasp_atom::value, "fuse#1");
      THEN("it is held: the fingers stopped on it, the current rose") {
        REQUIRE(g);
        CHECK(g->holding);
        CHECK(g->width_m == Approx(0.005));
        CHECK(g->current_a > 0.5);
      }
    }
    WHEN("the object is not in the scene") {
      auto g = f.ask<gripper_state>(grasp, grasp_atom::value, "fuse#7");
      THEN("not_found, naming what it sees") {
        REQUIRE_FALSE(g);
        CHECK(is(g.error(), errc::not_found));
        CHECK_THAT(describe(g.error()), Catch::Contains("fuse#1"));
      }
    }
    WHEN("the object is too wide for the fingers") {
      auto g = f.ask<gripper_state>(grasp, grasp_atom::value, "stan#1");
      THEN("an empty grasp, with the fingers' reading") {
        REQUIRE_FALSE(g);
        CHECK(is(g.error(), errc::grasp_failed));
        CHECK_THAT(describe(g.error()), Catch::Contains("empty grasp"));
      }
    }
  }
}

SCENARIO("a push slides the object on the table", "[actors][acting][push]") {
  GIVEN("the fuse-box cell") {
    node_fixture f{builtin_services(), cell_services, 3, false, cell(0)};
    auto pmp = f.lookup<pmp_actor>("pmp");
    auto opc = f.lookup<opc_actor>("opc");
    auto before = f.ask<scene>(opc, scene_atom::value);
    REQUIRE(before);
    const object_pose* stan = nullptr;
    for (const auto& o : before->objects)
      if (o.object_id == "stan#1")
        stan = &o;
    REQUIRE(stan != nullptr);
    const Eigen::Vector3d c{stan->X_world_object.p.x, stan->X_world_object.p.y,
                            0};
    WHEN("the PMP pushes it 30 mm towards +x") {
      // The stroke starts 20 mm behind its -x face (half length 80 mm
      // along its x, turned by 20 deg: start from 110 mm behind the centre)
      pmp_request r;
      r.goal = pmp_goal::push;
      r.execute = true;
      r.tool_down = true;
      r.has_via = true;
      const double z = 0.02 + 0.15; // fingertips 20 mm above the table
      r.via_m = {c.x() - 0.11, c.y(), z};
      r.target_m = {c.x() - 0.11 + 0.03 + 0.02, c.y(), z};
      auto done = f.ask<pmp_reply>(pmp, r);
      THEN("vision sees it about 30 mm further along +x") {
        REQUIRE(done);
        CHECK(done->executed);
        auto after = f.ask<scene>(opc, scene_atom::value);
        REQUIRE(after);
        const object_pose* o = first_of(*after, "stan");
        REQUIRE(o);
        CHECK(o->X_world_object.p.x - c.x() == Approx(0.03).margin(0.006));
        CHECK(o->X_world_object.p.y - c.y() == Approx(0).margin(0.003));
      }
    }
    WHEN("the push has no start point") {
      pmp_request r;
      r.goal = pmp_goal::push;
      r.execute = true;
      r.target_m = {0.700, 0, 0.170};
      auto done = f.ask<pmp_reply>(pmp, r);
      THEN("a clear error") {
        REQUIRE_FALSE(done);
        CHECK(is(done.error(), errc::invalid_argument));
      }
    }
  }
}

SCENARIO("pick, align and insert the fuse into the fuse box",
         "[actors][acting][insert]") {
  GIVEN("the fuse-box cell, seed 5") {
    node_fixture f{builtin_services(), cell_services, 3, false, cell(5)};
    auto grasp = f.lookup<grasp_actor>("grasp");
    auto align = f.lookup<align_actor>("align");
    WHEN("nothing is held") {
      auto r =
        f.ask<align_report>(align, align_atom::value, "fuse#1", "stan#1");
      THEN("align refuses, saying to grasp first") {
        REQUIRE_FALSE(r);
        CHECK_THAT(describe(r.error()), Catch::Contains("grasp fuse#1 first"));
      }
    }
    WHEN("the target names a hole that is not there, or no object") {
      // Each is answered at once with what is wrong (the handler once
      // returned these after making its response promise: a timeout).
      struct bad {
        const char* object;
        const char* target;
        errc code;
        const char* says;
      };
      const bad cases[] = {
        {"fuse#1", "stan#1/99", errc::invalid_argument, "has holes 0-"},
        {"fuse#1", "stan#1/abc", errc::invalid_argument, "'abc'"},
        {"fuse#1", "stan#1/99999999999", errc::invalid_argument,
         "integer from 0 to 999"},
        {"fuse#1", "stan#1/-5", errc::invalid_argument, "'-5'"},
        {"fuse#1", "stan#1/", errc::invalid_argument, "the hole after /"},
        {"fuse#1", "/1", errc::invalid_argument, "names no object"},
        {"fuse#1", "xyz#1", errc::not_supported, "no model of 'xyz'"},
        {"fuse#1", "fuse#1", errc::invalid_argument, "has no holes"},
      };
      for (const auto& c : cases) {
        auto r =
          f.ask<align_report>(align, align_atom::value, std::string{c.object},
                              std::string{c.target});
        INFO(c.target);
        REQUIRE_FALSE(r);
        INFO(describe(r.error()));
        CHECK(is(r.error(), c.code));
        CHECK_THAT(describe(r.error()), Catch::Contains(c.says));
      }
    }
    WHEN("the fuse is grasped and aligned over the stand") {
      REQUIRE(f.ask<gripper_state>(grasp, grasp_atom::value, "fuse#1"));
      auto r =
        f.ask<align_report>(align, align_atom::value, "fuse#1", "stan#1");
      THEN("it goes in, the true sideways error within 1.5 mm") {
        INFO((r ? "" : describe(r.error())));
        REQUIRE(r);
        INFO(r->why);
        CHECK(r->inserted);
        CHECK(r->released.outcome == "inserted");
        CHECK(r->released.sim_sideways_error_m < 0.0015);
        CHECK(r->iterations >= 1);
        // The OPC kept the fuse's id through the grasp and the insertion:
        // it now sits in the stand, its bottom 12 mm below the top face.
        auto s = f.ask<scene>(f.lookup<opc_actor>("opc"), scene_atom::value);
        REQUIRE(s);
        bool seen = false;
        for (const auto& o : s->objects)
          if (o.object_id == "fuse#1") {
            seen = true;
            CHECK(o.X_world_object.p.z == Approx(0.028).margin(0.002));
          }
        CHECK(seen);
        for (const auto& e : s->events)
          CHECK(e.rfind("appeared", 0) != 0);
      }
    }
  }
}

SCENARIO("a grasp or an insertion asked again is done once",
         "[actors][acting][insert]") {
  // The observer asks a step again when its answer is late (a request
  // timeout is not a loss): the retry joins the running request, or, after
  // it ended, gets its answer, and the arm moves once.
  node_fixture f{builtin_services(), cell_services, 3, false, cell(5)};
  auto grasp = f.lookup<grasp_actor>("grasp");
  auto align = f.lookup<align_actor>("align");
  WHEN("two grasps of the fuse arrive before the first is answered") {
    auto a = f.self->request(grasp, std::chrono::seconds(1), grasp_atom::value,
                             std::string{"fuse#1"});
    auto b = f.self->request(grasp, std::chrono::seconds(1), grasp_atom::value,
                             std::string{"fuse#1"});
    auto c = f.self->request(grasp, std::chrono::seconds(1), grasp_atom::value,
                             std::string{"stan#1"});
    f.run();
    std::vector<gripper_state> got;
    std::string refused;
    for (auto* h : {&a, &b, &c})
      h->receive([&](gripper_state& g) { got.push_back(g); },
                 [&](caf::error& e) { refused += describe(e); });
    THEN("both get the one grasp's answer; another object's is refused") {
      REQUIRE(got.size() == 2);
      CHECK(got[0].holding);
      CHECK(got[1].holding);
      CHECK(got[0].motion_s == got[1].motion_s);
      CHECK(got[0].motion_s > 0);
      CHECK_THAT(refused, Catch::Contains("grasp is busy grasping fuse#1"));
    }
    AND_WHEN("the grasp is asked again after it was answered") {
      auto again = f.ask<gripper_state>(grasp, grasp_atom::value, "fuse#1");
      THEN("the fingers still hold it: answered without moving") {
        REQUIRE(again);
        CHECK(again->holding);
        CHECK(again->motion_s == 0);
      }
    }
    AND_WHEN("the insertion is asked twice at once, then again") {
      auto x =
        f.self->request(align, std::chrono::seconds(1), align_atom::value,
                        std::string{"fuse#1"}, std::string{"stan#1"});
      auto y =
        f.self->request(align, std::chrono::seconds(1), align_atom::value,
                        std::string{"fuse#1"}, std::string{"stan#1"});
      f.run();
      std::vector<align_report> rs;
      for (auto* h : {&x, &y})
        h->receive([&](align_report& r) { rs.push_back(r); },
                   [&](caf::error& e) { FAIL(describe(e)); });
      auto later =
        f.ask<align_report>(align, align_atom::value, "fuse#1", "stan#1");
      THEN("one insertion answers both; the retry after it is that report") {
        REQUIRE(rs.size() == 2);
        CHECK(rs[0].inserted);
        CHECK(rs[1].inserted);
        CHECK(rs[0].iterations == rs[1].iterations);
        INFO((later ? later->why : describe(later.error())));
        REQUIRE(later);
        CHECK(later->inserted);
        CHECK(later->motion_s == 0);
        CHECK_THAT(later->why,
                   Catch::StartsWith("fuse#1 is in stan#1 already"));
      }
    }
  }
}

SCENARIO("pick and place: the fuse is put down somewhere else",
         "[actors][acting][place]") {
  GIVEN("the fuse-box cell with the fuse grasped") {
    node_fixture f{builtin_services(), cell_services, 3, false, cell(0)};
    auto grasp = f.lookup<grasp_actor>("grasp");
    auto pmp = f.lookup<pmp_actor>("pmp");
    auto opc = f.lookup<opc_actor>("opc");
    REQUIRE(f.ask<gripper_state>(grasp, grasp_atom::value, "fuse#1"));
    WHEN("it is carried to (640, 40) mm and released 3 mm above the table") {
      // Flange = fingertips + 0.15 m; the fingertips hold the fuse 12 mm
      // above its bottom.
      auto moved =
        f.ask<pmp_reply>(pmp, reach_mm(640, 40, (0.012 + 0.003 + 0.15) * 1e3));
      REQUIRE(moved);
      REQUIRE(moved->executed);
      auto g = f.ask<gripper_state>(grasp, release_atom::value);
      THEN("it drops onto the table there, as vision sees it") {
        REQUIRE(g);
        CHECK_FALSE(g->holding);
        CHECK(g->released.outcome == "dropped");
        CHECK(g->released.object == "fuse#1");
        auto s = f.ask<scene>(opc, scene_atom::value);
        REQUIRE(s);
        const object_pose* o = first_of(*s, "fuse");
        REQUIRE(o);
        CHECK(o->X_world_object.p.x == Approx(0.64).margin(0.002));
        CHECK(o->X_world_object.p.y == Approx(0.04).margin(0.002));
        CHECK(o->X_world_object.p.z == Approx(0).margin(0.001));
      }
    }
    WHEN("the tool cannot point down at the place") {
      auto moved = f.ask<pmp_reply>(pmp, reach_mm(500, 50, 165));
      THEN("unreachable, naming the joint; the fuse is still held") {
        REQUIRE_FALSE(moved);
        CHECK(is(moved.error(), errc::unreachable_target));
        CHECK_THAT(describe(moved.error()), Catch::Contains("joint_5"));
      }
    }
    WHEN("the place is out of reach") {
      auto moved = f.ask<pmp_reply>(pmp, reach_mm(550, 900, 165));
      THEN("a clear error, and the fuse is still held") {
        REQUIRE_FALSE(moved);
        CHECK(is(moved.error(), errc::unreachable_target));
        auto rio = f.lookup<robot_io_actor>("robot_io");
        auto g = f.ask<gripper_state>(
          rio, gripper_command{gripper_action::stop, 0, 0});
        REQUIRE(g);
        CHECK(g->holding);
      }
    }
  }
}

SCENARIO("the TCP controller path acts like the in-process one",
         "[actors][acting][tcp]") {
  GIVEN("the same scene in-process and behind a controller on a socket") {
    controller_fixture ctl{5};
    align_report in_process, over_tcp;
    {
      node_fixture f{builtin_services(), cell_services, 3, false, cell(5)};
      REQUIRE(f.ask<gripper_state>(f.lookup<grasp_actor>("grasp"),
                                   grasp_atom::value, "fuse#1"));
      auto r = f.ask<align_report>(f.lookup<align_actor>("align"),
                                   align_atom::value, "fuse#1", "stan#1");
      REQUIRE(r);
      in_process = *r;
    }
    {
      node_fixture f{builtin_services(),
                     {"vision", "opc", "pmp", "robot_io", "grasp", "align"},
                     3,
                     false,
                     cell(5, ctl.address())};
      REQUIRE(f.ask<gripper_state>(f.lookup<grasp_actor>("grasp"),
                                   grasp_atom::value, "fuse#1"));
      auto r = f.ask<align_report>(f.lookup<align_actor>("align"),
                                   align_atom::value, "fuse#1", "stan#1");
      REQUIRE(r);
      over_tcp = *r;
    }
    THEN("the same outcome, corrections and errors") {
      CHECK(over_tcp.inserted == in_process.inserted);
      CHECK(over_tcp.iterations == in_process.iterations);
      CHECK(over_tcp.released.sim_sideways_error_m
            == Approx(in_process.released.sim_sideways_error_m).margin(1e-6));
    }
  }
  GIVEN("robot_io pointed at a controller that is not there") {
    uint16_t dead_port = 0;
    {
      controller_fixture gone{0};
      dead_port = gone.server.port();
    }
    node_fixture f{builtin_services(),
                   {"pmp", "robot_io"},
                   3,
                   false,
                   cell(0, "127.0.0.1:" + std::to_string(dead_port))};
    auto r =
      f.ask<pmp_reply>(f.lookup<pmp_actor>("pmp"), reach_mm(650, 50, 200));
    THEN("connection_lost names the controller; nothing hangs") {
      REQUIRE_FALSE(r);
      CHECK(is(r.error(), errc::connection_lost));
      CHECK_THAT(describe(r.error()),
                 Catch::Contains("127.0.0.1:" + std::to_string(dead_port)));
    }
  }
}

TEST_CASE("a connection that drops mid-trajectory stops the arm there",
          "[io][controller]") {
  controller_fixture ctl{0};
  const Eigen::VectorXd rest = ctl.cell->cell.joints();
  {
    io::controller_client c{"127.0.0.1", ctl.server.port(),
                            std::chrono::milliseconds(2000), test_token};
    REQUIRE(c.robot() == "tx90l");
    REQUIRE(c.call("traj 10").rfind("ok", 0) == 0);
    std::ostringstream pts;
    pts << "pts";
    for (int k = 0; k < 4; ++k) {
      Eigen::VectorXd q = rest;
      q[0] += 0.01 * (k + 1);
      pts << ' ' << 0.1 * k;
      for (int i = 0; i < q.size(); ++i)
        pts << ' ' << q[i];
    }
    CHECK(c.call(pts.str()) == "ok 4");
  } // the client goes away after 4 of 10 points
  // The session ends when the server notices the closed socket; its line
  // is written in pieces: wait for the last.
  for (int i = 0;
       i < 1000 && ctl.log.str().find("stopped there") == std::string::npos;
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK_THAT(ctl.log.str(), Catch::Contains("after point 4 of 10"));
  CHECK(ctl.cell->cell.joints()[0] > rest[0]);
  CHECK(ctl.cell->cell.joints()[0] < rest[0] + 0.04 + 1e-9);
  io::controller_client c{"127.0.0.1", ctl.server.port(),
                          std::chrono::milliseconds(2000), test_token};
  CHECK_THAT(c.call("end"), Catch::StartsWith("err invalid_argument"));
  CHECK_THAT(c.call("launch"), Catch::Contains("unknown command 'launch'"));
  CHECK_THROWS_WITH(io::parse_endpoint("tcp://host"),
                    Catch::Contains("not an endpoint"));
  CHECK(io::base64_decode(io::base64_encode({1, 2, 3, 250, 0}))
        == std::vector<uint8_t>{1, 2, 3, 250, 0});
}

SCENARIO("the iCub grasps with its hand through its own body schema",
         "[actors][acting][icub]") {
  GIVEN("the iCub's table: its PMP, its camera, the fuse in reach") {
    auto icub = [](node_context& c) {
      c.options<pmp_options>().robot = "icub";
      c.options<world_options>().scene = "icub_table";
      c.options<vision_options>().camera = "icub_table";
      c.options<world_options>().seed = 2;
      c.request_timeout = std::chrono::seconds(20);
    };
    node_fixture f{builtin_services(), cell_services, 3, false, icub};
    auto grasp = f.lookup<grasp_actor>("grasp");
    WHEN("the fuse is grasped") {
      auto g = f.ask<gripper_state>(grasp, grasp_atom::value, "fuse#1");
      THEN("the palm reached what vision saw and every finger joint "
           "stopped on the fuse") {
        REQUIRE(g);
        CHECK(g->holding);
        CHECK(g->width_m == Approx(0.005));
        REQUIRE(g->hand_joints_rad.size() == 9);
        const auto closed = io::load_scene("icub_table").hand().closed_rad;
        for (std::size_t k = 0; k < closed.size(); ++k) {
          CHECK(g->hand_joints_rad[k] > 0.9 * closed[k]);
          CHECK(g->hand_joints_rad[k] < closed[k]);
        }
        auto r = f.ask<gripper_state>(grasp, release_atom::value);
        REQUIRE(r);
        CHECK(r->released.outcome == "dropped");
        auto opc = f.lookup<opc_actor>("opc");
        auto s = f.ask<scene>(opc, scene_atom::value);
        REQUIRE(s);
        const object_pose* o = first_of(*s, "fuse");
        REQUIRE(o);
        // On the iCub's table again, 6 cm below its root.
        CHECK(o->X_world_object.p.z == Approx(-0.06).margin(0.002));
      }
    }
  }
}
