#pragma once
/// @file
/// A part held in the fingers, seen by the cell's camera: only some of its
/// faces show (the pads and the palm hide the rest), so the table-top
/// pipeline (io/vision/detect.hpp), which reads an object's footprint from
/// its top face, places it millimetres off. Here the part's box, of the
/// model's size at the orientation the robot holds it in, is fitted to the
/// pixels of its colour near where the body model puts it: each side face
/// turned to the camera pins the box along its normal (the median of the
/// points on it); along an axis whose face is seen edge-on, the faces
/// across it show the part's length, whose middle pins it; the lowest
/// points pin its bottom (the top face, from a camera above it). For align's
/// closed loop in the physics cell (docs/physics.md).

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "io/vision/render.hpp"
#include "io/world/world.hpp"

namespace darwin::io {

struct held_part_estimate {
  bool found = false;
  /// The part's frame (the centre of its bottom face), base frame.
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  int points = 0;      ///< of its colour, near the prediction
  int face_axes = 0;   ///< side faces that pinned it (0-2)
  int extent_axes = 0; ///< axes pinned by the length the faces across show
  /// The pads' pixels, and whether they pinned the part across the fingers.
  int grip_points = 0;
  bool grip_found = false;
  std::string why; ///< when not found
};

/// A two-finger gripper's pads around the held part (io::pad_geometry),
/// in the part's frame: they squeeze it across (its y), so their middle
/// is its middle there. Vision pins that middle from the pads, which show
/// many more pixels than the part's thin side between them.
struct grip_view {
  double across_m = 0; ///< the pads' outer extent across; 0: no pads
  double along_m = 0;  ///< the pads' width along the part (its x)
  double low_m = 0;    ///< the pads' lowest point above the part's tip
  double high_m = 0;   ///< and their highest
  double grey = 0.2;   ///< their colour
};

struct held_part_options {
  double search_m = 0.03;         ///< around the predicted box
  double chroma_tolerance = 0.06; ///< as detect's
  double face_band_m = 0.0015;    ///< points this close to a face's extreme
  int min_points = 8;
  int min_grip_points = 30; ///< of the pads
  /// A camera higher above the part than this (deg) sees its top, not its
  /// sides: the bottom is the top face less the part's height.
  double overhead_deg = 65;
};

/// The held part of model `m` whose orientation is `R` (base frame) and
/// whose frame the body model puts at `predicted_tip`; across the fingers
/// from the pads of `grip` when they show (else from the part's faces).
held_part_estimate locate_held_part(const rgbd_frame& f, const object_model& m,
                                    const Eigen::Matrix3d& R,
                                    const Eigen::Vector3d& predicted_tip,
                                    const held_part_options& o = {},
                                    const grip_view& grip = {});

} // namespace darwin::io
