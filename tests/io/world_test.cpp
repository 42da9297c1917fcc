#include <algorithm>
#include <cmath>
#include <fstream>

#include <catch2/catch.hpp>

#include "io/robot/robot_config.hpp"
#include "io/world/world.hpp"

using namespace darwin;

namespace {

io::world cell() {
  return io::load_scene("fuse_box");
}

// A free fuse whose grasp point is at the tool point, upright.
void fuse_at_tool(io::world& w, const std::string& id) {
  const auto& m = w.model("fuse");
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = w.tool().translation() - m.grasp;
  w.add_object(id, "fuse", p);
}

// A stand whose hole `k` is `below` m under the held fuse's tip, moved
// sideways by `side` (x) and tilted by `tilt_deg` about x.
void stand_under(io::world& w, const std::string& id, const std::string& fuse,
                 double below, double side, double tilt_deg = 0, int k = 0) {
  const auto& m = w.model("stan");
  const Eigen::Vector3d tip = w.object(fuse).pose.translation();
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() =
    Eigen::AngleAxisd(tilt_deg * M_PI / 180, Eigen::Vector3d::UnitX()).matrix();
  p.translation() = tip - Eigen::Vector3d{side, 0, below}
                    - p.linear() * m.holes[static_cast<std::size_t>(k)];
  w.add_object(id, "stan", p);
}

} // namespace

TEST_CASE("a scene loads, and a seed perturbs it reproducibly", "[io][world]") {
  auto w = cell();
  CHECK(w.robot().name == "tx90l");
  REQUIRE(w.objects().size() == 2);
  CHECK(w.object("fuse#1").pose.translation().isApprox(
    Eigen::Vector3d{0.60, 0.15, 0.0}));
  auto a = io::load_scene("fuse_box", 5), b = io::load_scene("fuse_box", 5),
       c = io::load_scene("fuse_box", 6);
  const Eigen::Vector3d pa = a.object("stan#1").pose.translation();
  CHECK(pa.isApprox(b.object("stan#1").pose.translation()));
  CHECK_FALSE(pa.isApprox(c.object("stan#1").pose.translation()));
  CHECK(std::abs(pa.x() - 0.72) <= 0.03);
  CHECK(std::abs(pa.y() + 0.10) <= 0.03);
  CHECK_THROWS_WITH(io::load_scene("/nonexistent/scene.json"),
                    Catch::Contains("/nonexistent/scene.json"));
}

SCENARIO("the gripper holds what it closes on and carries it", "[io][world]") {
  auto w = cell();
  GIVEN("a fuse at the tool point") {
    fuse_at_tool(w, "fuse#2");
    WHEN("the gripper closes") {
      auto g = w.close_gripper();
      THEN("it holds the fuse: opening its width, current up") {
        CHECK(g.holding);
        CHECK(g.object == "fuse#2");
        CHECK(g.opening_m == Approx(0.005));
        CHECK(g.current_a > 0.5);
      }
      AND_WHEN("the arm moves") {
        Eigen::VectorXd q = w.joints();
        q[0] += 0.2;
        w.set_joints(q);
        THEN("the fuse moves with the tool") {
          const auto& f = w.object("fuse#2");
          CHECK((f.pose * w.model("fuse").grasp - w.tool().translation()).norm()
                < 1e-9);
          CHECK_THROWS_AS(w.push("fuse#2", {0.01, 0}), io::world_error);
        }
      }
    }
  }
  GIVEN("nothing at the tool point") {
    WHEN("the gripper closes") {
      auto g = w.close_gripper();
      THEN("the grasp is empty: fingers shut, little current") {
        CHECK_FALSE(g.holding);
        CHECK(g.opening_m == 0);
        CHECK(g.current_a < 0.1);
        CHECK(w.open_gripper().what == io::release_outcome::kind::nothing);
      }
    }
  }
}

SCENARIO("a fuse goes in only inside the hole's clearance, aligned",
         "[io][world]") {
  auto w = cell();
  fuse_at_tool(w, "fuse#2");
  REQUIRE(w.close_gripper().holding);
  WHEN("it is released 5 mm above a hole, 1.5 mm off its axis") {
    stand_under(w, "stan#2", "fuse#2", 0.005, 0.0015);
    auto r = w.open_gripper();
    THEN("it is inserted into that hole and sits on its axis") {
      CHECK(r.what == io::release_outcome::kind::inserted);
      CHECK(r.holder == "stan#2");
      CHECK(r.hole == 0);
      CHECK(r.sideways_error_m == Approx(0.0015).margin(1e-9));
      const auto& f = w.object("fuse#2");
      CHECK(f.held_by == "stan#2");
      const auto& s = w.object("stan#2");
      const Eigen::Vector3d entry = s.pose * w.model("stan").holes[0];
      CHECK((f.pose.translation() - entry).head<2>().norm() < 1e-9);
      AND_THEN("pushing the stand carries the fuse; the fuse alone cannot "
               "be pushed") {
        const Eigen::Vector3d before = f.pose.translation();
        w.push("stan#2", {0.02, -0.01});
        CHECK((w.object("fuse#2").pose.translation() - before)
                .isApprox(Eigen::Vector3d{0.02, -0.01, 0}));
        CHECK_THROWS_WITH(w.push("fuse#2", {0.01, 0}),
                          Catch::Contains("inserted in 'stan#2'"));
      }
    }
  }
  WHEN("it is released 3 mm off the hole's axis") {
    stand_under(w, "stan#2", "fuse#2", 0.005, 0.003);
    auto r = w.open_gripper();
    THEN("it drops onto the table, and the miss is measured") {
      CHECK(r.what == io::release_outcome::kind::dropped);
      CHECK(r.sideways_error_m == Approx(0.003).margin(1e-9));
      CHECK(w.object("fuse#2").pose.translation().z() == 0);
      CHECK(w.object("fuse#2").held_by.empty());
    }
  }
  WHEN("it is released above the hole but tilted 10 degrees") {
    stand_under(w, "stan#2", "fuse#2", 0.005, 0, 10);
    auto r = w.open_gripper();
    THEN("it does not go in") {
      CHECK(r.what == io::release_outcome::kind::dropped);
      CHECK(r.angle_rad * 180 / M_PI == Approx(10).margin(1e-6));
    }
  }
  WHEN("it is released 3 cm above the hole") {
    stand_under(w, "stan#2", "fuse#2", 0.03, 0);
    THEN("it is too high to be guided in") {
      CHECK(w.open_gripper().what == io::release_outcome::kind::dropped);
    }
  }
}

TEST_CASE("the cell names what it refuses", "[io][world]") {
  auto w = cell();
  CHECK_THROWS_WITH(
    w.add_object("fuse#1", "fuse", Eigen::Isometry3d::Identity()),
    Catch::Contains("already in the cell"));
  CHECK_THROWS_WITH(w.add_object("x", "cube", Eigen::Isometry3d::Identity()),
                    Catch::Contains("no object model 'cube'"));
  CHECK_THROWS_WITH(w.object("nothing"), Catch::Contains("no object"));
  Eigen::VectorXd q = w.joints();
  q[1] = 10;
  CHECK_THROWS_WITH(w.set_joints(q), Catch::Contains("URDF limits"));
  CHECK_THROWS_WITH(w.set_joints(Eigen::VectorXd::Zero(2)),
                    Catch::Contains("6 joints"));
}

SCENARIO("the iCub's hand closes all its finger joints on what it grasps",
         "[io][world][icub]") {
  GIVEN("the iCub at its table, a fuse at the palm") {
    auto w = io::load_scene("icub_table");
    REQUIRE(w.robot().name == "icub");
    REQUIRE(w.hand().kind == "icub_hand");
    REQUIRE(w.table_z() == Approx(-0.06));
    CHECK(io::load_table("icub_table").z_m == Approx(-0.06));
    const auto& closed = w.hand().closed_rad;
    REQUIRE(closed.size() == 9);
    WHEN("the hand closes on nothing") {
      auto g = w.close_gripper();
      THEN("every finger joint reaches its closed angle, a trickle current") {
        CHECK_FALSE(g.holding);
        REQUIRE(g.joints_rad.size() == 9);
        for (std::size_t k = 0; k < 9; ++k)
          CHECK(g.joints_rad[k] == Approx(closed[k]));
        CHECK(g.current_a == Approx(w.hand().empty_current_a));
        CHECK(g.opening_m == Approx(0));
      }
    }
    WHEN("it closes on the fuse and lets go") {
      fuse_at_tool(w, "fuse#9");
      auto g = w.close_gripper();
      THEN("the fingers stop on the fuse's 5 mm, the current rises") {
        REQUIRE(g.holding);
        CHECK(g.object == "fuse#9");
        const double closure = 1 - 0.005 / w.hand().max_opening_m;
        for (std::size_t k = 0; k < 9; ++k)
          CHECK(g.joints_rad[k] == Approx(closure * closed[k]));
        CHECK(g.current_a == Approx(w.hand().holding_current_a));
        auto r = w.open_gripper();
        CHECK(r.what == io::release_outcome::kind::dropped);
        // It lands on this cell's table, 6 cm below the iCub's root.
        CHECK(w.object("fuse#9").pose.translation().z() == Approx(-0.06));
        auto open = w.gripper();
        for (double a : open.joints_rad)
          CHECK(a == Approx(0));
      }
    }
  }
  GIVEN("the industrial cell") {
    THEN("its two-finger gripper has no finger joints to report") {
      auto w = cell();
      CHECK(w.hand().kind == "two_finger");
      CHECK(w.close_gripper().joints_rad.empty());
      CHECK(w.table_z() == 0);
    }
  }
}

TEST_CASE("a scene's hand and table are checked", "[io][world]") {
  const auto dir = std::string(DARWIN_SOURCE_DIR) + "/config/scenes/";
  auto scene_with = [&](const std::string& gripper, const std::string& table) {
    const std::string path = "/tmp/darwin_world_test_scene.json";
    std::ofstream(path) << R"({"robot": "icub", "models": ")" << dir
                        << R"(objects.json", "gripper": )" << gripper
                        << R"(, "table": )" << table << R"(, "objects": []})";
    return path;
  };
  CHECK_THROWS_WITH(io::load_scene(scene_with(R"({"kind": "claw"})", "{}")),
                    Catch::Contains("gripper kind 'claw'"));
  CHECK_THROWS_WITH(
    io::load_scene(scene_with(
      R"({"kind": "icub_hand", "joints": ["a", "b"], "closed_deg": [1]})",
      "{}")),
    Catch::Contains("2 finger joints but 1 closed angles"));
  CHECK_THROWS_WITH(
    io::load_scene(scene_with(R"({"kind": "icub_hand"})",
                              R"({"min_xy_m": [0, 0], "max_xy_m": [-1, 1]})")),
    Catch::Contains("max_xy_m must exceed"));
}

TEST_CASE("objects leave the cell and new ones are put on the table",
          "[io][world]") {
  auto w = io::load_scene("fuse_box");
  w.remove_object("fuse#1");
  CHECK_THROWS_WITH(w.object("fuse#1"), "no object 'fuse#1' in the cell");
  CHECK_THROWS_WITH(w.remove_object("fuse#1"),
                    "no object 'fuse#1' in the cell");
  // Put back: the first free id, on the table, turned as asked.
  const auto id = w.put_object("fuse", 0.60, 0.15, 30 * io::deg);
  CHECK(id == "fuse#1");
  const auto& f = w.object(id);
  CHECK(f.pose.translation().isApprox(Eigen::Vector3d{0.60, 0.15, 0.0}));
  CHECK(std::atan2(f.pose.linear()(1, 0), f.pose.linear()(0, 0))
        == Approx(30 * io::deg));
  CHECK(w.put_object("fuse", 0.60, 0.30, 0) == "fuse#2");
  CHECK_THROWS_WITH(w.put_object("fuse", 0.602, 0.15, 0),
                    Catch::StartsWith("put fuse: the place meets 'fuse#1'"));
  CHECK_THROWS_WITH(w.put_object("fuse", 3.0, 0.0, 0),
                    Catch::Contains("is off the table"));
  CHECK_THROWS_WITH(w.put_object("bolt", 0.6, 0.0, 0),
                    "no object model 'bolt'");
  CHECK_THROWS_WITH(w.put_object("fuse", std::nan(""), 0.0, 0),
                    Catch::Contains("finite"));
}

TEST_CASE("faults: objects missing from the start, and grasps that slip "
          "with a seeded probability",
          "[io][world][faults]") {
  SECTION("missing objects are taken out, an unknown one is refused") {
    auto w = io::load_scene("fuse_box");
    w.set_faults({{"fuse#1"}, 0, 1, {}});
    CHECK_THROWS_WITH(w.object("fuse#1"), "no object 'fuse#1' in the cell");
    CHECK_THROWS_WITH(w.set_faults({{"bolt#1"}, 0, 1, {}}),
                      "no object 'bolt#1' in the cell");
    CHECK_THROWS_WITH(w.set_faults({{}, 1.5, 1, {}}),
                      Catch::Contains("probability from 0 to 1"));
  }
  SECTION("an object moved just beyond the task workspace, by the seed") {
    auto where = [](uint32_t seed) {
      auto w = io::load_scene("fuse_box");
      const Eigen::Vector3d before = w.object("fuse#1").pose.translation();
      w.set_faults({{}, 0, seed, {"fuse#1"}});
      const Eigen::Vector3d after = w.object("fuse#1").pose.translation();
      CHECK(after.y() == Approx(before.y()));
      return after.x();
    };
    const double x = where(1);
    const double edge = io::load_robot("tx90l").workspace_max.x();
    CHECK(x > edge + 0.005);
    CHECK(x < edge + 0.025);
    CHECK(where(1) == x);
    CHECK(where(2) != x);
    auto w = io::load_scene("fuse_box");
    CHECK_THROWS_WITH(w.set_faults({{}, 0, 1, {"bolt#1"}}),
                      "no object 'bolt#1' in the cell");
  }
  SECTION("half of the grasps slip, the same ones for the same seed") {
    auto grasps = [](uint32_t seed) {
      auto w = cell();
      w.set_faults({{}, 0.5, seed, {}});
      std::string held;
      for (int i = 0; i < 40; ++i) {
        fuse_at_tool(w, "fuse#2");
        const auto g = w.close_gripper();
        held += g.holding ? 'H' : '.';
        w.open_gripper(); // a held one drops under the tool
        w.remove_object("fuse#2");
      }
      return std::make_pair(held, w.slips());
    };
    const auto [a, slips] = grasps(3);
    CHECK(a == grasps(3).first);
    CHECK(a != grasps(4).first);
    CHECK(slips == std::count(a.begin(), a.end(), '.'));
    CHECK(slips >= 10);
    CHECK(slips <= 30);
  }
  SECTION("no slip by default") {
    auto w = cell();
    fuse_at_tool(w, "fuse#2");
    CHECK(w.close_gripper().holding);
    CHECK(w.slips() == 0);
  }
}
