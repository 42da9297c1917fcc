#pragma once
/// @file
/// Where the observer's primitives go (world frame, SI): the push stroke
/// for an object, and where a pick-and-place puts an object down. Pure
/// geometry of the goal's options (io/observer/goal.hpp), tested on its
/// own.

#include <optional>

#include <Eigen/Core>

#include "io/observer/goal.hpp"

namespace darwin::io::observer {

/// A push: the fingertips from `from_m` along the table to `to_m`.
struct stroke {
  Eigen::Vector3d from_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_m = Eigen::Vector3d::Zero();
};

/// The push of `o`: along the options' direction, or towards the task
/// workspace's centre when `o` lies outside it (back into reach); starting
/// behind the object by half its footprint along the stroke plus the
/// clearance, at a height that meets its side. Empty when the direction is
/// zero.
std::optional<stroke> push_stroke(const seen_object& o,
                                  const goal_options& opt);

/// Where a pick-and-place puts `o` down beside target `t`: on the table,
/// place_from_target_m from the target towards where `o` was, farther when
/// their footprints (half diagonals, sizes known) and place_clearance_m
/// need it.
Eigen::Vector3d place_beside(const seen_object& o, const seen_object& t,
                             const goal_options& opt);

} // namespace darwin::io::observer
