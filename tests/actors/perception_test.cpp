#include <filesystem>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/services.hpp"
#include "actors/world.hpp"
#include "io/vision/render.hpp"

using namespace darwin;
using darwin::test::node_fixture;
namespace fs = std::filesystem;

namespace {

const object_pose* of_class(const scene& s, const std::string& c) {
  for (const auto& o : s.objects)
    if (o.object_class == c)
      return &o;
  return nullptr;
}

double distance_to(const object_pose& o, const Eigen::Vector3d& p) {
  return (Eigen::Vector3d{o.X_world_object.p.x, o.X_world_object.p.y,
                          o.X_world_object.p.z}
          - p)
    .norm();
}

} // namespace

SCENARIO("the OPC knows what is where, from the camera's pixels",
         "[actors][perception]") {
  GIVEN("a node with the world, vision and the OPC on scene fuse_box, seed 3") {
    node_fixture f{
      builtin_services(),
      {"world", "vision", "opc"},
      3,
      false,
      [](node_context& c) { c.options<world_options>().seed = 3; }};
    auto opc = f.lookup<opc_actor>("opc");
    // The truth, for judging only: the services never read it.
    auto truth = io::load_scene("fuse_box", 3);
    WHEN("the OPC is asked for the scene") {
      auto s = f.ask<scene>(opc, scene_atom::value);
      REQUIRE(s);
      THEN("it reports both objects where they are, as new") {
        REQUIRE(s->objects.size() == 2);
        const auto* fuse = of_class(*s, "fuse");
        const auto* stan = of_class(*s, "stan");
        REQUIRE(fuse != nullptr);
        REQUIRE(stan != nullptr);
        CHECK(fuse->object_id == "fuse#1");
        CHECK(distance_to(*fuse, truth.object("fuse#1").pose.translation())
              < 0.002);
        CHECK(distance_to(*stan, truth.object("stan#1").pose.translation())
              < 0.002);
        CHECK(
          s->events
          == std::vector<std::string>{"appeared fuse#1", "appeared stan#1"});
      }
      AND_WHEN("it looks again at an unchanged cell") {
        auto again = f.ask<scene>(opc, scene_atom::value);
        REQUIRE(again);
        THEN("nothing appeared, moved or vanished") {
          CHECK(again->events.empty());
          CHECK(again->objects.size() == 2);
        }
      }
      AND_WHEN("the objects are moved (another perturbation)") {
        auto world = f.lookup<world_actor>("world");
        REQUIRE(f.ask<uint32_t>(world, load_atom::value,
                                std::string{"fuse_box"}, uint32_t{8}));
        auto moved = f.ask<scene>(opc, scene_atom::value);
        REQUIRE(moved);
        THEN("the OPC says which moved, keeping their ids") {
          REQUIRE_FALSE(moved->events.empty());
          bool any_moved = false;
          for (const auto& e : moved->events)
            any_moved = any_moved || e.rfind("moved ", 0) == 0;
          CHECK(any_moved);
        }
      }
    }
    WHEN("a scene is loaded, looked at twice, and loaded again") {
      auto world = f.lookup<world_actor>("world");
      auto grab_after_load = [&](bool load) {
        if (load)
          REQUIRE(f.ask<uint32_t>(world, load_atom::value,
                                  std::string{"fuse_box"}, uint32_t{8}));
        auto img = f.ask<rgbd_image>(world, grab_atom::value);
        REQUIRE(img);
        return img->depth;
      };
      const auto first = grab_after_load(true);
      const auto second = grab_after_load(false);
      const auto again = grab_after_load(true);
      THEN("each frame has its own noise, and a loaded scene's frames "
           "count from 0 again: the same noise") {
        CHECK(first != second);
        CHECK(first == again);
      }
    }
    WHEN("a scene that does not exist is loaded") {
      auto world = f.lookup<world_actor>("world");
      auto r = f.ask<uint32_t>(world, load_atom::value,
                               std::string{"no_such_scene"}, uint32_t{0});
      THEN("the world says so") {
        REQUIRE_FALSE(r);
        CHECK(is(r.error(), errc::not_found));
        CHECK_THAT(describe(r.error()), Catch::Contains("no_such_scene"));
      }
    }
  }
}

SCENARIO("vision reads recorded frames as it reads rendered ones",
         "[actors][perception]") {
  auto dir = fs::temp_directory_path()
             / ("darwin_recorded_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  auto cell = io::load_scene("fuse_box", 5);
  io::write_frame(
    dir.string(), 0,
    io::render(cell, io::load_camera(io::camera_path("carmine"))));
  GIVEN("a node whose vision reads that directory, with no world") {
    node_fixture f{
      builtin_services(), {"vision"}, 3, false, [&](node_context& c) {
        c.options<vision_options>().source = dir.string();
      }};
    auto v = f.lookup<vision_actor>("vision");
    auto poses = f.ask<std::vector<object_pose>>(v, detect_atom::value);
    THEN("it finds the recorded objects") {
      REQUIRE(poses);
      CHECK(poses->size() == 2);
    }
  }
  GIVEN("a node whose vision wants the world, with none") {
    node_fixture f{builtin_services(), {"vision"}};
    auto v = f.lookup<vision_actor>("vision");
    auto poses = f.ask<std::vector<object_pose>>(v, detect_atom::value);
    THEN("it fails, naming the world service") {
      REQUIRE_FALSE(poses);
      CHECK_THAT(describe(poses.error()), Catch::Contains("world"));
    }
  }
  fs::remove_all(dir);
  auto ctx = std::make_shared<node_context>();
  ctx->options<vision_options>().source = "/nonexistent/frames";
  CHECK_THROWS_WITH(vision_descriptor().factory(ctx),
                    Catch::Contains("/nonexistent/frames"));
}
