#pragma once
/// @file
/// Maps the simulated cell's io types to messages and back (shared by the
/// world, vision and robot_io services, so all report alike).

#include <chrono>
#include <string>

#include <caf/timespan.hpp>

#include "io/coded_error.hpp"
#include "io/vision/render.hpp"
#include "io/world/world.hpp"
#include "messages/errc.hpp"
#include "messages/messages.hpp"

namespace darwin {

gripper_state gripper_of(const io::gripper_reading& g);
release_report release_of(const io::release_outcome& r);
/// A transform as a pose message, and back.
pose6d to_pose(const Eigen::Isometry3d& p);
Eigen::Isometry3d from_pose(const pose6d& p);
/// The arm's joints as a message (velocities 0: it rests).
joint_state state_of(const std::string& chain, const Eigen::VectorXd& q);
/// A frame as a message (seq and the camera's name), and back: `base` gives
/// what the message does not carry (distortion, depth range); throws
/// std::invalid_argument when the image sizes do not match.
rgbd_image to_message(const io::rgbd_frame& f, const std::string& camera,
                      uint64_t seq);
io::rgbd_frame from_message(const rgbd_image& m, const io::camera& base);

/// The cell now for the live view: arm, gripper, objects, table and the
/// camera `cam` named `camera` (nothing rendered).
cell_snapshot snapshot_of(const io::cell& c, const io::camera& cam,
                          const std::string& camera);

/// The deadline of a backend's blocking call: half the request timeout, so
/// the caller hears the backend's error (connection_lost), not its own
/// timeout.
std::chrono::milliseconds backend_deadline(caf::timespan request_timeout);

} // namespace darwin
