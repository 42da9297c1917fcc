#pragma once
/// @file
/// Maps the simulated cell's io types to messages (shared by the world
/// service and robot_io's TCP backend, so both report alike).

#include "io/world/world.hpp"
#include "messages/messages.hpp"

namespace darwin {

gripper_state gripper_of(const io::gripper_reading& g);
release_report release_of(const io::release_outcome& r);
/// A pose message as a transform.
Eigen::Isometry3d from_pose(const pose6d& p);

} // namespace darwin
