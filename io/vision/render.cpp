#include "io/vision/render.hpp"

#include <cmath>
#include <filesystem>
#include <random>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/files/atomic_file.hpp"

namespace darwin::io {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

struct hit {
  double t = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal{0, 0, 1}; ///< base frame
  Eigen::Vector3d colour{0, 0, 0};
};

// Ray o + t d against an object's box (object frame: footprint centred at
// the origin, z from 0 to size.z), holes as pockets in the top face.
void against_box(const world& w, const world_object& obj,
                 const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 const render_options& opt, hit& best) {
  const auto& m = w.model(obj.kind);
  const Eigen::Isometry3d inv = obj.pose.inverse();
  const Eigen::Vector3d ol = inv * o, dl = inv.linear() * d;
  const Eigen::Vector3d lo{-m.size.x() / 2, -m.size.y() / 2, 0},
    hi{m.size.x() / 2, m.size.y() / 2, m.size.z()};
  double t0 = 0, t1 = best.t;
  int axis = -1;
  double sign = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dl[a]) < 1e-12) {
      if (ol[a] < lo[a] || ol[a] > hi[a])
        return;
      continue;
    }
    double ta = (lo[a] - ol[a]) / dl[a], tb = (hi[a] - ol[a]) / dl[a];
    double s = -1;
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1;
    }
    if (ta > t0) {
      t0 = ta;
      axis = a;
      sign = s;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1)
      return;
  }
  if (axis < 0 || t0 >= best.t)
    return;
  Eigen::Vector3d nl = Eigen::Vector3d::Zero();
  nl[axis] = sign;
  Eigen::Vector3d colour = m.colour;
  double t = t0;
  if (axis == 2 && sign > 0) {
    // The top face: is the ray in a hole's mouth? Then it sees the pocket.
    const Eigen::Vector3d p = ol + t0 * dl;
    for (const auto& h : m.holes)
      if (std::abs(p.x() - h.x()) <= opt.hole_half_x
          && std::abs(p.y() - h.y()) <= opt.hole_half_y
          && std::abs(dl.z()) > 1e-12) {
        t = (h.z() - opt.hole_depth - ol.z()) / dl.z();
        colour = m.colour * 0.25;
        break;
      }
  }
  best.t = t;
  best.normal = obj.pose.linear() * nl;
  best.colour = colour;
}

} // namespace

cv::Mat sense_depth(const cv::Mat& z, const camera& c,
                    const render_options& opt, std::mt19937& rng) {
  std::normal_distribution<double> gauss(0, 1);
  std::uniform_real_distribution<double> uni(0, 1);
  cv::Mat depth(c.height, c.width, CV_16UC1, cv::Scalar(0));
  const auto& dm = c.depth;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      double zt = z.at<double>(v, u);
      if (zt < dm.min_m || zt > dm.max_m)
        continue;
      if (opt.noise) {
        bool edge = false;
        for (auto [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= c.width || vv >= c.height)
            continue;
          const double zn = z.at<double>(vv, uu);
          edge = edge || zn == 0 || std::abs(zn - zt) > dm.edge_dropout_m;
        }
        if ((edge && uni(rng) < 0.5) || uni(rng) < 0.002)
          continue;
        zt += dm.sigma_at_1m_m * zt * zt * gauss(rng);
        const double step = c.depth_step(zt);
        zt = std::round(zt / step) * step;
      }
      depth.at<uint16_t>(v, u) =
        static_cast<uint16_t>(std::lround(zt * 1000.0));
    }
  return depth;
}

rgbd_frame render(const world& w, const camera& c, const render_options& opt) {
  rgbd_frame f;
  f.cam = c;
  f.colour = cv::Mat(c.height, c.width, CV_8UC3, cv::Scalar::all(0));
  cv::Mat z(c.height, c.width, CV_64F, cv::Scalar(0));
  const Eigen::Vector3d o = c.base_from_camera.translation();
  const Eigen::Matrix3d R = c.base_from_camera.linear();
  const Eigen::Vector3d light = Eigen::Vector3d{0.3, 0.2, 1.0}.normalized();
  std::mt19937 rng(opt.seed);
  std::normal_distribution<double> gauss(0, 1);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      // t along d is the depth (the camera-frame z of d is 1).
      const Eigen::Vector3d d = R * c.ray(u, v);
      hit best;
      if (d.z() < -1e-12) {
        const auto& table = w.table();
        const double t = (table.z_m - o.z()) / d.z();
        const Eigen::Vector3d p = o + t * d;
        if (p.x() >= table.min_xy.x() && p.x() <= table.max_xy.x()
            && p.y() >= table.min_xy.y() && p.y() <= table.max_xy.y()) {
          best.t = t;
          best.normal = Eigen::Vector3d::UnitZ();
          best.colour = opt.table_colour;
        }
      }
      for (const auto& obj : w.objects())
        against_box(w, obj, o, d, opt, best);
      if (!std::isfinite(best.t))
        continue;
      const double shade = 0.35 + 0.65 * std::max(0.0, best.normal.dot(light));
      Eigen::Vector3d rgb = best.colour * shade;
      if (opt.noise)
        for (int k = 0; k < 3; ++k)
          rgb[k] += opt.colour_noise * gauss(rng);
      auto& px = f.colour.at<cv::Vec3b>(v, u);
      for (int k = 0; k < 3; ++k)
        px[2 - k] = cv::saturate_cast<uchar>(rgb[k]);
      z.at<double>(v, u) = best.t;
    }
  f.depth = sense_depth(z, c, opt, rng);
  return f;
}

namespace {

std::string frame_name(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d.png", index);
  return buf;
}

void write_png(const std::string& path, const cv::Mat& img) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", img, bytes))
    throw std::runtime_error("cannot encode '" + path + "'");
  write_file_atomically(
    path, std::string_view(reinterpret_cast<const char*>(bytes.data()),
                           bytes.size()));
}

} // namespace

void write_picture(const std::string& dir, int index, const cv::Mat& img) {
  fs::create_directories(dir);
  write_png((fs::path(dir) / frame_name(index)).string(), img);
}

void write_frame(const std::string& dir, int index, const rgbd_frame& f) {
  fs::create_directories(fs::path(dir) / "rgb");
  fs::create_directories(fs::path(dir) / "depth");
  write_png((fs::path(dir) / "rgb" / frame_name(index)).string(), f.colour);
  write_png((fs::path(dir) / "depth" / frame_name(index)).string(), f.depth);
  const auto cam_path = (fs::path(dir) / "scene_camera.json").string();
  json all = json::object();
  if (fs::exists(cam_path))
    all = json::parse(read_file(cam_path));
  const Eigen::Isometry3d w2c = f.cam.base_from_camera.inverse();
  std::vector<double> Rm, t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      Rm.push_back(w2c.linear()(i, j));
    t.push_back(w2c.translation()[i] * 1000.0);
  }
  all[std::to_string(index)] = {
    {"cam_K",
     {f.cam.fx, 0.0, f.cam.cx, 0.0, f.cam.fy, f.cam.cy, 0.0, 0.0, 1.0}},
    {"depth_scale", 1.0},
    {"width", f.cam.width},
    {"height", f.cam.height},
    {"cam_R_w2c", Rm},
    {"cam_t_w2c", t}};
  write_file_atomically(cam_path, all.dump(1) + "\n");
}

rgbd_frame read_frame(const std::string& dir, int index) {
  rgbd_frame f;
  const auto rgb = (fs::path(dir) / "rgb" / frame_name(index)).string();
  const auto dep = (fs::path(dir) / "depth" / frame_name(index)).string();
  if (!fs::exists(rgb))
    throw std::runtime_error("no colour frame '" + rgb + "'");
  if (!fs::exists(dep))
    throw std::runtime_error("no depth frame '" + dep + "'");
  f.colour = cv::imread(rgb, cv::IMREAD_COLOR);
  if (f.colour.empty())
    throw std::runtime_error("cannot read colour frame '" + rgb + "'");
  f.depth = cv::imread(dep, cv::IMREAD_ANYDEPTH);
  if (f.depth.empty() || f.depth.type() != CV_16UC1)
    throw std::runtime_error("'" + dep + "' is not a 16-bit depth image in mm");
  if (f.depth.size() != f.colour.size())
    throw std::runtime_error("'" + dep + "' and '" + rgb + "' differ in size");
  const auto cam_path = (fs::path(dir) / "scene_camera.json").string();
  try {
    auto all = json::parse(read_file(cam_path));
    const auto& c = all.at(std::to_string(index));
    auto K = c.at("cam_K").get<std::vector<double>>();
    auto Rm = c.at("cam_R_w2c").get<std::vector<double>>();
    auto t = c.at("cam_t_w2c").get<std::vector<double>>();
    if (K.size() != 9 || Rm.size() != 9 || t.size() != 3)
      throw std::invalid_argument("cam_K, cam_R_w2c, cam_t_w2c have 9, 9, 3 "
                                  "numbers");
    const double scale = c.value("depth_scale", 1.0);
    if (scale != 1.0)
      f.depth.convertTo(f.depth, CV_16UC1, scale);
    f.cam.width = f.colour.cols;
    f.cam.height = f.colour.rows;
    f.cam.fx = K[0];
    f.cam.cx = K[2];
    f.cam.fy = K[4];
    f.cam.cy = K[5];
    Eigen::Isometry3d w2c = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        w2c.linear()(i, j) = Rm[static_cast<std::size_t>(3 * i + j)];
      w2c.translation()[i] = t[static_cast<std::size_t>(i)] / 1000.0;
    }
    f.cam.base_from_camera = w2c.inverse();
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + cam_path + "', frame "
                             + std::to_string(index) + ": " + e.what());
  }
  return f;
}

cv::Mat depth_picture(const cv::Mat& depth_mm) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth_mm, &lo, &hi, nullptr, nullptr, depth_mm > 0);
  cv::Mat scaled;
  depth_mm.convertTo(scaled, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0,
                     hi > lo ? -lo * 255.0 / (hi - lo) : 0);
  cv::Mat out;
  cv::applyColorMap(scaled, out, cv::COLORMAP_JET);
  out.setTo(cv::Scalar::all(0), depth_mm == 0);
  return out;
}

} // namespace darwin::io
