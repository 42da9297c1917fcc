/// @file
/// `darwin calibrate ...`: camera intrinsics and pose from checkerboard
/// images (rendered here, or taken with a real camera).

#include "io/vision/calibrate.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "actors/cli/cli.hpp"
#include "io/vision/render.hpp"

namespace darwin::cli {

namespace {

namespace fs = std::filesystem;

struct calibrate_flags {
  std::string out, camera = "carmine", images, table;
  int views = 12;
  double noise = 2.0;
  io::checkerboard board{9, 6, 0.025};
  std::vector<double> board_pose; ///< X,Y,Z,YAW_DEG
};

/// A board lying face up on the table at (x, y, z), turned by yaw.
Eigen::Isometry3d face_up(double x, double y, double z, double yaw_deg) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d{x, y, z};
  p.linear() =
    (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())
     * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
      .matrix();
  return p;
}

int render(const calibrate_flags& o) {
  auto cam = io::load_camera(io::camera_path(o.camera));
  const auto out = fs::path(o.out);
  fs::create_directories(out);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> a(-0.35, 0.35), sh(-0.05, 0.05),
    d(0.45, 0.7);
  for (int k = 0; k < o.views; ++k) {
    Eigen::Isometry3d cb = Eigen::Isometry3d::Identity();
    cb.linear() = (Eigen::AngleAxisd(a(rng), Eigen::Vector3d::UnitZ())
                   * Eigen::AngleAxisd(a(rng), Eigen::Vector3d::UnitY())
                   * Eigen::AngleAxisd(a(rng), Eigen::Vector3d::UnitX()))
                    .matrix();
    cb.translation() = Eigen::Vector3d{sh(rng) - 0.1, sh(rng) - 0.06, d(rng)};
    char name[32];
    std::snprintf(name, sizeof name, "view_%02d.png", k);
    cv::imwrite((out / name).string(),
                io::render_checkerboard(cam, o.board, cam.base_from_camera * cb,
                                        o.noise, static_cast<unsigned>(k + 1)));
  }
  cv::imwrite((out / "table.png").string(),
              io::render_checkerboard(
                cam, o.board, face_up(0.6, -0.12, 0, 17.19), o.noise, 99));
  std::cout << out.string() << ": " << o.views << " views and table.png\n";
  return 0;
}

int solve(const calibrate_flags& o) {
  std::vector<cv::Mat> images;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(o.images))
    if (e.path().filename().string().rfind("view_", 0) == 0)
      names.push_back(e.path().string());
  std::sort(names.begin(), names.end());
  for (const auto& n : names)
    images.push_back(cv::imread(n, cv::IMREAD_GRAYSCALE));
  auto r = io::calibrate_intrinsics(images, o.board);
  auto table = cv::imread(o.table, cv::IMREAD_GRAYSCALE);
  if (table.empty())
    throw std::runtime_error("cannot read '" + o.table + "'");
  const auto& v = o.board_pose;
  r.cam.base_from_camera = io::locate_camera(
    r.cam, r.distortion, table, o.board, face_up(v[0], v[1], v[2], v[3]));
  io::save_camera(r.cam, o.out);
  const Eigen::Vector3d t = r.cam.base_from_camera.translation();
  std::printf("%d views, rms %.3f px: fx %.2f fy %.2f cx %.2f cy %.2f, "
              "camera at (%.4f %.4f %.4f) m -> %s\n",
              r.views_used, r.rms_px, r.cam.fx, r.cam.fy, r.cam.cx, r.cam.cy,
              t.x(), t.y(), t.z(), o.out.c_str());
  return 0;
}

} // namespace

void add_calibrate(CLI::App& app, action& act) {
  auto o = std::make_shared<calibrate_flags>();
  auto* cal = app.add_subcommand(
    "calibrate", "Camera intrinsics and pose from checkerboard images.");
  cal->require_subcommand(1);
  auto set = [&act, o](CLI::App* c, int (*f)(const calibrate_flags&)) {
    c->callback([&act, o, f] { act = [o, f] { return f(*o); }; });
  };
  auto board = [o](CLI::App* c) {
    c->add_option("--cols", o->board.cols, "inner corners per row")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
    c->add_option("--rows", o->board.rows, "inner corners per column")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
    c->add_option("--square", o->board.square_m, "square side in metres")
      ->check(CLI::Range(1e-4, 1.0))
      ->capture_default_str();
  };

  auto* c = cal->add_subcommand(
    "render", "K checkerboard views and one of the board lying face up on "
              "the table at (0.6, -0.12, 0) m, yaw 17.2 deg, as the camera "
              "sees them: DIR/view_NN.png, DIR/table.png.");
  c->add_option("--out", o->out, "the directory DIR")->required();
  c->add_option("--camera", o->camera, "a camera in config/cameras")
    ->capture_default_str();
  c->add_option("--views", o->views, "how many views K")
    ->check(CLI::Range(1, 1000))
    ->capture_default_str();
  c->add_option("--noise", o->noise, "pixel noise, grey levels")
    ->check(CLI::Range(0.0, 100.0))
    ->capture_default_str();
  board(c);
  set(c, render);

  c = cal->add_subcommand(
    "solve", "Intrinsics from DIR/view_*.png, the camera's pose in the base "
             "frame from the table image, written as a camera file the "
             "vision reads; prints the reprojection error.");
  c->add_option("--images", o->images, "the directory of view_*.png")
    ->required()
    ->check(CLI::ExistingDirectory);
  c->add_option("--table", o->table, "the image of the board on the table")
    ->required();
  c->add_option("--board", o->board_pose,
                "where the board lies: X,Y,Z (m),YAW (deg)")
    ->required()
    ->delimiter(',')
    ->expected(4);
  c->add_option("--out", o->out, "the camera file to write")->required();
  board(c);
  set(c, solve);
}

} // namespace darwin::cli
