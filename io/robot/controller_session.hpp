#pragma once
/// @file
/// The server side of the controller protocol
/// (io/robot/controller_protocol.hpp) over a simulated cell: what `darwin
/// controller-sim` serves.
///
/// Protection, as a real controller gives it: motion (traj, pts, end, move,
/// stop, grip close/open, load) needs the controller's token at `hello`
/// (else `err unauthorized`), and one client at a time holds motion control:
/// a lease taken by an authenticated client at its hello (or its first
/// motion) while no one holds it, released when it disconnects or after
/// `lease_timeout_s` without a command; others get `err busy` naming the
/// holder; the third wrong token closes the connection. Every trajectory point
/// is checked against the URDF's position, velocity and acceleration limits and
/// for finite, strictly increasing times before the arm moves (`err
/// invalid_argument point K: JOINT ...`); a `move` is timed within the
/// limits. A connection that drops mid-trajectory stops the arm at the last
/// point that arrived.

#include <chrono>
#include <cstdint>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>

#include "io/robot/controller_protocol.hpp"
#include "io/robot/posture.hpp"
#include "io/robot/servo.hpp"
#include "io/vision/camera.hpp"
#include "io/vision/render.hpp"
#include "io/world/world.hpp"

namespace darwin::io {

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
  /// Wrong tokens in hello so far: the server closes the connection at the
  /// third (io::max_wrong_tokens).
  int wrong_tokens() const noexcept { return wrong_tokens_; }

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
  int wrong_tokens_ = 0;
  int expected_ = -1; ///< points of the trajectory in progress, -1: none
  int done_ = 0;
  std::unique_ptr<trajectory_check> check_; ///< of that trajectory
};

} // namespace darwin::io
