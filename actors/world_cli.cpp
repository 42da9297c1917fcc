#include "actors/world_cli.hpp"

#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "io/vision/detect.hpp"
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
  snapshot (--scene S [--seed N] | --frames DIR [--index K]) --out D
      one frame through the vision pipeline: D/detections.png (the colour
      image with boxes, kinds and pose axes), D/depth.png (a colour map)
      and the poses found, printed
)";

} // namespace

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
    } else {
      throw std::invalid_argument("snapshot needs --scene or --frames");
    }
    auto ds = io::detect(f, models);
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

} // namespace darwin
