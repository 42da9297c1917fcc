#pragma once
/// @file
/// Pose errors as the BOP benchmark scores them: translation and rotation
/// error, and ADD (ADD-S for symmetric objects) over the model's box
/// corners and face centres, against the object's diameter. For
/// evaluation only: the pipeline never sees the truth.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/vision/detect.hpp"
#include "io/world/world.hpp"

namespace darwin::io {

struct pose_error {
  double translation_m = 0;
  double rotation_deg = 0; ///< symmetric objects: the smaller of the two
  double add_m = 0;        ///< ADD, or ADD-S when symmetric
  double diameter_m = 0;   ///< of the model's box
};

pose_error score_pose(const object_model& m, const Eigen::Isometry3d& estimate,
                      const Eigen::Isometry3d& truth);

/// Each object of the cell against the first posed detection of its kind.
struct object_score {
  std::string id, kind;
  bool found = false;
  pose_error error; ///< when found
};
std::vector<object_score> score_detections(const cell& w,
                                           const std::vector<detection>& ds);

} // namespace darwin::io
