#pragma once
/// @file
/// A grasp (the manual's Grasp module) as a list of steps, run one after the
/// other by grasp's step runner (actors/grasp.cpp): open, over the object,
/// down to its grasp point, close (holding, or an empty grasp), lift, check
/// it is still held. Pure, so the plan is tested alone.

#include <string>
#include <vector>

#include <Eigen/Core>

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
};

struct grasp_options {
  double approach_m = 0.05; ///< above the grasp point before descending
  double lift_m = 0.08;     ///< lifted after closing
};

/// The steps grasping object `id` whose grasp point is `at_m` (world).
std::vector<grasp_step> plan_grasp(const std::string& id,
                                   const Eigen::Vector3d& at_m,
                                   const grasp_options& o = {});

} // namespace darwin::io
