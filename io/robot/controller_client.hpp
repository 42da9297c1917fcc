#pragma once
/// @file
/// The blocking client of the controller protocol
/// (io/robot/controller_protocol.hpp): what robot_io drives a controller
/// with, and vision reads a controller's camera with.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/robot/controller_protocol.hpp"
#include "io/vision/render.hpp"

namespace darwin::io {

/// A blocking client of the protocol. Every call has a deadline; a peer
/// that does not answer in time or goes away raises controller_error
/// "connection_lost" and the next call connects again.
class controller_client {
public:
  /// `token`: presented at hello for motion control (empty: read-only).
  controller_client(std::string host, uint16_t port,
                    std::chrono::milliseconds timeout, std::string token = {});
  ~controller_client();

  std::string robot();               ///< from hello
  std::vector<std::string> joints(); ///< from hello
  /// "control", or "read-only ..." with the controller's reason (hello).
  std::string mode();
  Eigen::VectorXd state(double* track_rad = nullptr);
  /// Runs a timed trajectory (t, q per point); returns the final state.
  Eigen::VectorXd run(const std::vector<double>& t,
                      const std::vector<Eigen::VectorXd>& q,
                      double* max_track_rad = nullptr);
  Eigen::VectorXd stop();
  grip_result grip(bool close);
  gripper_reading grip_state(); ///< `grip stop`: where the fingers are
  int load(const std::string& scene, unsigned seed);
  rgbd_frame frame(uint64_t* seq = nullptr);
  /// One raw exchange (for tests and bridges).
  std::string call(const std::string& line);
  const std::string& address() const { return address_; }

private:
  struct impl;
  std::unique_ptr<impl> impl_;
  std::string address_;
};

} // namespace darwin::io
