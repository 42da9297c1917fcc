#pragma once
/// @file
/// `darwin robot init`: a first robot.json for a URDF, drafted from the
/// chain and from sampled reachable points, with what the user should
/// check before training (docs/robot_json.md, "A new robot").

#include <string>
#include <vector>

#include <Eigen/Core>

namespace darwin::io {

struct robot_draft_options {
  std::string urdf;       ///< the URDF file
  std::string base, tip;  ///< empty: guess_chain's
  std::string name;       ///< empty: the URDF's robot name
  std::string urdf_entry; ///< robot.json's "urdf" (relative to its directory)
  std::size_t samples = 100000; ///< configurations sampled for the boxes
  uint64_t seed = 1;
};

struct robot_draft {
  std::string text; ///< robot.json
  std::string name, base, tip;
  std::vector<std::string> joints;
  double reach_m = 0; ///< the farthest sampled tip from the base
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero(),
                  box_max = Eigen::Vector3d::Zero();
  double margin_m = 0;
  std::vector<int> hidden;
  double range_deg = 0;    ///< sample ranges: rest +- this (within limits)
  double box_coverage = 0; ///< the share of the box's cells they reach
  /// The share of configurations in the sample ranges whose tip falls in
  /// the trusted box (task box and margin): what `generate` keeps.
  double kept_fraction = 0;
  std::vector<std::string> checks; ///< what to check, one line each
};

/// Drafts robot.json. Throws kinematics_error for a URDF that cannot be
/// used, std::runtime_error for a chain init cannot draft (a prismatic
/// joint, no reachable point in front of the robot).
robot_draft draft_robot(const robot_draft_options& o);

} // namespace darwin::io
