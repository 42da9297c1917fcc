#pragma once
/// @file
/// The kinematic engine of the simulated assembly cell (io/world/cell.hpp;
/// no dynamics): a table, objects
/// with poses, a robot from config/robots with a two-finger gripper at its
/// tool point, attach-on-grasp, push (an object slides on the table), and
/// insertion of a fuse into a hole when its tip is inside the hole's
/// sideways clearance and its axis is aligned. Object models and scenes are
/// JSON files in config/scenes/. Vision never reads this: it sees rendered
/// pixels.

#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "io/robot/gripper.hpp"
#include "io/robot/robot_config.hpp"
#include "io/units.hpp"
#include "io/world/cell.hpp"

namespace darwin::io {

class world_error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// One kind of object. Its frame sits at the centre of its footprint on the
/// table, z up; it is a box of `size`.
struct object_model {
  std::string kind;
  Eigen::Vector3d size{0.01, 0.01, 0.01}; ///< m
  Eigen::Vector3d colour{128, 128, 128};  ///< RGB 0-255
  bool symmetric = false; ///< looks the same turned by 180 deg about z
  Eigen::Vector3d grasp{0, 0, 0.005}; ///< where the fingers close, object frame
  /// Hole entries on the top face (object frame); a fuse goes in along -z.
  std::vector<Eigen::Vector3d> holes;
  double insert_depth = 0.015; ///< how deep an inserted fuse sits, m
  /// Share of the robot's limits used while handling it (manual 6.4.1: the
  /// object id sets the speed), (0, 1].
  double speed = 1.0;
  /// The physics cell's (io/world/mujoco_cell.cpp): mass (objects.json
  /// "mass_kg"; else a plastic part's, 1200 kg/m^3 of its box) and sliding
  /// friction against anything (the larger of the two touching).
  double mass_kg = 0;
  double friction = 0.8;
};

/// Tolerances of an insertion (docs/acting.md): separate
/// sideways and approach tolerances instead of one distance.
struct insertion_tolerance {
  double sideways_m = 0.002;  ///< hole clearance
  double approach_m = 0.010;  ///< tip height above the entry, at most
  double angle_rad = 5 * deg; ///< fuse axis against the hole axis
};

/// The table top: a level rectangle in the robot's base frame.
struct table_model {
  double z_m = 0; ///< 0 for the industrial cell (the robot stands on it)
  Eigen::Vector2d min_xy{0.25, -0.55}, max_xy{1.1, 0.55};
};

struct world_object {
  std::string id;                                         ///< "fuse#1"
  std::string kind;                                       ///< "fuse"
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(); ///< in the base frame
  std::string held_by; ///< "" free, "gripper", or the id of its holder
  int hole = -1;       ///< the holder's hole it is inserted in
};

/// The end effector (manual 2: "two fingers that are closed electrically
/// for the industrial platform and all finger joints in iCub's hands";
/// position and current are monitored either way). Closing moves every
/// finger joint from open (0) towards its closed angle together; an object
/// between the fingers stops them at the closure its width allows.
struct hand_model {
  std::string kind = "two_finger"; ///< or "icub_hand"
  /// The tool point (fingertips' centre, or the palm's grasp point) lies
  /// this far along the flange's z axis.
  double finger_length_m = 0;
  double max_opening_m = 0.08;
  double holding_current_a = 0.8; ///< fingers stalled on an object
  double empty_current_a = 0.05;  ///< closed on nothing
  /// The finger joints a grasp drives and their closed angles (the iCub's
  /// nine hand motors); none for the two-finger gripper.
  std::vector<std::string> joints;
  std::vector<double> closed_rad;
};

/// The two-finger gripper's pads, as the physics cell builds them and as
/// vision looks for them: each a box `width_m` along the part it holds,
/// `thickness_m` across (the fingers' closing direction, the flange's y),
/// from `top_m` to `bottom_m` along the flange's z below the flange, dark
/// grey (`grey`, each channel's share of full scale).
struct pad_geometry {
  double top_m = 0, bottom_m = 0;
  double thickness_m = 0.008, width_m = 0.018;
  double grey = 0.2;
};
pad_geometry pads_of(const hand_model& hand);

class world : public cell {
public:
  static constexpr double max_opening_m = 0.08; ///< the two-finger gripper's
  static constexpr double grasp_radius_m = 0.01;
  static constexpr double finger_radius_m = 0.006;

  /// Throws world_error for a hand with a negative finger length or
  /// opening, or joints and closed angles that do not pair up.
  world(robot_config robot, std::map<std::string, object_model> models,
        insertion_tolerance tol = {}, hand_model hand = {},
        table_model table = {});

  const robot_config& robot() const override { return robot_; }
  const insertion_tolerance& tolerance() const { return tol_; }
  const hand_model& hand() const override { return hand_; }
  const table_model& table() const override { return table_; }
  /// The table's height in the robot's base frame (0 for the industrial
  /// cell, whose robot stands on it; below the iCub's waist).
  double table_z() const { return table_.z_m; }

  /// Moves the arm (and what the gripper holds). Fingertips that move
  /// sideways into a free object below its top face push it along (the
  /// push of the manual's stories). Throws world_error for a wrong size or
  /// a joint outside its URDF limits.
  void set_joints(const Eigen::VectorXd& q);
  Eigen::VectorXd joints() const override { return q_; }
  /// The tool frame (the fingertips' centre: the tip link moved by the
  /// finger length along its z) in the base frame.
  Eigen::Isometry3d tool() const override;
  /// The flange (the chain's tip link), which the body schema learns.
  Eigen::Isometry3d flange() const override;
  double finger_length() const { return hand_.finger_length_m; }

  /// Adds an object of a known kind; throws world_error for a duplicate id
  /// or an unknown kind.
  void add_object(const std::string& id, const std::string& kind,
                  const Eigen::Isometry3d& pose);
  /// Takes an object out of the cell (a fault the stories and benchmarks
  /// meet: "the fuse is gone"). Throws world_error for an unknown id, the
  /// object in the gripper (release it first) or one holding others
  /// (remove those first).
  void remove_object(const std::string& id) override;
  /// Puts a new object of `kind` on the table at (x, y) with `yaw` (base
  /// frame) and returns its id, KIND#N with the first free N. Throws
  /// world_error for an unknown kind, a place off the table or one whose
  /// footprint meets another object's.
  std::string put_object(const std::string& kind, double x, double y,
                         double yaw) override;
  const world_object& object(const std::string& id) const override;
  const std::vector<world_object>& objects() const override { return objects_; }
  const object_model& model(const std::string& kind) const override;
  const std::map<std::string, object_model>& models() const override {
    return models_;
  }

  /// Closes the fingers: an object whose grasp point is within
  /// grasp_radius_m of the tool point and that fits the fingers is held,
  /// unless the injected grasp slip draws against it (set_faults): then it
  /// stays where it was and the fingers close on nothing.
  gripper_reading close_gripper() override;

  /// Faults for stories and benchmarks, seeded: the objects taken out at
  /// once (world_error for an unknown id), the probability that a grasp
  /// which would hold slips instead, and the objects moved just beyond the
  /// robot's task workspace - 5 to 25 mm past its far edge along x (drawn
  /// from the seed), the same y and yaw - where no grasp is made but a
  /// push, over the margin the body schema is trusted in, brings them back.
  struct faults {
    std::vector<std::string> missing;
    double grasp_slip = 0; ///< 0-1
    uint32_t seed = 1;
    std::vector<std::string> out_of_reach;
  };
  void set_faults(const faults& f);
  /// The faults set last (the physics cell draws its weak grips from them).
  const faults& applied_faults() const noexcept { return faults_; }
  /// Grasps that slipped since set_faults.
  int slips() const noexcept override { return slips_; }
  /// Opens the fingers: a held fuse goes into a hole when inside the
  /// tolerance, else it drops onto the table below it.
  release_outcome open_gripper() override;
  /// What the last open_gripper did.
  const release_outcome& last_release() const { return last_release_; }
  gripper_reading gripper() const override;

  /// Slides a free object on the table by (dx, dy) (what it holds slides
  /// with it). Throws world_error for an object held by the gripper or
  /// inserted in another.
  void push(const std::string& id, const Eigen::Vector2d& d);

  /// The arm through io::servo (a first-order lag on every joint, as
  /// `darwin controller-sim`'s), each point commanded when advance reaches
  /// its time; the cell's clock advances by the trajectory's time and the
  /// settling. halt leaves the arm where the lag has it.
  void begin(const timed_trajectory& tr) override;
  bool advance(double until_s) override;
  void halt() override;
  bool moving() const noexcept override { return motion_ != nullptr; }
  double max_tracking_rad() const noexcept override { return max_track_; }
  /// Ray cast (io::render).
  rgbd_frame grab(const camera& c, const render_options& o) const override;
  double time_s() const override { return time_s_; }
  cell_engine engine() const noexcept override {
    return cell_engine::kinematic;
  }
  /// Advances the cell's clock (what io::servo lived).
  void advance_time(double s) { time_s_ += s; }

  /// The world position of a model point of an object.
  Eigen::Vector3d point(const world_object& o, const Eigen::Vector3d& p) const;

private:
  world_object& mutable_object(const std::string& id);
  void sweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to);
  void carry(); // held objects follow the tool

  robot_config robot_;
  std::map<std::string, object_model> models_;
  insertion_tolerance tol_;
  Eigen::VectorXd q_;
  std::vector<world_object> objects_;
  std::string held_;
  Eigen::Isometry3d tool_to_held_ = Eigen::Isometry3d::Identity();
  double grasp_slip_ = 0;
  std::mt19937 fault_rng_{1};
  int slips_ = 0;
  double opening_ = max_opening_m;
  hand_model hand_;
  table_model table_;
  release_outcome last_release_;
  double time_s_ = 0;
  /// The motion begun and not over (world.cpp), its largest lag.
  struct motion;
  std::shared_ptr<motion> motion_;
  double max_track_ = 0;
  faults faults_;
};

/// The hole of the cell's objects nearest `part`'s tip (the centre of its
/// bottom face), sideways in the hole's plane; only holes nothing sits in
/// when `free_only`. Fills out's holder, hole, sideways error, height and
/// angle (both engines' releases report these).
void nearest_hole(const cell& c, const world_object& part, bool free_only,
                  release_outcome& out);

/// Object models from a JSON file (config/scenes/objects.json).
std::map<std::string, object_model> load_object_models(const std::string& path);

/// A scene file: robot, hand ("gripper": kind, finger length, opening,
/// joints), table height, objects and their poses, and the perturbation a
/// seed applies (seed 0: none). Throws std::runtime_error
/// naming the file and the entry.
world load_scene(const std::string& path, unsigned seed = 0);

/// Only the table of a scene file (what vision needs to know of the cell),
/// without loading its robot. Throws std::runtime_error like load_scene.
table_model load_table(const std::string& name_or_path);

/// The name of a scene file's robot ("tx90l"), without loading it. Throws
/// std::runtime_error like load_scene.
std::string scene_robot(const std::string& name_or_path);

/// config/scenes/NAME.json, or a path.
std::string scene_path(const std::string& name_or_path);

} // namespace darwin::io
