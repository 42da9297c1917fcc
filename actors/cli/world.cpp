/// @file
/// `darwin world ...`: the simulated cell on the command line: its objects,
/// RGB-D frames of it, one frame through the vision pipeline, and frames
/// from a real sensor (no CAF here).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>

#include "actors/cli/cli.hpp"
#include "io/robot/robot_config.hpp"
#include "io/vision/detect.hpp"
#include "io/vision/openni.hpp"
#include "io/vision/render.hpp"

namespace darwin::cli {

namespace {

namespace fs = std::filesystem;

struct world_flags {
  std::string scene, out, camera = "carmine", frames_dir, sensor = "any";
  unsigned seed = 0;
  int frames = 1;
  int index = 0;
  bool no_noise = false;
};

double yaw_deg(const Eigen::Isometry3d& p) {
  return std::atan2(p.linear()(1, 0), p.linear()(0, 0)) * 180 / M_PI;
}

int show(const world_flags& o) {
  auto w = io::load_scene(o.scene, o.seed);
  std::cout << "robot " << w.robot().name << "\n";
  for (const auto& x : w.objects()) {
    const Eigen::Vector3d t = x.pose.translation();
    std::printf("  %-10s %-5s at (%.4f %.4f %.4f) m, yaw %.1f deg\n",
                x.id.c_str(), x.kind.c_str(), t.x(), t.y(), t.z(),
                yaw_deg(x.pose));
  }
  return 0;
}

int render(const world_flags& o) {
  auto cam = io::load_camera(io::camera_path(o.camera));
  const auto out = fs::path(o.out);
  fs::create_directories(out / "depth_vis");
  for (int k = 0; k < o.frames; ++k) {
    auto w = io::load_scene(o.scene, o.seed + static_cast<unsigned>(k));
    io::render_options opt;
    opt.noise = !o.no_noise;
    opt.seed = o.seed + static_cast<unsigned>(k) + 1;
    auto f = io::render(w, cam, opt);
    io::write_frame(out.string(), k, f);
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", k);
    cv::imwrite((out / "depth_vis" / name).string(),
                io::depth_picture(f.depth));
  }
  std::cout << out.string() << ": " << o.frames << " frame(s)\n";
  return 0;
}

int snapshot(const world_flags& o) {
  io::rgbd_frame f;
  std::map<std::string, io::object_model> models;
  io::detect_options opts;
  if (!o.frames_dir.empty()) {
    f = io::read_frame(o.frames_dir, o.index);
    models =
      io::load_object_models(io::config_directory() + "/scenes/objects.json");
    if (!o.scene.empty())
      opts.table_z = io::load_table(o.scene).z_m;
  } else if (!o.scene.empty()) {
    auto w = io::load_scene(o.scene, o.seed);
    auto cam = io::load_camera(io::camera_path(o.camera));
    io::render_options opt;
    opt.noise = !o.no_noise;
    opt.seed = o.seed + 1;
    f = io::render(w, cam, opt);
    models = w.models();
    opts.table_z = w.table_z();
  } else {
    throw usage_error("snapshot needs --scene or --frames");
  }
  auto ds = io::detect(f, models, opts);
  const auto out = fs::path(o.out);
  fs::create_directories(out);
  cv::imwrite((out / "detections.png").string(), io::draw_detections(f, ds));
  cv::imwrite((out / "depth.png").string(), io::depth_picture(f.depth));
  for (const auto& d : ds) {
    const Eigen::Vector3d t = d.pose.translation();
    if (d.has_pose)
      std::printf("  %-5s at (%.4f %.4f %.4f) m, yaw %.1f deg, confidence "
                  "%.2f, %d px\n",
                  d.kind.c_str(), t.x(), t.y(), t.z(), yaw_deg(d.pose),
                  d.confidence, d.pixels);
    else
      std::printf("  %-5s seen (%d px) without a pose\n", d.kind.c_str(),
                  d.pixels);
  }
  std::cout << out.string() << ": detections.png depth.png\n";
  return 0;
}

int record(const world_flags& o) {
  auto cam = io::load_camera(io::camera_path(o.camera));
  io::openni_grabber sensor(o.sensor == "any" ? "" : o.sensor, cam.width,
                            cam.height);
  for (int k = 0; k < o.frames; ++k)
    io::write_frame(o.out, k, sensor.grab(cam));
  std::cout << o.out << ": " << o.frames << " frame(s) from "
            << sensor.description() << "\n";
  return 0;
}

} // namespace

void add_world(CLI::App& app, action& act) {
  auto o = std::make_shared<world_flags>();
  auto* world = app.add_subcommand(
    "world", "The simulated cell: its objects, RGB-D frames of it, the "
             "vision pipeline on one frame, a real sensor's frames.");
  world->require_subcommand(1);
  auto set = [&act, o](CLI::App* c, int (*f)(const world_flags&)) {
    c->callback([&act, o, f] { act = [o, f] { return f(*o); }; });
  };
  // The shipped scenes, as config/scenes holds them.
  std::string scenes;
  {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(
           io::config_directory() + "/scenes", ec))
      if (e.path().extension() == ".json" && e.path().stem() != "objects")
        names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
    for (const auto& n : names)
      scenes += (scenes.empty() ? "" : ", ") + n;
  }
  const std::string scene_help =
    "a scene in config/scenes (" + scenes + ") or a path";
  const char* seed_help = "perturb the scene as it says (0: as written)";
  const char* camera_help = "a camera in config/cameras";

  auto* c = world->add_subcommand("show", "The objects of a scene and their "
                                          "poses.");
  c->add_option("--scene", o->scene, scene_help)->required();
  c->add_option("--seed", o->seed, seed_help)->capture_default_str();
  set(c, show);

  c = world->add_subcommand(
    "render", "K frames of the scene with seeds N .. N+K-1 as an RGB-D camera "
              "sees them, stored BOP-like: DIR/rgb/NNNNNN.png, "
              "DIR/depth/NNNNNN.png (16-bit mm), DIR/scene_camera.json, and "
              "DIR/depth_vis/NNNNNN.png for people.");
  c->add_option("--scene", o->scene, scene_help)->required();
  c->add_option("--out", o->out, "the directory DIR")->required();
  c->add_option("--seed", o->seed, seed_help)->capture_default_str();
  c->add_option("--frames", o->frames, "how many frames K")
    ->check(CLI::Range(1, 100000))
    ->capture_default_str();
  c->add_option("--camera", o->camera, camera_help)->capture_default_str();
  c->add_flag("--no-noise", o->no_noise,
              "without the structured-light depth faults");
  set(c, render);

  c = world->add_subcommand(
    "snapshot", "One frame through the vision pipeline: D/detections.png "
                "(boxes, kinds and pose axes), D/depth.png and the poses "
                "found; recorded frames take the table's height from "
                "--scene.");
  c->add_option("--scene", o->scene, scene_help);
  c->add_option("--frames", o->frames_dir,
                "a directory of recorded frames instead of rendering");
  c->add_option("--index", o->index, "which recorded frame")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  c->add_option("--seed", o->seed, seed_help)->capture_default_str();
  c->add_option("--camera", o->camera, camera_help)->capture_default_str();
  c->add_flag("--no-noise", o->no_noise,
              "without the structured-light depth faults");
  c->add_option("--out", o->out, "the directory D")->required();
  set(c, snapshot);

  c = world->add_subcommand(
    "record", "Frames from a real RGB-D sensor (or an OpenNI recording) "
              "through OpenNI2, stored as render stores them (needs a build "
              "with -DDARWIN_WITH_OPENNI2=ON).");
  c->add_option("--sensor", o->sensor, "any, a device URI or a .oni file")
    ->required();
  c->add_option("--out", o->out, "the directory")->required();
  c->add_option("--frames", o->frames, "how many")
    ->check(CLI::Range(1, 100000))
    ->capture_default_str();
  c->add_option("--camera", o->camera, "the calibration to store with them")
    ->capture_default_str();
  set(c, record);
}

} // namespace darwin::cli
