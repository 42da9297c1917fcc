#include "actors/world_cli.hpp"

#include <csignal>
#include <filesystem>
#include <iostream>
#include <map>
#include <pthread.h>
#include <random>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "io/robot/controller.hpp"
#include "io/rpc/line_server.hpp"
#include "io/vision/calibrate.hpp"
#include "io/vision/detect.hpp"
#include "io/vision/openni.hpp"
#include "io/vision/render.hpp"

namespace darwin {

namespace {

constexpr const char* usage = R"(usage: darwin world COMMAND [OPTIONS]

  show --scene S [--seed N]
      the objects of scene S (config/scenes/S.json or a path) and their
      poses; seed N != 0 perturbs them as the scene says
  render --scene S --out DIR [--seed N] [--frames K] [--camera C]
         [--no-noise]
      K frames of the scene with seeds N .. N+K-1 as an RGB-D camera sees
      them (config/cameras/C.json, default carmine), stored BOP-like:
      DIR/rgb/NNNNNN.png, DIR/depth/NNNNNN.png (16-bit mm),
      DIR/scene_camera.json, and DIR/depth_vis/NNNNNN.png for people
  snapshot (--scene S [--seed N] | --frames DIR [--index K] [--scene S])
           --out D
      one frame through the vision pipeline: D/detections.png (the colour
      image with boxes, kinds and pose axes), D/depth.png (a colour map)
      and the poses found, printed; recorded frames take the table's
      height from scene S (default 0)
  record --sensor any|URI|FILE.oni --out DIR [--frames K] [--camera C]
      K frames from a real RGB-D sensor (or an OpenNI recording) through
      OpenNI2, stored as render stores them, with camera C's calibration
      (needs a build with -DDARWIN_WITH_OPENNI2=ON)
)";

} // namespace

int controller_sim_main(const std::vector<std::string>& args) {
  std::string scene = "fuse_box", camera = "carmine", host = "127.0.0.1";
  int seed = 0, port = 7300;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const auto& a = args[i];
    if (a == "help" || a == "--help") {
      std::cout << "usage: darwin controller-sim [--scene S] [--seed N] "
                   "[--camera C] [--host H] [--port P]\n"
                   "  serves the darwin-controller line protocol (robot, "
                   "gripper, and the\n  camera as a simulator extension) "
                   "over a simulated cell until SIGINT\n  or SIGTERM; "
                   "--port 0 picks a free port. It prints 'listening on\n"
                   "  HOST:PORT' once it accepts connections. The protocol "
                   "is in\n  io/robot/controller.hpp and the README.\n";
      return 0;
    }
    if (i + 1 >= args.size())
      throw std::invalid_argument("option '" + a + "' needs a value");
    const auto& v = args[++i];
    auto num = [&](const char* what) {
      try {
        std::size_t used = 0;
        int x = std::stoi(v, &used);
        if (used == v.size() && x >= 0)
          return x;
      } catch (const std::exception&) {
      }
      throw std::invalid_argument(std::string(what)
                                  + " must be a number >= 0, "
                                    "not '"
                                  + v + "'");
    };
    if (a == "--scene")
      scene = v;
    else if (a == "--seed")
      seed = num("--seed");
    else if (a == "--camera")
      camera = v;
    else if (a == "--host")
      host = v;
    else if (a == "--port")
      port = num("--port");
    else
      throw std::invalid_argument("unknown option '" + a
                                  + "' (try 'darwin controller-sim help')");
  }
  if (port > 65535)
    throw std::invalid_argument("--port must be at most 65535");
  auto cell = std::make_shared<io::sim_cell>(
    io::sim_cell{io::load_scene(scene, static_cast<unsigned>(seed)),
                 io::load_camera(io::camera_path(camera)),
                 {},
                 0});
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr); // the server thread inherits it
  io::line_server server{
    host, static_cast<uint16_t>(port), [cell] {
      auto s = std::make_shared<io::controller_session>(cell, &std::cerr);
      return [s](const std::string& line) { return s->handle(line); };
    }};
  std::cout << "listening on " << host << ":" << server.port() << " (robot "
            << cell->cell.robot().name << ", scene " << scene << ", seed "
            << seed << ")" << std::endl;
  int sig = 0;
  sigwait(&set, &sig);
  std::cout << "controller-sim: stopped by signal " << sig << std::endl;
  return 0;
}

int world_main(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "help" || args[0] == "--help") {
    std::cout << usage;
    return args.empty() ? 2 : 0;
  }
  std::map<std::string, std::string> o;
  bool noise = true;
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--no-noise") {
      noise = false;
      continue;
    }
    if (args[i].rfind("--", 0) != 0 || i + 1 >= args.size())
      throw std::invalid_argument("unexpected argument '" + args[i]
                                  + "' (try 'darwin world help')");
    o[args[i].substr(2)] = args[i + 1];
    ++i;
  }
  auto number = [&](const std::string& k, int def) {
    if (!o.count(k))
      return def;
    try {
      std::size_t used = 0;
      int v = std::stoi(o[k], &used);
      if (used == o[k].size() && v >= 0)
        return v;
    } catch (const std::exception&) {
    }
    throw std::invalid_argument("--" + k + " must be a number >= 0, not '"
                                + o[k] + "'");
  };
  const int seed = number("seed", 0);
  if (args[0] == "snapshot") {
    if (!o.count("out"))
      throw std::invalid_argument("--out is required");
    io::rgbd_frame f;
    std::map<std::string, io::object_model> models;
    io::detect_options opts;
    if (o.count("frames")) {
      f = io::read_frame(o["frames"], number("index", 0));
      models =
        io::load_object_models(io::config_directory() + "/scenes/objects.json");
    } else if (o.count("scene")) {
      auto w = io::load_scene(o["scene"], static_cast<unsigned>(seed));
      auto cam = io::load_camera(
        io::camera_path(o.count("camera") ? o["camera"] : "carmine"));
      io::render_options opt;
      opt.noise = noise;
      opt.seed = static_cast<unsigned>(seed + 1);
      f = io::render(w, cam, opt);
      models = w.models();
      opts.table_z = w.table_z();
    } else {
      throw std::invalid_argument("snapshot needs --scene or --frames");
    }
    if (o.count("frames") && o.count("scene"))
      opts.table_z = io::load_table(o["scene"]).z_m;
    auto ds = io::detect(f, models, opts);
    const auto out = std::filesystem::path(o["out"]);
    std::filesystem::create_directories(out);
    cv::imwrite((out / "detections.png").string(), io::draw_detections(f, ds));
    cv::imwrite((out / "depth.png").string(), io::depth_picture(f.depth));
    for (const auto& d : ds) {
      const Eigen::Vector3d t = d.pose.translation();
      const double yaw =
        std::atan2(d.pose.linear()(1, 0), d.pose.linear()(0, 0)) * 180 / M_PI;
      if (d.has_pose)
        std::printf("  %-5s at (%.4f %.4f %.4f) m, yaw %.1f deg, confidence "
                    "%.2f, %d px\n",
                    d.kind.c_str(), t.x(), t.y(), t.z(), yaw, d.confidence,
                    d.pixels);
      else
        std::printf("  %-5s seen (%d px) without a pose\n", d.kind.c_str(),
                    d.pixels);
    }
    std::cout << out.string() << ": detections.png depth.png\n";
    return 0;
  }
  if (args[0] == "record") {
    if (!o.count("out") || !o.count("sensor"))
      throw std::invalid_argument("record needs --sensor and --out");
    auto cam = io::load_camera(
      io::camera_path(o.count("camera") ? o["camera"] : "carmine"));
    io::openni_grabber sensor(o["sensor"] == "any" ? "" : o["sensor"],
                              cam.width, cam.height);
    const int frames = std::max(1, number("frames", 1));
    for (int k = 0; k < frames; ++k)
      io::write_frame(o["out"], k, sensor.grab(cam));
    std::cout << o["out"] << ": " << frames << " frame(s) from "
              << sensor.description() << "\n";
    return 0;
  }
  if (!o.count("scene"))
    throw std::invalid_argument("--scene is required");
  if (args[0] == "show") {
    auto w = io::load_scene(o["scene"], static_cast<unsigned>(seed));
    std::cout << "robot " << w.robot().name << "\n";
    for (const auto& x : w.objects()) {
      const Eigen::Vector3d t = x.pose.translation();
      const double yaw =
        std::atan2(x.pose.linear()(1, 0), x.pose.linear()(0, 0)) * 180 / M_PI;
      std::printf("  %-10s %-5s at (%.4f %.4f %.4f) m, yaw %.1f deg\n",
                  x.id.c_str(), x.kind.c_str(), t.x(), t.y(), t.z(), yaw);
    }
    return 0;
  }
  if (args[0] == "render") {
    if (!o.count("out"))
      throw std::invalid_argument("--out is required");
    auto cam = io::load_camera(
      io::camera_path(o.count("camera") ? o["camera"] : "carmine"));
    const int frames = std::max(1, number("frames", 1));
    const auto out = std::filesystem::path(o["out"]);
    std::filesystem::create_directories(out / "depth_vis");
    for (int k = 0; k < frames; ++k) {
      auto w = io::load_scene(o["scene"], static_cast<unsigned>(seed + k));
      io::render_options opt;
      opt.noise = noise;
      opt.seed = static_cast<unsigned>(seed + k + 1);
      auto f = io::render(w, cam, opt);
      io::write_frame(out.string(), k, f);
      char name[16];
      std::snprintf(name, sizeof name, "%06d.png", k);
      cv::imwrite((out / "depth_vis" / name).string(),
                  io::depth_picture(f.depth));
    }
    std::cout << out.string() << ": " << frames << " frame(s)\n";
    return 0;
  }
  throw std::invalid_argument("unknown world command '" + args[0]
                              + "' (try 'darwin world help')");
}

int calibrate_main(const std::vector<std::string>& args) {
  constexpr const char* help = R"(usage: darwin calibrate COMMAND [OPTIONS]

  render --out DIR [--camera C] [--views K] [--noise G]
      K checkerboard views (9x6 inner corners, 25 mm) and one of the board
      lying face up on the table at (0.6, -0.12, 0) m, yaw 17.2 deg, as
      camera C (default carmine) sees them: DIR/view_NN.png, DIR/table.png
  solve --images DIR [--cols 9] [--rows 6] [--square 0.025]
        --table IMG --board X,Y,Z,YAW_DEG --out CAMERA.json
      intrinsics from DIR/view_*.png, the camera's pose in the base frame
      from IMG (the board lying face up at X,Y,Z with YAW_DEG), written as a
      camera file the vision reads; prints the reprojection error
)";
  if (args.empty() || args[0] == "help" || args[0] == "--help") {
    std::cout << help;
    return args.empty() ? 2 : 0;
  }
  std::map<std::string, std::string> o;
  for (std::size_t i = 1; i < args.size(); i += 2) {
    if (args[i].rfind("--", 0) != 0 || i + 1 >= args.size())
      throw std::invalid_argument("unexpected argument '" + args[i]
                                  + "' (try 'darwin calibrate help')");
    o[args[i].substr(2)] = args[i + 1];
  }
  auto need = [&](const std::string& k) {
    if (!o.count(k))
      throw std::invalid_argument("--" + k + " is required");
    return o[k];
  };
  io::checkerboard b;
  b.cols = o.count("cols") ? std::stoi(o["cols"]) : 9;
  b.rows = o.count("rows") ? std::stoi(o["rows"]) : 6;
  b.square_m = o.count("square") ? std::stod(o["square"]) : 0.025;
  auto face_up = [](double x, double y, double z, double yaw_deg) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translation() = Eigen::Vector3d{x, y, z};
    p.linear() =
      (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())
       * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
        .matrix();
    return p;
  };
  namespace fs = std::filesystem;
  if (args[0] == "render") {
    auto cam = io::load_camera(
      io::camera_path(o.count("camera") ? o["camera"] : "carmine"));
    const auto out = fs::path(need("out"));
    fs::create_directories(out);
    const int views = o.count("views") ? std::stoi(o["views"]) : 12;
    const double noise = o.count("noise") ? std::stod(o["noise"]) : 2.0;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> a(-0.35, 0.35), sh(-0.05, 0.05),
      d(0.45, 0.7);
    for (int k = 0; k < views; ++k) {
      Eigen::Isometry3d cb = Eigen::Isometry3d::Identity();
      cb.linear() = (Eigen::AngleAxisd(a(rng), Eigen::Vector3d::UnitZ())
                     * Eigen::AngleAxisd(a(rng), Eigen::Vector3d::UnitY())
                     * Eigen::AngleAxisd(a(rng), Eigen::Vector3d::UnitX()))
                      .matrix();
      cb.translation() = Eigen::Vector3d{sh(rng) - 0.1, sh(rng) - 0.06, d(rng)};
      char name[32];
      std::snprintf(name, sizeof name, "view_%02d.png", k);
      cv::imwrite((out / name).string(),
                  io::render_checkerboard(cam, b, cam.base_from_camera * cb,
                                          noise, static_cast<unsigned>(k + 1)));
    }
    cv::imwrite((out / "table.png").string(),
                io::render_checkerboard(cam, b, face_up(0.6, -0.12, 0, 17.19),
                                        noise, 99));
    std::cout << out.string() << ": " << views << " views and table.png\n";
    return 0;
  }
  if (args[0] == "solve") {
    std::vector<cv::Mat> images;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(need("images")))
      if (e.path().filename().string().rfind("view_", 0) == 0)
        names.push_back(e.path().string());
    std::sort(names.begin(), names.end());
    for (const auto& n : names)
      images.push_back(cv::imread(n, cv::IMREAD_GRAYSCALE));
    auto r = io::calibrate_intrinsics(images, b);
    auto table = cv::imread(need("table"), cv::IMREAD_GRAYSCALE);
    if (table.empty())
      throw std::runtime_error("cannot read '" + o["table"] + "'");
    std::vector<double> v;
    std::stringstream ss(need("board"));
    for (std::string x; std::getline(ss, x, ',');)
      v.push_back(std::stod(x));
    if (v.size() != 4)
      throw std::invalid_argument("--board takes X,Y,Z,YAW_DEG");
    r.cam.base_from_camera = io::locate_camera(r.cam, r.distortion, table, b,
                                               face_up(v[0], v[1], v[2], v[3]));
    io::save_camera(r.cam, need("out"));
    const Eigen::Vector3d t = r.cam.base_from_camera.translation();
    std::printf("%d views, rms %.3f px: fx %.2f fy %.2f cx %.2f cy %.2f, "
                "camera at (%.4f %.4f %.4f) m -> %s\n",
                r.views_used, r.rms_px, r.cam.fx, r.cam.fy, r.cam.cx, r.cam.cy,
                t.x(), t.y(), t.z(), o["out"].c_str());
    return 0;
  }
  throw std::invalid_argument("unknown calibrate command '" + args[0] + "'");
}

} // namespace darwin
