#pragma once
/// @file
/// A robot as darwin knows it (config/robots/NAME/robot.json): its URDF
/// chain, the task workspace, where the body schema is sampled and trusted,
/// the rest posture, the network's shape and the PMP's gains.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/robot/kinematics.hpp"
#include "neural/pmp/pmp.hpp"

namespace darwin::io {

/// The robot's links as bodies for the physics cell (robot.json "bodies";
/// io/world/cell_model.cpp estimates what is not given): one capsule per
/// moving link, from its joint to the next, and its mass.
struct robot_bodies {
  std::vector<double> mass_kg;  ///< one per joint's link; empty: estimated
  std::vector<double> radius_m; ///< capsule radii; empty: estimated
  double base_mass_kg = 0;      ///< the fixed base (counted, never moves)
  std::string source;           ///< where the masses come from
};

struct robot_config {
  std::string name;
  std::string directory; ///< where robot.json lives
  std::string urdf_path;
  serial_chain chain;
  Eigen::Vector3d workspace_min, workspace_max; ///< task box, base frame, m
  double sample_margin_m = 0.05; ///< sampled (and trusted) beyond the box
  Eigen::VectorXd sample_lower, sample_upper; ///< joint ranges, rad
  Eigen::VectorXd rest;                       ///< rest posture, rad
  std::vector<int> hidden;                    ///< hidden layer sizes
  /// The robot's own cell, if robot.json names one ("cell": {"scene",
  /// "camera"}): what a node uses when its scene has another robot.
  std::string cell_scene;
  std::string cell_camera;
  std::string weights_path; ///< shipped model
  neural::pmp_params pmp;
  robot_bodies bodies;

  /// The sampled box: the task box grown by the margin.
  Eigen::Vector3d trusted_min() const {
    return workspace_min.array() - sample_margin_m;
  }
  Eigen::Vector3d trusted_max() const {
    return workspace_max.array() + sample_margin_m;
  }
  bool in_task_workspace(const Eigen::Vector3d& p) const;
  bool in_trusted_workspace(const Eigen::Vector3d& p) const;
};

/// The directory of the shipped configuration: $DARWIN_CONFIG_DIR, else
/// the install prefix's share/darwin/config (that of the running program,
/// then the configured CMAKE_INSTALL_PREFIX), else the source tree's
/// config/. `darwin --version` prints which one is in use.
std::string config_directory();

/// Whether DIR is the source tree's config/ (the only one the shipped
/// models and memories may be rewritten in without naming an output).
bool is_source_config(const std::string& dir);

/// Loads a robot by name ("tx90l": config/robots/tx90l/robot.json) or by the
/// path of its robot.json. Throws std::runtime_error (kinematics_error for
/// URDF problems) naming the file and the field.
robot_config load_robot(const std::string& name_or_path);

/// The body schema's hidden layer sizes for a chain of `joints` joints
/// whose task workspace box has the diagonal `box_diagonal_m`, when
/// robot.json's network gives none (and what robot init drafts): two
/// layers of 64 units up to 7 joints, 96 from 8, grown in proportion to
/// the diagonal beyond 0.75 m (at most twice), in steps of 8. The error in
/// mm of a network of one size grows with the workspace it spans, and the
/// 10-joint iCub stayed above 1 mm at the 6-joint size
/// (docs/body_schema_and_pmp.md, Measured).
std::vector<int> default_hidden(std::size_t joints, double box_diagonal_m);

/// The robots shipped in config/robots, by name.
std::vector<std::string> shipped_robots();

} // namespace darwin::io
