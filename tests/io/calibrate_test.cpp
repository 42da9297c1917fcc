#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "io/vision/calibrate.hpp"

using namespace darwin;

namespace {

// A board held in front of the camera: `dist` m along its axis, tilted.
Eigen::Isometry3d view(const io::camera& cam, double dist, double rx, double ry,
                       double rz, double sx, double sy) {
  Eigen::Isometry3d cam_from_board = Eigen::Isometry3d::Identity();
  cam_from_board.linear() = (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ())
                             * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY())
                             * Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                              .matrix();
  cam_from_board.translation() = Eigen::Vector3d{sx - 0.1, sy - 0.06, dist};
  return cam.base_from_camera * cam_from_board;
}

} // namespace

SCENARIO("calibration recovers a rendered camera", "[io][vision][calibrate]") {
  const auto truth = io::load_camera(io::camera_path("carmine"));
  io::checkerboard b;
  GIVEN("12 noisy views of a 9x6 board and one of it lying on the table") {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> a(-0.35, 0.35), s(-0.05, 0.05),
      d(0.45, 0.7);
    std::vector<cv::Mat> views;
    for (int k = 0; k < 12; ++k)
      views.push_back(io::render_checkerboard(
        truth, b, view(truth, d(rng), a(rng), a(rng), a(rng), s(rng), s(rng)),
        2.0, static_cast<unsigned>(k + 1)));
    Eigen::Isometry3d on_table = Eigen::Isometry3d::Identity();
    on_table.translation() = Eigen::Vector3d{0.6, -0.12, 0.0};
    // Face up: the board's z (into the board) points down into the table.
    on_table.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())
                         * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                          .matrix();
    auto table_view = io::render_checkerboard(truth, b, on_table, 2.0, 99);
    WHEN("the camera is calibrated from them") {
      auto r = io::calibrate_intrinsics(views, b);
      auto pose =
        io::locate_camera(r.cam, r.distortion, table_view, b, on_table);
      THEN("intrinsics and pose match the truth") {
        INFO("rms " << r.rms_px << " px, fx " << r.cam.fx << ", cx " << r.cam.cx
                    << ", views " << r.views_used);
        CHECK(r.views_used >= 10);
        CHECK(r.rms_px < 0.3);
        CHECK(r.cam.fx == Approx(truth.fx).epsilon(0.005));
        CHECK(r.cam.fy == Approx(truth.fy).epsilon(0.005));
        CHECK(std::abs(r.cam.cx - truth.cx) < 2.0);
        CHECK(std::abs(r.cam.cy - truth.cy) < 2.0);
        const double dpos =
          (pose.translation() - truth.base_from_camera.translation()).norm();
        const Eigen::Matrix3d dR =
          pose.linear().transpose() * truth.base_from_camera.linear();
        const double dang =
          std::acos(std::clamp((dR.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
        INFO("camera position error " << dpos * 1e3 << " mm, " << dang
                                      << " deg");
        CHECK(dpos < 0.004);
        CHECK(dang < 0.3);
      }
    }
  }
  GIVEN("images without the board") {
    std::vector<cv::Mat> blank(4, cv::Mat(480, 640, CV_8U, cv::Scalar(128)));
    THEN("calibration says how many views it found") {
      CHECK_THROWS_WITH(io::calibrate_intrinsics(blank, b),
                        Catch::Contains("found in 0 of 4"));
    }
  }
}
