#include "io/vision/camera.hpp"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/files/atomic_file.hpp"
#include "io/robot/robot_config.hpp"
#include "io/units.hpp"

namespace darwin::io {

using json = nlohmann::json;

namespace {}

bool camera::project(const Eigen::Vector3d& p_base, Eigen::Vector2d& uv) const {
  const Eigen::Vector3d p = base_from_camera.inverse() * p_base;
  if (p.z() <= 1e-9)
    return false;
  uv = {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  return true;
}

Eigen::Vector3d camera::ray(double u, double v) const {
  return {(u - cx) / fx, (v - cy) / fy, 1.0};
}

double camera::depth_step(double z) const {
  // z = f b / d: one disparity quantum at depth z is z^2 q / (f b).
  return z * z * depth.disparity_step / (fx * depth.baseline_m);
}

camera load_camera(const std::string& path) {
  camera c;
  try {
    auto d = json::parse(read_file(path));
    c.width = d.at("width").get<int>();
    c.height = d.at("height").get<int>();
    c.fx = d.at("fx").get<double>();
    c.fy = d.at("fy").get<double>();
    c.cx = d.at("cx").get<double>();
    c.cy = d.at("cy").get<double>();
    auto p = d.at("position_m").get<std::vector<double>>();
    auto r = d.at("rpy_deg").get<std::vector<double>>();
    if (p.size() != 3 || r.size() != 3)
      throw std::invalid_argument("position_m and rpy_deg take 3 numbers");
    c.base_from_camera = Eigen::Isometry3d::Identity();
    c.base_from_camera.translation() = Eigen::Vector3d{p[0], p[1], p[2]};
    c.base_from_camera.linear() =
      (Eigen::AngleAxisd(r[2] * deg, Eigen::Vector3d::UnitZ())
       * Eigen::AngleAxisd(r[1] * deg, Eigen::Vector3d::UnitY())
       * Eigen::AngleAxisd(r[0] * deg, Eigen::Vector3d::UnitX()))
        .matrix();
    if (d.contains("depth")) {
      const auto& z = d.at("depth");
      c.depth.min_m = z.value("min_m", c.depth.min_m);
      c.depth.max_m = z.value("max_m", c.depth.max_m);
      c.depth.sigma_at_1m_m = z.value("sigma_at_1m_m", c.depth.sigma_at_1m_m);
      c.depth.disparity_step =
        z.value("disparity_step", c.depth.disparity_step);
      c.depth.baseline_m = z.value("baseline_m", c.depth.baseline_m);
      c.depth.edge_dropout_m =
        z.value("edge_dropout_m", c.depth.edge_dropout_m);
    }
    if (c.width <= 0 || c.height <= 0 || c.fx <= 0 || c.fy <= 0)
      throw std::invalid_argument("image size and focal lengths must be "
                                  "positive");
  } catch (const json::exception& e) {
    throw std::runtime_error("camera '" + path + "': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("camera '" + path + "': " + e.what());
  }
  return c;
}

void save_camera(const camera& c, const std::string& path) {
  const Eigen::Matrix3d R = c.base_from_camera.linear();
  // Rz(yaw) Ry(pitch) Rx(roll).
  const Eigen::Vector3d ypr = R.eulerAngles(2, 1, 0) / deg;
  const Eigen::Vector3d t = c.base_from_camera.translation();
  json d{{"width", c.width},
         {"height", c.height},
         {"fx", c.fx},
         {"fy", c.fy},
         {"cx", c.cx},
         {"cy", c.cy},
         {"position_m", {t.x(), t.y(), t.z()}},
         {"rpy_deg", {ypr[2], ypr[1], ypr[0]}},
         {"depth",
          {{"min_m", c.depth.min_m},
           {"max_m", c.depth.max_m},
           {"sigma_at_1m_m", c.depth.sigma_at_1m_m},
           {"disparity_step", c.depth.disparity_step},
           {"baseline_m", c.depth.baseline_m},
           {"edge_dropout_m", c.depth.edge_dropout_m}}}};
  write_file_atomically(path, d.dump(1) + "\n");
}

std::string camera_path(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos
      || name_or_path.find(".json") != std::string::npos)
    return name_or_path;
  return config_directory() + "/cameras/" + name_or_path + ".json";
}

camera turned_about_centre(const camera& c, const Eigen::Vector3d& axis,
                           double angle_deg, const Eigen::Vector3d& shift_m) {
  const Eigen::Vector3d C = c.base_from_camera.translation();
  Eigen::Isometry3d err = Eigen::Isometry3d::Identity();
  err.linear() =
    Eigen::AngleAxisd(angle_deg * M_PI / 180, axis.normalized()).matrix();
  err.translation() = C - err.linear() * C + shift_m;
  camera out = c;
  out.base_from_camera = err * c.base_from_camera;
  return out;
}

} // namespace darwin::io
