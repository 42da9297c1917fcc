#pragma once
/// @file
/// A grasp (the manual's Grasp module) as a list of steps, run one after the
/// other by grasp's step runner (actors/grasp.cpp): open, over the object,
/// down to its grasp point, close (holding, or an empty grasp), lift, check
/// it is still held. Pure, so the plan is tested alone.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/robot/robot_config.hpp"

namespace darwin::io {

struct grasp_step {
  enum class kind {
    open,  ///< open the gripper
    move,  ///< an executed tool-down reach putting the tool point at tcp_m
    close, ///< close; fail with `text` unless something is held
    check, ///< read the gripper; fail with `text` unless something is held
  };
  kind what = kind::open;
  Eigen::Vector3d tcp_m = Eigen::Vector3d::Zero();
  std::string
    text; ///< move: what for ("over fuse#1"); close, check: the failure
  /// move: the fingers turned (by the wrist, once the arm's joints over the
  /// object are known) to close along this yaw (base frame, rad; mod pi).
  std::optional<double> closing_yaw;
};

struct grasp_options {
  double approach_m = 0.05; ///< above the grasp point before descending
  double lift_m = 0.08;     ///< lifted after closing
};

/// The steps grasping object `id` whose grasp point is `at_m` (world) and
/// whose yaw is `yaw_rad` (given: the fingers close across its thin side,
/// its y; the moves after the first turn them).
std::vector<grasp_step> plan_grasp(const std::string& id,
                                   const Eigen::Vector3d& at_m,
                                   const grasp_options& o = {},
                                   std::optional<double> yaw_rad = {});

/// The fingers' closing direction (the flange's y) at joints `q`, as a yaw
/// in the base frame, rad.
double closing_yaw(const robot_config& r, const Eigen::VectorXd& q);

/// The wrist joint's value (pmp.wrist_joint) that turns the fingers at
/// joints `q` to close along `yaw` (mod pi: the two fingers are alike),
/// inside the range its body schema was sampled in and nearest its value
/// now. nullopt without a
/// wrist joint, when the flange does not point down (the wrist would not
/// turn the fingers about the vertical) or when neither turn is inside the
/// limits.
std::optional<double> wrist_for_closing(const robot_config& r,
                                        const Eigen::VectorXd& q, double yaw);

} // namespace darwin::io
