// The backends behind robot_io and vision (io/robot/robot_backend.hpp,
// io/vision/frame_source.hpp), and the OPC's matching of sightings.
#include <filesystem>

#include <catch2/catch.hpp>

#include "io/robot/grasp_plan.hpp"
#include "io/robot/robot_backend.hpp"
#include "io/vision/frame_source.hpp"
#include "io/vision/match_objects.hpp"

using namespace darwin;

namespace {

io::sighting at(std::string id, std::string cls, double x, double y) {
  return {std::move(id), std::move(cls), Eigen::Vector3d{x, y, 0}};
}

} // namespace

TEST_CASE("the OPC's matching keeps ids, reports moves, appearances and "
          "losses",
          "[io][opc]") {
  std::map<std::string, int> counters;
  SECTION("a first look names every object CLASS#N") {
    auto m = io::match_objects(
      {}, {at("", "fuse", 0, 0), at("", "stan", 1, 0), at("", "fuse", 0.5, 0)},
      counters);
    CHECK(m.ids == std::vector<std::string>{"fuse#1", "stan#1", "fuse#2"});
    CHECK(m.events
          == std::vector<std::string>{"appeared fuse#1", "appeared stan#1",
                                      "appeared fuse#2"});
  }
  SECTION("within 5 mm nothing moved; within 5 cm the same object moved") {
    std::vector<io::sighting> known{at("fuse#1", "fuse", 0, 0),
                                    at("fuse#2", "fuse", 0.3, 0)};
    auto m = io::match_objects(
      known, {at("", "fuse", 0.32, 0), at("", "fuse", 0.004, 0)}, counters);
    CHECK(m.ids == std::vector<std::string>{"fuse#2", "fuse#1"});
    CHECK(m.events == std::vector<std::string>{"moved fuse#2 20.0 mm"});
  }
  SECTION("a carried object keeps its id however far it went") {
    counters["fuse"] = 1;
    auto m = io::match_objects({at("fuse#1", "fuse", 0, 0)},
                               {at("", "fuse", 0.4, 0.3)}, counters);
    CHECK(m.ids == std::vector<std::string>{"fuse#1"});
    CHECK(m.events == std::vector<std::string>{"moved fuse#1 500.0 mm"});
  }
  SECTION("an object that vanished takes its id back when one of its class "
          "is seen again, once") {
    counters["fuse"] = 1;
    std::vector<io::sighting> lost;
    // Hidden by the pads while carried: it vanishes.
    auto hidden =
      io::match_objects({at("fuse#1", "fuse", 0, 0)}, {}, counters, {}, &lost);
    CHECK(hidden.events == std::vector<std::string>{"vanished fuse#1"});
    REQUIRE(lost.size() == 1);
    // Seen again in the stand, 0.5 m on: the same fuse.
    auto again =
      io::match_objects({}, {at("", "fuse", 0.3, 0.4)}, counters, {}, &lost);
    CHECK(again.ids == std::vector<std::string>{"fuse#1"});
    CHECK(again.events
          == std::vector<std::string>{
            "reappeared fuse#1 500.0 mm from where it vanished"});
    CHECK(lost.empty());
    // A second fuse is a new one.
    auto second = io::match_objects(
      {at("fuse#1", "fuse", 0.3, 0.4)},
      {at("", "fuse", 0.3, 0.4), at("", "fuse", 0, 0)}, counters, {}, &lost);
    CHECK(second.ids == std::vector<std::string>{"fuse#1", "fuse#2"});
    // Without a lost list (the default) a vanished id is never reused.
    auto plain = io::match_objects({}, {at("", "fuse", 0, 0)}, counters);
    CHECK(plain.ids == std::vector<std::string>{"fuse#3"});
  }
  SECTION("classes never mix; the unmatched vanish") {
    counters["fuse"] = 1;
    auto m = io::match_objects({at("fuse#1", "fuse", 0, 0)},
                               {at("", "stan", 0, 0)}, counters);
    CHECK(m.ids == std::vector<std::string>{"stan#1"});
    CHECK(m.events
          == std::vector<std::string>{"appeared stan#1", "vanished fuse#1"});
  }
}

TEST_CASE("darwin.vision.source names one of four frame sources",
          "[io][vision][backend]") {
  using k = io::frame_source_spec::kind;
  CHECK(io::parse_frame_source("world").what == k::world);
  auto tcp = io::parse_frame_source("tcp://127.0.0.1:7000");
  CHECK(tcp.what == k::controller);
  CHECK(tcp.where == "127.0.0.1:7000");
  CHECK(io::parse_frame_source("openni").what == k::openni);
  CHECK(io::parse_frame_source("openni:take.oni").where == "take.oni");
  CHECK(io::parse_frame_source("frames/take1").what == k::recorded);
  CHECK_THROWS_WITH(io::parse_frame_source(""),
                    Catch::Contains("darwin.vision.source is empty"));
  CHECK_THROWS_WITH(io::parse_frame_source("tcp://nohost"),
                    Catch::Contains("darwin.vision.source 'tcp://nohost'"));
  auto cam = io::load_camera(io::camera_path("carmine"));
  CHECK(io::open_frame_source(io::parse_frame_source("world"), cam,
                              std::chrono::milliseconds(100))
        == nullptr);
  CHECK_THROWS_WITH(
    io::open_frame_source(io::parse_frame_source("/no/such/take"), cam,
                          std::chrono::milliseconds(100)),
    Catch::Contains("no rgb/ in it"));
}

TEST_CASE("recorded frames play in a loop, the simulated camera counts its "
          "frames",
          "[io][vision][backend]") {
  auto w = io::load_scene("fuse_box");
  auto cam = io::load_camera(io::camera_path("carmine"));
  io::sim_camera sim{w, cam, 4};
  auto a = sim.grab();
  CHECK(sim.frames() == 5);
  CHECK(a.colour.cols == cam.width);
  auto dir = std::filesystem::temp_directory_path() / "darwin_backends_test";
  std::filesystem::remove_all(dir);
  io::write_frame(dir.string(), 0, a);
  io::write_frame(dir.string(), 1, sim.grab());
  auto rec = io::open_recorded_frames(dir.string());
  CHECK(rec->describe().find("(2)") != std::string::npos);
  auto f0 = rec->grab();
  rec->grab();
  auto f2 = rec->grab(); // frame 0 again
  CHECK(cv::norm(f0.depth, f2.depth, cv::NORM_INF) == 0);
  CHECK(cv::norm(f0.depth, a.depth, cv::NORM_INF) == 0);
  std::filesystem::remove_all(dir / "rgb" / "000001.png");
  std::filesystem::remove_all(dir / "rgb" / "000000.png");
  CHECK_THROWS_WITH(io::open_recorded_frames(dir.string()),
                    Catch::Contains("no frames in"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("the in-process robot backend moves the cell's arm and grips",
          "[io][robot][backend]") {
  auto w = io::load_scene("fuse_box");
  auto arm = io::open_sim_robot(w);
  CHECK(arm->describe()
        == "the simulated cell (" + w.robot().name + ", kinematic)");
  const Eigen::VectorXd q0 = arm->state();
  Eigen::VectorXd q1 = q0;
  q1[0] += 0.1;
  io::timed_trajectory tr;
  tr.t = {0.0, 1.0, 2.0};
  tr.q = {q0, 0.5 * (q0 + q1), q1};
  double track = -1;
  auto q = arm->run(tr, &track);
  CHECK((q - q1).norm() < 1e-3);
  CHECK(track >= 0);
  CHECK((arm->stop() - q).norm() == 0);
  auto g = arm->grip(true);
  CHECK_FALSE(g.reading.holding); // nothing between the fingers
  CHECK(arm->grip(false).released.what == io::release_outcome::kind::nothing);
  io::timed_trajectory bad = tr;
  bad.q[2][0] = 1e3; // far beyond the joint's limit
  CHECK_THROWS_AS(arm->run(bad, nullptr), io::robot_error);
}

TEST_CASE("a grasp is six steps: open, over, down, close, lift, check",
          "[io][robot][grasp]") {
  using k = io::grasp_step::kind;
  const Eigen::Vector3d at{0.6, 0.15, 0.02};
  auto steps = io::plan_grasp("fuse#1", at);
  REQUIRE(steps.size() == 6);
  std::vector<k> kinds;
  for (const auto& s : steps)
    kinds.push_back(s.what);
  CHECK(
    kinds
    == std::vector<k>{k::open, k::move, k::move, k::close, k::move, k::check});
  CHECK((steps[1].tcp_m - (at + Eigen::Vector3d{0, 0, 0.05})).norm() < 1e-12);
  CHECK((steps[2].tcp_m - at).norm() < 1e-12);
  CHECK((steps[4].tcp_m - (at + Eigen::Vector3d{0, 0, 0.08})).norm() < 1e-12);
  CHECK(steps[1].text == "over fuse#1");
  CHECK(steps[3].text == "empty grasp of fuse#1");
  CHECK(steps[5].text == "fuse#1 was lost while lifting");
  io::grasp_options o;
  o.approach_m = 0.1;
  CHECK(io::plan_grasp("x", at, o)[1].tcp_m.z() == Approx(0.12));
  // With the object's yaw, the moves after the first turn the fingers
  // across its thin side.
  CHECK_FALSE(steps[2].closing_yaw);
  auto turned = io::plan_grasp("fuse#1", at, {}, 0.3);
  CHECK_FALSE(turned[1].closing_yaw);
  REQUIRE(turned[2].closing_yaw);
  CHECK(*turned[2].closing_yaw == Approx(0.3 + M_PI / 2));
  CHECK(turned[4].closing_yaw == turned[2].closing_yaw);
}

TEST_CASE("the wrist turns the fingers to a yaw, within its limits",
          "[io][robot][grasp]") {
  const auto r = io::load_robot("tx90l");
  // The rest posture points the tool down.
  const Eigen::VectorXd q = r.rest;
  for (double yaw : {0.0, 0.7, -1.2, 2.5}) {
    const auto w = io::wrist_for_closing(r, q, yaw);
    REQUIRE(w);
    Eigen::VectorXd t = q;
    t[r.pmp.wrist_joint] = *w;
    INFO("yaw " << yaw);
    CHECK(std::abs(std::remainder(io::closing_yaw(r, t) - yaw, M_PI)) < 1e-9);
    // The nearer of the two turns.
    CHECK(std::abs(*w - q[r.pmp.wrist_joint]) <= M_PI / 2 + 1e-9);
  }
  // A flange that does not point down: no turn about the vertical.
  Eigen::VectorXd side = q;
  side[4] = 0;
  CHECK_FALSE(io::wrist_for_closing(r, side, 0.5));
}
