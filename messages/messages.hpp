#pragma once
/// @file
/// The typed messages of the whole architecture: plain aggregates with
/// public fields, default initialisers and a free inspect() (CAF 0.17 form).
/// Units are SI (metres, radians, seconds), named in the field (`_m`,
/// `_rad`, `_s`; `_px` for pixels); millimetres and degrees only at the
/// text edges (io/rpc/pmp_text.hpp, the console).
/// Frames are in the names: `p_base` is a point in the robot's base frame.
/// No Eigen/OpenCV/PCL types here: actors map std containers at the edge.

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include <caf/actor.hpp>
#include <caf/fwd.hpp>
#include <caf/meta/type_name.hpp>

#include "messages/errc.hpp"
#include "messages/trace_record.hpp"

namespace darwin {

// -- geometry -----------------------------------------------------------------

/// A 3-vector (a point or a direction); the unit is the field's.
struct vec3 {
  double x = 0;
  double y = 0;
  double z = 0;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, vec3& x) {
  return f(caf::meta::type_name("vec3"), x.x, x.y, x.z);
}

/// A rigid transform: translation in m, rotation as a unit quaternion.
struct pose6d {
  vec3 p;        ///< translation, m
  double qw = 1; ///< quaternion, scalar first
  double qx = 0;
  double qy = 0;
  double qz = 0;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, pose6d& x) {
  return f(caf::meta::type_name("pose6d"), x.p, x.qw, x.qx, x.qy, x.qz);
}

// -- goals, words and hubs ----------------------------------------------------

/// A user goal in the proto-language: a verb and its nouns ("asm comf",
/// "pnp fuse stan").
struct user_goal {
  std::string verb;
  std::vector<std::string> nouns;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, user_goal& x) {
  return f(caf::meta::type_name("user_goal"), x.verb, x.nouns);
}

/// The observer took a goal: its number, and the goal as understood.
struct goal_accepted {
  uint32_t goal = 0;
  std::string text; ///< "asm comf"
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, goal_accepted& x) {
  return f(caf::meta::type_name("goal_accepted"), x.goal, x.text);
}

/// A goal's progress, sent by the observer to whoever gave the goal, in
/// order; the last one's kind is "done" or "failed" (docs/observer.md).
/// What a goal's progress message reports.
enum class progress_kind : uint8_t {
  accepted,      ///< the goal's words were understood
  plan_received, ///< a plan for a goal or sub-goal
  step_started,
  step_done, ///< with the body state after it (ok or not)
  replanned, ///< a new plan after a failed step
  explored,  ///< no plan after a failed step: exploring
  resumed,   ///< a service was lost; the step runs again
  prompt,    ///< the user is asked (prompt_kind says what for)
  learnt,    ///< what the goal learnt was stored, or why not (before its end)
  done,
  failed,
};

/// "plan_received", ...
const char* to_string(progress_kind x);

/// What the observer asks the user.
enum class prompt_kind : uint8_t {
  none,   ///< not a prompt
  help,   ///< seek help: answer fixed (1) or give_up (0)
  reward, ///< the reward of what a goal learnt: a number, or self_reward (-)
};

const char* to_string(prompt_kind x);

struct goal_progress {
  uint32_t goal = 0;
  progress_kind kind = progress_kind::accepted;
  int32_t depth = 0; ///< 0: the user's goal, 1..: sub-goals
  bool ok = true;
  std::string text;
  std::vector<uint16_t> body;             ///< step_done: the body state written
  prompt_kind prompt = prompt_kind::none; ///< kind == prompt: what for
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, goal_progress& x) {
  return f(caf::meta::type_name("goal_progress"), x.goal, x.kind, x.depth, x.ok,
           x.text, x.body, x.prompt);
}

/// The user's answer to a prompt.
enum class answer_kind : uint8_t {
  fixed,       ///< help: the scene is fixed, the failed step runs again
  give_up,     ///< help: give up
  reward,      ///< reward: `reward` (0-41, lower is better)
  self_reward, ///< reward: keep the self-reward
  unclear,     ///< none of these: `text` is what the user typed
};

const char* to_string(answer_kind x);

struct user_answer {
  uint32_t goal = 0;
  answer_kind kind = answer_kind::fixed;
  int32_t reward = 0; ///< kind == reward
  std::string text;   ///< kind == unclear: the words, to say them back
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, user_answer& x) {
  return f(caf::meta::type_name("user_answer"), x.goal, x.kind, x.reward,
           x.text);
}

/// A word encoded as a binary stimulus (docs/memory_and_hubs.md, Hubs): the
/// indices of the active units of the position-by-letter vector.
struct word_code {
  std::string word;
  uint32_t size = 0;            ///< length of the stimulus vector
  std::vector<uint16_t> active; ///< active unit indices, ascending
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, word_code& x) {
  return f(caf::meta::type_name("word_code"), x.word, x.size, x.active);
}

/// Which hub an activation belongs to.
enum class hub_kind : uint8_t { action, object, body, word, colour, shape };

const char* to_string(hub_kind x);

/// Activity of one hub or map, one value per neuron.
struct hub_activation {
  hub_kind kind = hub_kind::action;
  std::vector<double> values;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, hub_activation& x) {
  return f(caf::meta::type_name("hub_activation"), x.kind, x.values);
}

/// A word or state as a hub codes it: the active neurons (for a verb, its
/// action slot) and how clearly the hub settled on it.
struct hub_code {
  hub_kind kind = hub_kind::object;
  std::string word;            ///< the known word it settled on
  std::vector<uint16_t> units; ///< active hub neurons, ascending
  double margin = 0;           ///< winner minus runner-up (share)
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, hub_code& x) {
  return f(caf::meta::type_name("hub_code"), x.kind, x.word, x.units, x.margin);
}

// -- episodic memory ----------------------------------------------------------

/// One episode as a sparse 20x50 sheet: active neuron indices row*50+col.
struct episode {
  uint32_t id = 0;              ///< assigned by memory when stored
  std::vector<uint16_t> active; ///< ascending, each < 1000
  std::string note;             ///< how it was learnt, for people
  /// Idempotency key: a store whose key an episode of the memory already
  /// has is acknowledged with that episode's id and stores nothing (a
  /// retried store after a lost reply). Empty: no key.
  std::string key;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, episode& x) {
  return f(caf::meta::type_name("episode"), x.id, x.active, x.note, x.key);
}

/// One step of a plan: an action (or an encapsulated sub-goal) on the
/// objects that follow it in the memory (object-hub neurons each).
struct plan_step {
  uint8_t action = 0; ///< action-hub slot 0-11
  std::vector<std::vector<uint16_t>> objects;
  bool sub_goal = false;    ///< an encapsulated sub-goal (tag 48)
  bool exploration = false; ///< added for a scene object no memory covers
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, plan_step& x) {
  return f(caf::meta::type_name("plan_step"), x.action, x.objects, x.sub_goal,
           x.exploration);
}

/// A plan from memory: steps up to the reward row, or none found.
struct plan {
  bool found = false; ///< false: "no relevant memory" (the original's 41)
  std::vector<plan_step> steps;
  int32_t reward = -1; ///< reward index of the winning memory
  /// The winning memories as recalled; send them back as already_sent
  /// when asking again after a failure.
  std::vector<episode> sources;
  std::string why;      ///< how the answer came about
  uint32_t cues = 0;    ///< cues run through the recall dynamics
  uint32_t recalls = 0; ///< readable memories they brought back
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, plan& x) {
  return f(caf::meta::type_name("plan"), x.found, x.steps, x.reward, x.sources,
           x.why, x.cues, x.recalls);
}

/// What the observer asks memory for (manual 7.1), in hub neurons.
struct plan_request {
  uint8_t goal_action = 0;           ///< root verb's action slot
  std::vector<uint16_t> goal_object; ///< object-hub neurons of the goal
  /// Object-hub neurons of each object in the scene (the PlaceMap).
  std::vector<std::vector<uint16_t>> scene;
  /// Body-hub neurons after a failure; empty for a first request.
  std::vector<uint16_t> body;
  std::vector<episode> already_sent; ///< plans tried for this goal
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, plan_request& x) {
  return f(caf::meta::type_name("plan_request"), x.goal_action, x.goal_object,
           x.scene, x.body, x.already_sent);
}

/// Counters of the episodic memory.
struct memory_stats {
  std::string dir; ///< the memory directory
  uint32_t episodes = 0;
  uint32_t version = 0; ///< persisted version in use
  double connectivity_density = 0;
  uint64_t recalls = 0;
  std::string recall_kernels; ///< the recall's inner loops on its node
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, memory_stats& x) {
  return f(caf::meta::type_name("memory_stats"), x.dir, x.episodes, x.version,
           x.connectivity_density, x.recalls, x.recall_kernels);
}

// -- PMP (manual 6.4.1) -------------------------------------------------------

/// PMP goal codes as in the original RPC (CACT).
enum class pmp_goal : uint8_t {
  reach = 1,
  initialise = 19,
  reach_curve = 21,
  push = 30,
};

const char* to_string(pmp_goal x);

/// One point of a joint trajectory.
struct joint_point {
  double t = 0;          ///< time from start, s
  std::vector<double> q; ///< rad
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, joint_point& x) {
  return f(caf::meta::type_name("joint_point"), x.t, x.q);
}

/// A joint trajectory of one kinematic chain.
struct joint_trajectory {
  std::string chain;
  std::vector<std::string> joints;
  std::vector<joint_point> points;
  /// Share of the robot's limits posture control may use (context: the
  /// object handled), (0, 1].
  double speed = 1.0;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, joint_trajectory& x) {
  return f(caf::meta::type_name("joint_trajectory"), x.chain, x.joints,
           x.points, x.speed);
}

/// A reach/push request to the PMP.
struct pmp_request {
  pmp_goal goal = pmp_goal::reach;
  bool execute = false;   ///< false: simulate only (MSIM 0)
  uint8_t body_chain = 0; ///< BCHA: 0 right arm+torso, 1 left, 2 both
  double wrist_rad = 0;   ///< WRIO
  bool use_wrist = false;
  int32_t trajectory_type = 0; ///< TRAJ: 0 straight, 1 via point
  std::string object_id;       ///< for speed by context
  vec3 target_m;               ///< MICG, robot base frame
  bool has_via = false;
  vec3 via_m;             ///< OBST
  bool tool_down = false; ///< keep the tool pointing at the table
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, pmp_request& x) {
  return f(caf::meta::type_name("pmp_request"), x.goal, x.execute, x.body_chain,
           x.wrist_rad, x.use_wrist, x.trajectory_type, x.object_id, x.target_m,
           x.has_via, x.via_m, x.tool_down);
}

/// The PMP's answer.
struct pmp_reply {
  bool success = false;
  vec3 predicted_m; ///< forward model's final position
  std::vector<double> joints_rad;
  joint_trajectory trajectory;
  bool executed = false;
  double motion_s = 0; ///< how long the executed motion took (robot time)
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, pmp_reply& x) {
  return f(caf::meta::type_name("pmp_reply"), x.success, x.predicted_m,
           x.joints_rad, x.trajectory, x.executed, x.motion_s);
}

// -- robot I/O ----------------------------------------------------------------

/// Measured joint state.
struct joint_state {
  std::string chain;
  std::vector<double> q;  ///< rad
  std::vector<double> qd; ///< rad/s
  int64_t stamp_ns = 0;
  /// After a trajectory: the largest commanded-minus-measured joint error
  /// on the way (the servo's lag), rad.
  double max_tracking_error_rad = 0;
  double duration_s = 0; ///< of that trajectory, as posture control timed it
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, joint_state& x) {
  return f(caf::meta::type_name("joint_state"), x.chain, x.q, x.qd, x.stamp_ns,
           x.max_tracking_error_rad, x.duration_s);
}

enum class gripper_action : uint8_t { open, close, stop };

const char* to_string(gripper_action x);

/// A gripper command.
struct gripper_command {
  gripper_action action = gripper_action::open;
  double width_m = 0;       ///< target opening for `open`
  double max_current_a = 0; ///< current limit for `close`, 0: default
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, gripper_command& x) {
  return f(caf::meta::type_name("gripper_command"), x.action, x.width_m,
           x.max_current_a);
}

/// What opening the gripper did to what it held. The `sim_` fields are the
/// simulator's truth, for benchmarks and tests only: a real cell does not
/// know them, and no decision may read them.
struct release_report {
  std::string outcome; ///< "", "dropped" or "inserted"
  std::string object;  ///< what was held
  std::string holder;  ///< where it went in (or the nearest hole's object)
  int32_t hole = -1;
  double sim_sideways_error_m = 0;
  double sim_height_m = 0;
  double sim_angle_rad = 0;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, release_report& x) {
  return f(caf::meta::type_name("release_report"), x.outcome, x.object,
           x.holder, x.hole, x.sim_sideways_error_m, x.sim_height_m,
           x.sim_angle_rad);
}

/// Gripper feedback: position and motor current.
struct gripper_state {
  double width_m = 0;
  double current_a = 0;
  bool moving = false;
  bool holding = false;
  release_report released; ///< set by an `open` that let something go
  /// The finger joints of a hand that has them (the iCub's); empty for the
  /// two-finger gripper and over the darwin-controller protocol.
  std::vector<double> hand_joints_rad;
  double motion_s = 0; ///< a grasp's reply: the robot time of its motions
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, gripper_state& x) {
  return f(caf::meta::type_name("gripper_state"), x.width_m, x.current_a,
           x.moving, x.holding, x.released, x.hand_joints_rad, x.motion_s);
}

/// How an align-and-insert ended (manual 7.3.2).
struct align_report {
  bool inserted = false;
  std::string object, target; ///< "fuse#1" into "stan#1"
  int32_t hole = -1;          ///< the target's hole aimed at
  uint32_t iterations = 0;    ///< vision -> PMP corrections made
  /// The last vision-measured offset from the fuse tip to the hole entry,
  /// sideways (in the hole's plane) and along the hole axis.
  double sideways_m = 0;
  double height_m = 0;
  double first_sideways_m = 0; ///< before any correction: the body model's
  double motion_s = 0;         ///< robot time of the align's motions
  release_report released;
  std::string why; ///< how it ended, for people
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, align_report& x) {
  return f(caf::meta::type_name("align_report"), x.inserted, x.object, x.target,
           x.hole, x.iterations, x.sideways_m, x.height_m, x.first_sideways_m,
           x.motion_s, x.released, x.why);
}

// -- vision -------------------------------------------------------------------

/// Metadata of one RGB-D frame (pixels stay in the vision process).
struct camera_frame_info {
  std::string camera;
  uint64_t seq = 0;
  int64_t stamp_ns = 0;
  uint32_t width_px = 0;
  uint32_t height_px = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0; ///< intrinsics, px
  double depth_scale_m = 0.001;          ///< metres per depth unit
  pose6d X_world_camera;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, camera_frame_info& x) {
  return f(caf::meta::type_name("camera_frame_info"), x.camera, x.seq,
           x.stamp_ns, x.width_px, x.height_px, x.fx, x.fy, x.cx, x.cy,
           x.depth_scale_m, x.X_world_camera);
}

/// A 2D detection with a rough pose.
struct detection_2d {
  std::string object_class; ///< "fuse", "stan", "comf"
  int32_t x_px = 0, y_px = 0, w_px = 0, h_px = 0;
  double score = 0;
  pose6d rough_X_camera_object;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, detection_2d& x) {
  return f(caf::meta::type_name("detection_2d"), x.object_class, x.x_px, x.y_px,
           x.w_px, x.h_px, x.score, x.rough_X_camera_object);
}

/// A 6D object pose estimated from pixels.
struct object_pose {
  std::string object_id; ///< "fuse#1"
  std::string object_class;
  pose6d X_world_object;
  double confidence = 0;
  int64_t stamp_ns = 0;
  /// Every face that sets the pose was in view (vision's whole top face;
  /// false when the arm or the image's border cut it): the OPC keeps such
  /// a pose over a partial sighting of the same, unmoved object.
  bool whole = false;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, object_pose& x) {
  return f(caf::meta::type_name("object_pose"), x.object_id, x.object_class,
           x.X_world_object, x.confidence, x.stamp_ns, x.whole);
}

/// Where the part held in the fingers is (vision's held-part fit,
/// io/vision/held_part.hpp): its kind, where the body model puts its frame,
/// and its yaw (it hangs upright in a tool-down grip).
struct held_query {
  std::string object_class;
  vec3 predicted_m;
  double yaw_rad = 0;
  /// The two-finger gripper's pads around it (io::grip_view, in the part's
  /// frame): their outer extent across (0: look for no pads), their width
  /// along it, their lowest and highest points above its tip, their grey.
  double pads_across_m = 0, pads_along_m = 0;
  double pads_low_m = 0, pads_high_m = 0, pads_grey = 0;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, held_query& x) {
  return f(caf::meta::type_name("held_query"), x.object_class, x.predicted_m,
           x.yaw_rad, x.pads_across_m, x.pads_along_m, x.pads_low_m,
           x.pads_high_m, x.pads_grey);
}

/// The observer's PlaceMap: what is where now, and what changed since the
/// last look ("appeared fuse#1", "moved stan#1 12.3 mm", "vanished
/// fuse#2").
struct scene {
  std::vector<object_pose> objects;
  int64_t stamp_ns = 0;
  std::vector<std::string> events;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, scene& x) {
  return f(caf::meta::type_name("scene"), x.objects, x.stamp_ns, x.events);
}

/// One object of the cell as the world has it: the truth, which the live
/// view draws beside vision's estimate (no service acts on it).
struct cell_object {
  std::string id;      ///< "fuse#1"
  std::string kind;    ///< "fuse"
  pose6d pose;         ///< the footprint's centre, base frame
  vec3 size;           ///< its box, m
  vec3 colour;         ///< RGB 0-255
  std::string held_by; ///< "" free, "gripper", or its holder's id
  int32_t hole = -1;   ///< the holder's hole it is in
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, cell_object& x) {
  return f(caf::meta::type_name("cell_object"), x.id, x.kind, x.pose, x.size,
           x.colour, x.held_by, x.hole);
}

/// The cell now, cheap to ask (no frame rendered): what the world's
/// `snapshot` request answers, for the live view (docs/view.md).
struct cell_snapshot {
  std::string robot;  ///< the robot's configuration name
  std::string engine; ///< "kinematic" or "mujoco"
  double time_s = 0;  ///< the cell's simulated seconds
  int64_t stamp_ns = 0;
  std::vector<double> q; ///< the arm's joints, rad
  double gripper_m = 0;  ///< the fingers' opening
  std::string hand;      ///< "two_finger" or "icub_hand"
  double finger_m = 0;   ///< the tool point's distance from the flange
  pose6d tool;           ///< base frame
  bool moving = false;   ///< a trajectory runs
  std::vector<cell_object> objects;
  double table_z = 0;
  vec3 table_min, table_max; ///< its x, y extent (z unused)
  std::string camera;        ///< the simulated camera's name
  pose6d camera_pose;        ///< base_from_camera (z along the view)
  double camera_fx = 0, camera_fy = 0;
  int32_t camera_width = 0, camera_height = 0;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, cell_snapshot& x) {
  return f(caf::meta::type_name("cell_snapshot"), x.robot, x.engine, x.time_s,
           x.stamp_ns, x.q, x.gripper_m, x.hand, x.finger_m, x.tool, x.moving,
           x.objects, x.table_z, x.table_min, x.table_max, x.camera,
           x.camera_pose, x.camera_fx, x.camera_fy, x.camera_width,
           x.camera_height);
}

/// One RGB-D frame: BGR bytes and depth in depth_scale_m units, row-major.
/// Between nodes it is packed by the process's frame codec
/// (messages/frame_codec.hpp); as text it is its info and its sizes.
struct rgbd_image {
  camera_frame_info info;
  std::vector<uint8_t> colour_bgr;
  std::vector<uint16_t> depth;
};

/// The wire form of an rgbd_image (messages/frame_codec.cpp).
caf::error save_frame(caf::serializer& f, rgbd_image& x);
caf::error load_frame(caf::deserializer& f, rgbd_image& x);

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, rgbd_image& x) {
  if constexpr (std::is_base_of_v<caf::serializer, Inspector>) {
    return save_frame(f, x);
  } else if constexpr (std::is_base_of_v<caf::deserializer, Inspector>) {
    return load_frame(f, x);
  } else { // text (a trace's content, a log): not a megabyte of numbers
    std::string sizes = std::to_string(x.colour_bgr.size()) + " colour bytes, "
                        + std::to_string(x.depth.size()) + " depth values";
    return f(caf::meta::type_name("rgbd_image"), x.info, sizes);
  }
}

// -- runtime ------------------------------------------------------------------

/// Answer to a ping: who is serving under a name.
struct service_info {
  std::string name;
  std::string node;
  uint32_t generation = 0; ///< 0 first start, +1 per restart
  int64_t started_ns = 0;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, service_info& x) {
  return f(caf::meta::type_name("service_info"), x.name, x.node, x.generation,
           x.started_ns);
}

/// A supervisor's report on one child.
struct child_report {
  std::string name;
  uint32_t restarts = 0;
  bool alive = false;
  bool escalated = false;
  std::string last_failure;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, child_report& x) {
  return f(caf::meta::type_name("child_report"), x.name, x.restarts, x.alive,
           x.escalated, x.last_failure);
}

/// Everything a node's supervisor knows.
struct node_report {
  std::string node;
  std::vector<child_report> children;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, node_report& x) {
  return f(caf::meta::type_name("node_report"), x.node, x.children);
}

/// What a node's directory tells a peer's when they meet: who it is, the
/// digest of its message set (protocol_digest, messages/registry.hpp: peers
/// with another set are refused), CAF's id of its node (to name it in traces),
/// its own handle and the services it hosts with their handles.
struct peer_hello {
  std::string node;
  std::string digest;
  std::string caf_node;
  caf::actor directory;
  std::vector<std::string> services;
  std::vector<caf::actor> handles; ///< one per service
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, peer_hello& x) {
  return f(caf::meta::type_name("peer_hello"), x.node, x.digest, x.caf_node,
           x.directory, x.services, x.handles);
}

/// One peer as a directory sees it.
struct peer_status {
  std::string node;
  std::string host;
  uint16_t port = 0;
  bool dials = false; ///< this node connects to it (else it connects here)
  /// "waiting" (not met yet), "dialing", "up", "lost", "refused".
  std::string state;
  std::vector<std::string> services;
  uint32_t losses = 0;  ///< times it was lost
  int64_t since_ns = 0; ///< when the state began (system clock)
  std::string reason;   ///< why lost or refused
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, peer_status& x) {
  return f(caf::meta::type_name("peer_status"), x.node, x.host, x.port, x.dials,
           x.state, x.services, x.losses, x.since_ns, x.reason);
}

/// A batch of trace records (for merging traces of several nodes).
struct trace_batch {
  std::vector<trace_record> records;
};

template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, trace_batch& x) {
  return f(caf::meta::type_name("trace_batch"), x.records);
}

} // namespace darwin
