#pragma once
/// @file
/// The robot controller line protocol (version 2) and both of its ends: the
/// simulated controller that serves it over a simulated cell (`darwin
/// controller-sim`), and the blocking client robot_io uses to drive any
/// controller that speaks it. One command per line, one reply line per
/// command; numbers in SI units (rad, s, m, A); replies start with `ok` or
/// with `err CODE message`. docs/protocols.md has the whole protocol.
///
///   hello [TOKEN]              ok darwin-controller 2 ROBOT N JOINT... MODE
///                              (MODE: control, or read-only and why)
///   state                      ok state Q1..QN TRACK_RAD
///   traj N                     ok            (a trajectory of N points)
///   pts T Q1..QN [T Q1..QN]... ok DONE       (points run as they arrive)
///   end                        ok state Q1..QN MAX_TRACK_RAD
///   move Q1..QN                ok state Q1..QN MAX_TRACK_RAD
///   stop                       ok state ...  (drops a trajectory)
///   grip close                 ok grip WIDTH CURRENT HOLDING OBJECT
///   grip open                  ok grip WIDTH CURRENT HOLDING OBJECT
///                                 release OUTCOME OBJECT HOLDER HOLE
///                                 SIDE_M HEIGHT_M ANGLE_DEG
///   grip stop                  ok grip ...   (where the fingers are)
///   load SCENE SEED            ok load OBJECTS        (simulator only)
///   frame                      ok frame SEQ COLOUR_PNG64 DEPTH_PNG64
///                                                     (simulator only)
/// `-` stands for an empty name.
///
/// Protection, as a real controller gives it: motion (traj, pts, end, move,
/// stop, grip close/open, load) needs the controller's token at `hello`
/// (else `err unauthorized`), and one client at a time holds motion control:
/// a lease taken by the first authenticated client that moves, released
/// when it disconnects or after `lease_timeout_s` without a command; others
/// get `err busy` naming the holder. Every trajectory point is checked
/// against the URDF's position, velocity and acceleration limits and for
/// finite, strictly increasing times before the arm moves (`err
/// invalid_argument point K: JOINT ...`); a `move` is timed within the
/// limits. A connection that drops mid-trajectory stops the arm at the last
/// point that arrived.

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/coded_error.hpp"
#include "io/robot/posture.hpp"
#include "io/vision/camera.hpp"
#include "io/vision/render.hpp"
#include "io/world/world.hpp"

namespace darwin::io {

/// A first-order servo on every joint (time constant tau): the arm lags
/// the commanded points; the lag is the tracking error. At the end of a
/// trajectory it settles on the last point.
struct servo_model {
  double tau_s = 0.015;      ///< joint servo time constant
  double settle_rad = 1e-8;  ///< settled when every joint is this close
  double max_settle_s = 1.0; ///< give up settling after this long
};

/// Follows commanded joint points on a world, with the servo lag.
class servo {
public:
  servo(world& w, servo_model m = {});
  /// Commands point (t, q); the arm moves towards it for t - t_prev.
  /// Throws world_error (the arm stays where it was) for a bad point.
  void command(double t, const Eigen::VectorXd& q);
  /// Lets the arm settle on the last command; returns the remaining error.
  double settle();
  /// Largest |commanded - actual| over any joint since the start, rad.
  double max_tracking_rad() const { return max_track_; }
  void reset(double t0 = 0);

private:
  world& w_;
  servo_model m_;
  double t_ = 0;
  bool started_ = false;
  Eigen::VectorXd target_;
  double max_track_ = 0;
};

/// Failure talking to a controller; `code` is an errc name
/// ("connection_lost", "hardware_failure", "invalid_argument", ...).
class controller_error : public coded_error {
public:
  using coded_error::coded_error;
};

/// A simulated cell behind the protocol: the robot, its gripper, and (as
/// simulator extensions) scene loading and camera frames.
/// Who may move the arm of a sim_cell.
struct controller_policy {
  std::string token;              ///< needed at hello for motion; empty: none
  bool allow_scene_paths = false; ///< `load` takes files, not only names
  double lease_timeout_s = 30;    ///< an idle holder loses motion control
};

struct sim_cell {
  world cell;
  camera cam;
  servo_model servo;
  uint64_t seq = 0; ///< frames rendered since the last load
  controller_policy policy = {};
  uint64_t sessions = 0;     ///< connections so far (their numbers)
  uint64_t lease_holder = 0; ///< the session holding motion control, 0: none
  std::chrono::steady_clock::time_point lease_seen{}; ///< its last command
};

/// The server side of one connection over `cell` (the cell outlives it).
/// `log`: where to say that a connection dropped mid-trajectory.
class controller_session {
public:
  explicit controller_session(std::shared_ptr<sim_cell> cell,
                              std::ostream* log = nullptr);
  ~controller_session();
  std::string handle(const std::string& line);

private:
  /// Empty when this session may move the arm now (taking the lease when it
  /// is free or expired), else the refusal.
  std::string may_move(const std::string& cmd);
  std::string hello(const std::string& token);
  std::string points(std::istringstream& in);
  std::string move(std::istringstream& in);
  std::string load(std::istringstream& in);

  std::shared_ptr<sim_cell> c_;
  std::ostream* log_;
  servo servo_;
  uint64_t id_;
  bool authenticated_ = false;
  int expected_ = -1; ///< points of the trajectory in progress, -1: none
  int done_ = 0;
  std::unique_ptr<trajectory_check> check_; ///< of that trajectory
};

struct controller_gripper {
  gripper_reading reading;
  release_outcome released; ///< for an open that let something go
};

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
  controller_gripper grip(bool close);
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

/// "tcp://host:port" or "host:port" -> (host, port); throws
/// std::invalid_argument naming the text.
std::pair<std::string, uint16_t> parse_endpoint(const std::string& text);

std::string base64_encode(const std::vector<uint8_t>& bytes);
/// Throws std::invalid_argument on a character outside the alphabet.
std::vector<uint8_t> base64_decode(const std::string& text);

} // namespace darwin::io
