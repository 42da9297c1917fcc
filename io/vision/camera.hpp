#pragma once
/// @file
/// A calibrated pinhole RGB-D camera: intrinsics, its pose in the robot's
/// base frame, and the depth noise model of a structured-light sensor
/// (config/cameras/*.json).

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace darwin::io {

struct depth_model {
  double min_m = 0.35, max_m = 1.4; ///< outside: no depth (0)
  double sigma_at_1m_m = 0.0012;    ///< noise grows with z^2
  double disparity_step = 0.125;    ///< sub-pixel disparity quantum
  double baseline_m = 0.075;        ///< projector-camera baseline
  double edge_dropout_m = 0.01;     ///< a jump this large drops pixels
};

struct camera {
  int width = 640, height = 480;
  double fx = 570.3, fy = 570.3, cx = 319.5, cy = 239.5;
  Eigen::Isometry3d base_from_camera = Eigen::Isometry3d::Identity();
  depth_model depth;

  /// Pixel (u, v) of a point in the base frame; false behind the camera.
  bool project(const Eigen::Vector3d& p_base, Eigen::Vector2d& uv) const;
  /// The ray through pixel centre (u, v), in the camera frame (z = 1).
  Eigen::Vector3d ray(double u, double v) const;
  /// The depth quantum at z: a disparity step converted to depth.
  double depth_step(double z) const;
};

/// Reads a camera file; throws std::runtime_error naming the file and the
/// field.
camera load_camera(const std::string& path);
void save_camera(const camera& c, const std::string& path);
/// config/cameras/NAME.json, or a path.
std::string camera_path(const std::string& name_or_path);
/// The camera turned by angle_deg about `axis` through its own centre,
/// then shifted (base frame): what a calibration error or a bumped camera
/// does to its pose.
camera turned_about_centre(const camera& c, const Eigen::Vector3d& axis,
                           double angle_deg, const Eigen::Vector3d& shift_m);

} // namespace darwin::io
