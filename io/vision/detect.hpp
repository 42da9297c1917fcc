#pragma once
/// @file
/// The vision pipeline without ground truth: 2D detection on the colour
/// image (each object kind by its colour, connected components, size
/// checks), then a 6D pose from the depth: the detection's pixels are
/// back-projected into the robot's base frame, the top face's points give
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
};

struct detect_options {
  double chroma_tolerance = 0.06; ///< in normalised rgb
  int min_pixels = 20;
  double table_z = 0;        ///< the table plane's height in the base
  double top_band_m = 0.004; ///< points this close to the top face
};

/// Detections in one RGB-D frame of objects of the given models. Throws
/// std::invalid_argument for an empty frame or mismatched image sizes.
std::vector<detection> detect(const rgbd_frame& f,
                              const std::map<std::string, object_model>& models,
                              const detect_options& o = {});

/// The colour image with each detection's box, kind and pose axes drawn.
cv::Mat draw_detections(const rgbd_frame& f, const std::vector<detection>& ds);

} // namespace darwin::io
