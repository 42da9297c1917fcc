#include <cmath>
#include <filesystem>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include "io/vision/render.hpp"

using namespace darwin;
namespace fs = std::filesystem;

namespace {

struct fixture {
  io::world w = io::load_scene("fuse_box");
  io::camera cam = io::load_camera(io::camera_path("carmine"));

  // Pixel and camera-frame depth of a model point of an object.
  cv::Point pixel(const std::string& id, const Eigen::Vector3d& p,
                  double* z = nullptr) const {
    const Eigen::Vector3d b = w.point(w.object(id), p);
    Eigen::Vector2d uv;
    REQUIRE(cam.project(b, uv));
    if (z != nullptr)
      *z = (cam.base_from_camera.inverse() * b).z();
    return {static_cast<int>(std::lround(uv.x())),
            static_cast<int>(std::lround(uv.y()))};
  }
};

} // namespace

SCENARIO("the cell is rendered as a structured-light camera sees it",
         "[io][vision][render]") {
  fixture f;
  GIVEN("a noise-free rendering") {
    io::render_options o;
    o.noise = false;
    auto frame = io::render(f.w, f.cam, o);
    REQUIRE(frame.colour.size() == cv::Size(640, 480));
    REQUIRE(frame.depth.type() == CV_16UC1);
    THEN("the fuse's top is at its true depth, and red") {
      double z = 0;
      const auto& m = f.w.model("fuse");
      auto px = f.pixel("fuse#1", {0, 0, m.size.z()}, &z);
      CHECK(std::abs(frame.depth.at<uint16_t>(px) - z * 1000) <= 1.0);
      auto bgr = frame.colour.at<cv::Vec3b>(px);
      CHECK(bgr[2] > 2 * bgr[1]);
    }
    THEN("a hole of the stand is a pocket 14 mm deep") {
      double z = 0;
      const auto& m = f.w.model("stan");
      auto top = f.pixel("stan#1", {0.0, -0.03, m.size.z()}, &z);
      auto hole = f.pixel("stan#1", m.holes[0]);
      CHECK(std::abs(frame.depth.at<uint16_t>(top) - z * 1000) <= 1.0);
      CHECK(frame.depth.at<uint16_t>(hole) - frame.depth.at<uint16_t>(top)
            == Approx(14).margin(1.0));
    }
    THEN("the table lies 0.75 m below the camera") {
      CHECK(frame.depth.at<uint16_t>(20, 20) == Approx(750).margin(1.0));
    }
  }
  GIVEN("a noisy rendering") {
    auto frame = io::render(f.w, f.cam);
    THEN("the table's depth is noisy and quantised around the truth") {
      cv::Mat patch = frame.depth(cv::Rect(10, 10, 60, 60));
      cv::Mat valid = patch > 0;
      cv::Scalar mean, sd;
      cv::meanStdDev(patch, mean, sd, valid);
      CHECK(mean[0] == Approx(750).margin(1.0));
      CHECK(sd[0] > 0.3);
      CHECK(sd[0] < 2.0);
    }
    THEN("pixels drop out along the objects' depth edges") {
      const auto& m = f.w.model("stan");
      auto c = f.pixel("stan#1", {0, 0, m.size.z()});
      cv::Rect around(c.x - 70, c.y - 70, 140, 140);
      around &= cv::Rect(0, 0, 640, 480);
      CHECK(cv::countNonZero(frame.depth(around) == 0) > 20);
    }
  }
}

TEST_CASE("frames are stored and read back BOP-like", "[io][vision][render]") {
  fixture f;
  auto frame = io::render(f.w, f.cam);
  auto dir =
    fs::temp_directory_path() / ("darwin_frames_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  io::write_frame(dir.string(), 3, frame);
  CHECK(fs::exists(dir / "rgb" / "000003.png"));
  CHECK(fs::exists(dir / "depth" / "000003.png"));
  auto back = io::read_frame(dir.string(), 3);
  CHECK(cv::norm(back.colour, frame.colour, cv::NORM_INF) == 0);
  CHECK(cv::norm(back.depth, frame.depth, cv::NORM_INF) == 0);
  CHECK(back.cam.fx == Approx(f.cam.fx));
  CHECK(back.cam.base_from_camera.isApprox(f.cam.base_from_camera, 1e-9));
  CHECK_THROWS_WITH(io::read_frame(dir.string(), 4),
                    Catch::Contains("000004.png"));
  fs::remove_all(dir);
  io::save_camera(f.cam, (dir.string() + "_cam.json"));
  auto cam = io::load_camera(dir.string() + "_cam.json");
  fs::remove(dir.string() + "_cam.json");
  CHECK(cam.base_from_camera.isApprox(f.cam.base_from_camera, 1e-9));
  CHECK(cam.fx == f.cam.fx);
  CHECK_THROWS_WITH(io::load_camera("/nonexistent/cam.json"),
                    Catch::Contains("/nonexistent/cam.json"));
}
