#pragma once
/// @file
/// The assembly cell as the services see it, whichever engine moves it
/// (`darwin.world.engine`):
///
///   kinematic  io::world (io/world/world.cpp): no dynamics, attach on
///              grasp, insertion by a tolerance rule, frames ray cast; the
///              fast default of the unit tests
///   mujoco     io::open_mujoco_cell (io/world/mujoco_cell.cpp): contacts,
///              friction and gravity; a grasp holds by friction, an
///              insertion is what the physics leaves in the cavity, frames
///              rendered by MuJoCo with the arm in view
///
/// The world service, the in-process robot backend and the simulated camera
/// use this interface only; nothing outside the MuJoCo engine's files
/// includes MuJoCo.

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "io/robot/gripper.hpp"
#include "io/robot/robot_config.hpp"

namespace darwin::io {

struct object_model;
struct world_object;
struct hand_model;
struct table_model;
struct timed_trajectory;
struct camera;
struct rgbd_frame;
struct render_options;

/// The engines behind the interface.
enum class cell_engine { kinematic, mujoco };

class cell {
public:
  virtual ~cell() = default;

  /// What the cell is made of.
  virtual const robot_config& robot() const = 0;
  virtual const hand_model& hand() const = 0;
  virtual const table_model& table() const = 0;
  virtual const std::map<std::string, object_model>& models() const = 0;
  /// Throws world_error for an unknown kind.
  virtual const object_model& model(const std::string& kind) const = 0;
  /// The objects where they are now (the physics' poses in a MuJoCo cell;
  /// held_by and hole as its contacts and cavities say).
  virtual const std::vector<world_object>& objects() const = 0;
  /// Throws world_error for an unknown id.
  virtual const world_object& object(const std::string& id) const = 0;

  /// The arm's joints (measured by the physics in a MuJoCo cell).
  virtual Eigen::VectorXd joints() const = 0;
  /// The flange and the tool point in the base frame, at joints().
  virtual Eigen::Isometry3d flange() const = 0;
  virtual Eigen::Isometry3d tool() const = 0;

  /// A trajectory timed by posture control, run through the cell's servos
  /// a part at a time, so that a stop can come between two parts (the
  /// world service runs one control period per message). begin starts it
  /// at its first time. advance runs the servos until time `until_s` of
  /// the trajectory's clock; at its end the arm settles and advance returns
  /// true: the motion is over. halt ends a motion where the arm is now:
  /// held there until it rests. A point of the wrong size or outside the
  /// URDF limits throws world_error and ends the motion (the kinematic
  /// cell finds it when it comes, the arm stopped there; the MuJoCo cell
  /// at begin, before the arm moves).
  virtual void begin(const timed_trajectory& tr) = 0;
  virtual bool advance(double until_s) = 0;
  virtual void halt() = 0;
  /// A motion begun and not over.
  virtual bool moving() const noexcept = 0;
  /// The largest |commanded - actual| of the last motion, rad.
  virtual double max_tracking_rad() const noexcept = 0;
  /// begin, then advance to the end: returns where the arm rests and, in
  /// `max_track_rad`, the largest |commanded - actual|.
  Eigen::VectorXd run(const timed_trajectory& tr, double* max_track_rad);
  virtual gripper_reading close_gripper() = 0;
  virtual release_outcome open_gripper() = 0;
  virtual gripper_reading gripper() const = 0;

  /// One RGB-D frame through `c` (options: noise and its seed).
  virtual rgbd_frame grab(const camera& c, const render_options& o) const = 0;

  /// Objects in and out, and the seeded faults (world::faults).
  virtual std::string put_object(const std::string& kind, double x, double y,
                                 double yaw) = 0;
  virtual void remove_object(const std::string& id) = 0;
  virtual int slips() const noexcept = 0;

  /// Simulated seconds since the cell opened (what the robot lived).
  virtual double time_s() const = 0;
  /// "kinematic" or "mujoco".
  virtual cell_engine engine() const noexcept = 0;
};

/// Every engine with its name (`darwin.world.engine`).
const std::vector<std::pair<cell_engine, const char*>>& choices(cell_engine);
/// "kinematic" or "mujoco".
const char* name_of(cell_engine e) noexcept;

} // namespace darwin::io
