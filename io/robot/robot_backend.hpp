#pragma once
/// @file
/// The robot behind robot_io, as ros2_control's hardware interface is: one
/// interface, one file per backend, chosen once from `darwin.robot.controller`:
///
///   world            the in-process simulated cell (the world service's:
///                    io/robot/sim_robot.cpp runs it there)
///   tcp://HOST:PORT  a darwin-controller (`darwin controller-sim`, or a
///                    bridge to a real controller):
///                    io/robot/controller_robot.cpp
///
/// Every call blocks up to the backend's deadline and throws robot_error,
/// whose code is an errc (connection_lost, hardware_failure,
/// invalid_argument, unauthorized, busy, ...).

#include <chrono>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "io/coded_error.hpp"
#include "io/robot/gripper.hpp"
#include "io/robot/posture.hpp"

namespace darwin::io {

class cell;

/// A robot backend's failure, with its errc.
class robot_error : public coded_error {
public:
  using coded_error::coded_error;
};

class robot_backend {
public:
  virtual ~robot_backend() = default;
  /// Runs a trajectory timed by posture control; returns the joints where
  /// the arm rests and, in `max_track_rad`, the largest tracking error.
  virtual Eigen::VectorXd run(const timed_trajectory& tr,
                              double* max_track_rad) = 0;
  virtual Eigen::VectorXd state() = 0;
  /// Stops any motion; returns where the arm rests.
  virtual Eigen::VectorXd stop() = 0;
  /// Closes or opens the gripper; an open reports what it let go.
  virtual grip_result grip(bool close) = 0;
  /// Where the fingers are, without moving them.
  virtual gripper_reading grip_state() = 0;
  /// "the simulated cell (tx90l)", "controller 127.0.0.1:7000", ...
  virtual std::string describe() const = 0;
};

/// The simulated cell `w` (which must outlive the backend), its arm moved
/// through the cell's servos (io/world/cell.hpp).
std::unique_ptr<robot_backend> open_sim_robot(cell& w);

/// A darwin-controller at host:port. `robot`: the cell's robot, compared
/// with the controller's at the first call after every (re)connection (a
/// mismatch is invalid_argument naming both). `token`: for motion control.
std::unique_ptr<robot_backend>
open_controller_robot(const std::string& host, uint16_t port,
                      std::chrono::milliseconds timeout, std::string token,
                      std::string robot);

} // namespace darwin::io
