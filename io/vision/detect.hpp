#pragma once
/// @file
/// The vision pipeline without ground truth: the table plane from the
/// depth (PCL RANSAC; it corrects the camera's height and tilt), 2D
/// detection on the colour image (each object kind by its colour,
/// connected components, size checks), then a 6D pose from the depth: the
/// detection's pixels are back-projected into the robot's base frame, the
/// table's points removed, the rest split into Euclidean clusters (PCL;
/// one object each), and per cluster the top face's points give
/// the footprint (centre and yaw, minimum-area rectangle), the object rests
/// on the table, and the hole pattern settles the 180 degree ambiguity of
/// the boxes. Works the same on rendered and on recorded frames.

#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/vision/render.hpp"
#include "io/world/world.hpp"

namespace darwin::io {

struct detection {
  std::string kind;
  cv::Rect box;   ///< in the image
  int pixels = 0; ///< of the colour mask
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(); ///< base frame
  bool has_pose = false;
  double confidence = 0; ///< 0-1: share of the top face's points that fit
  Eigen::Vector2d footprint_m{0, 0}; ///< measured top-face size
  /// The pose is the whole top face's (detect_options::refine_top_face
  /// found all of it); false when only extremes of its points set it.
  bool whole = false;
};

struct detect_options {
  double chroma_tolerance = 0.06; ///< in normalised rgb
  int min_pixels = 20;
  double table_z = 0;        ///< the table plane's height in the base
  double top_band_m = 0.004; ///< points this close to the top face
  /// Measure the table plane in the depth first (PCL RANSAC) and correct
  /// the camera's pose by it: height and tilt errors of the extrinsic
  /// calibration no longer move the poses.
  bool fit_table = true;
  double table_threshold_m = 0.003; ///< RANSAC inlier distance
  int table_stride = 4;             ///< every k-th pixel in u and v
  /// Points of one object chain closer than this (PCL Euclidean
  /// clusters of a colour component's points above the table).
  double cluster_tolerance_m = 0.005;
  double max_tilt_deg = 5; ///< larger corrections are refused
  double max_shift_m = 0.03;
  /// Smaller corrections are within the fit's own noise (measured: about
  /// 0.01 deg and 0.1 mm): the camera file is kept.
  double min_tilt_deg = 0.1;
  double min_shift_m = 0.001;
  /// Centre and yaw of an object resting on the table from its whole top
  /// face (its area-weighted centroid and axis on the plane of the top),
  /// not the extremes of its noisy points: unbiased in oblique views.
  bool refine_top_face = true;
  /// Top-face pixels: within this share of the face's typical brightness.
  double face_brightness = 0.12;
  /// The region is the whole face when its sides and area are the
  /// model's within this share; else the coarse footprint stands.
  double face_size_tolerance = 0.03;
};

/// The table as the depth shows it, and the camera correction it gives.
struct table_estimate {
  bool found = false; ///< a plane holding >= 30 % of the sampled points
  /// Found, within max_tilt_deg and max_shift_m, and more than
  /// min_tilt_deg or min_shift_m.
  bool applied = false;
  int points = 0, inliers = 0;
  double tilt_deg = 0; ///< of the measured plane against the table's
  double height_m = 0; ///< of the measured plane below the camera's centre
  /// Applied on the left of the camera's base_from_camera: a rotation
  /// about the camera's centre then a shift in z.
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
};

/// The table plane of a frame (PCL RANSAC on back-projected pixels, every
/// table_stride-th), and the camera correction that puts it at table_z,
/// level. Throws std::invalid_argument for an empty frame.
table_estimate estimate_table(const rgbd_frame& f,
                              const detect_options& o = {});

/// Detections in one RGB-D frame of objects of the given models. Throws
/// std::invalid_argument for an empty frame or mismatched image sizes.
/// With fit_table, the table is estimated first (reported in *table when
/// given) and the poses are computed with the corrected camera.
std::vector<detection> detect(const rgbd_frame& f,
                              const std::map<std::string, object_model>& models,
                              const detect_options& o = {},
                              table_estimate* table = nullptr);

/// The colour image with each detection's box, kind and pose axes drawn.
cv::Mat draw_detections(const rgbd_frame& f, const std::vector<detection>& ds);

} // namespace darwin::io
