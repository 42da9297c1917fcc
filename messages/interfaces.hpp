#pragma once
/// @file
/// Typed actor interfaces: the protocol between darwin's modules. Actors
/// depend on these, never on each other's headers. Every service answers
/// `ping` with its service_info, so supervisors and tests can tell which
/// generation is serving under a name.

#include <string>

#include <caf/actor.hpp>
#include <caf/replies_to.hpp>
#include <caf/typed_actor.hpp>

#include "messages/atoms.hpp"
#include "messages/messages.hpp"

namespace darwin {

/// What every darwin service answers.
using ping_iface = caf::replies_to<ping_atom>::with<service_info>;

/// Finds actors by name, local or remote alike.
using directory_actor = caf::typed_actor<
  ping_iface,
  // Registers (or replaces) the actor serving `name` on this node.
  caf::replies_to<register_atom, std::string, caf::actor>::with<bool>,
  // The actor serving `name`, or errc::not_found.
  caf::replies_to<lookup_atom, std::string>::with<caf::actor>,
  // Every name this directory knows.
  caf::replies_to<lookup_atom>::with<std::vector<std::string>>,
  // A peer's directory introduces itself; the answer is this one's hello,
  // or an error saying why the peer is refused.
  caf::replies_to<hello_atom, peer_hello>::with<peer_hello>,
  // The deployment's other nodes as this directory sees them.
  caf::replies_to<peers_atom>::with<std::vector<peer_status>>,
  // Its own timer: dial peer NAME (again).
  caf::reacts_to<dial_atom, std::string>>;

/// A node's root supervisor.
using supervisor_actor = caf::typed_actor<
  ping_iface, caf::replies_to<report_atom>::with<node_report>,
  // Stops and respawns the named service (not counted against the limit).
  caf::replies_to<restart_atom, std::string>::with<bool>,
  // Debug only (darwin.debug.faults): the named service fails as if it had
  // thrown, so restarts and escalation can be exercised on a real node.
  caf::replies_to<fault_atom, std::string>::with<bool>,
  // A service's front reports each start, restart and escalation.
  caf::reacts_to<child_report>>;

/// Word encoding and hub activity (observer side).
using hubs_actor = caf::typed_actor<
  ping_iface, caf::replies_to<encode_atom, std::string>::with<word_code>,
  // A verb to its action slot (the action hub's winner).
  caf::replies_to<verb_atom, std::string>::with<hub_code>,
  // A noun through the word map and retro-activation to its object.
  caf::replies_to<noun_atom, std::string>::with<hub_code>,
  // A body-hub state to the explorative actions it proposes.
  caf::replies_to<explore_atom, hub_code>::with<hub_code>>;

/// The episodic memory.
using memory_actor =
  caf::typed_actor<ping_iface, caf::replies_to<plan_request>::with<plan>,
                   // Acknowledged with the episode id only once persisted.
                   caf::replies_to<store_atom, episode>::with<uint32_t>,
                   caf::replies_to<stats_atom>::with<memory_stats>>;

/// The neural PMP (manual 6.4.1).
using pmp_actor =
  caf::typed_actor<ping_iface, caf::replies_to<pmp_request>::with<pmp_reply>>;

/// Robot I/O with posture control.
using robot_io_actor =
  caf::typed_actor<ping_iface,
                   // Runs a trajectory; replies with the state at its end.
                   caf::replies_to<joint_trajectory>::with<joint_state>,
                   caf::replies_to<state_atom>::with<joint_state>,
                   caf::replies_to<gripper_command>::with<gripper_state>,
                   // Halts the arm and refuses motion until resume.
                   caf::replies_to<stop_atom>::with<joint_state>,
                   caf::reacts_to<resume_atom>>;

/// Grasp with monitoring (the manual's Grasp module): reaches the object
/// as vision sees it, closes, checks position and current, lifts, and
/// replies with the gripper state, or an error naming the failure (object
/// absent, empty grasp, unreachable, no robot).
using grasp_actor = caf::typed_actor<
  ping_iface, caf::replies_to<grasp_atom, std::string>::with<gripper_state>,
  // Opens where the gripper is; the reply says what the object did.
  caf::replies_to<release_atom>::with<gripper_state>>;

/// Closed-loop align and insert of the held object into a target (object
/// id): vision offset + forward model -> new PMP goal, until aligned; then
/// descends and releases.
using align_actor = caf::typed_actor<
  ping_iface,
  caf::replies_to<align_atom, std::string, std::string>::with<align_report>>;

/// RGB-D grabber -> 2D detection -> 6D pose.
using vision_actor = caf::typed_actor<
  ping_iface, caf::replies_to<detect_atom>::with<std::vector<object_pose>>,
  // The part in the fingers, fitted to the faces the camera sees.
  caf::replies_to<held_query>::with<object_pose>>;

/// The simulated cell: loads scenes, renders what its camera sees.
using world_actor = caf::typed_actor<
  ping_iface, caf::replies_to<grab_atom>::with<rgbd_image>,
  // The simulated robot: follows a timed trajectory (one control period
  // per tick, its own), reports its joints, moves its gripper; stop halts
  // a running trajectory where the arm is (its request fails, interrupted)
  // and replies where the arm rests.
  caf::replies_to<joint_trajectory>::with<joint_state>,
  caf::reacts_to<period_atom>, caf::replies_to<stop_atom>::with<joint_state>,
  caf::replies_to<state_atom>::with<joint_state>,
  caf::replies_to<gripper_command>::with<gripper_state>,
  // Loads scene NAME with perturbation seed S; replies the object count.
  caf::replies_to<load_atom, std::string, uint32_t>::with<uint32_t>,
  // Faults for the stories (`world remove`, `world put` at the console):
  // takes object ID out of the cell; puts a new object of KIND on the
  // table at (x, y) m, turned by yaw rad, and replies its id.
  caf::replies_to<remove_atom, std::string>::with<std::string>,
  caf::replies_to<put_atom, std::string, double, double,
                  double>::with<std::string>,
  // The cell now, without a frame (the live view's).
  caf::replies_to<snapshot_atom>::with<cell_snapshot>>;

/// The observer (docs/observer.md): takes one user goal at a time, answers
/// at once with goal_accepted (or errc::busy while a goal runs, errc::
/// unknown_word for words it does not know), then sends goal_progress to
/// the given actor (the console; a request's sender may be a supervisor's
/// front) until done or failed. A user_answer answers its prompt.
using observer_actor =
  caf::typed_actor<ping_iface,
                   caf::replies_to<user_goal, caf::actor>::with<goal_accepted>,
                   caf::reacts_to<user_answer>,
                   // A copy of every goal's progress to this actor too,
                   // until it is gone (the live view's; asking again is
                   // harmless).
                   caf::reacts_to<watch_atom, caf::actor>,
                   // The user's stop: the running goal fails, the arm
                   // halts; replies what was stopped, where the arm is.
                   caf::replies_to<stop_atom>::with<std::string>,
                   // Its own timers: goal N's deadline passed; the user
                   // did not answer goal N's prompt K in time.
                   caf::reacts_to<deadline_atom, uint32_t>,
                   caf::reacts_to<deadline_atom, uint32_t, uint32_t>>;

/// Object property collector: what and where.
using opc_actor =
  caf::typed_actor<ping_iface, caf::replies_to<scene_atom>::with<scene>,
                   // What it knows from its last look, without a new one.
                   caf::replies_to<known_atom>::with<scene>>;

/// The live view (docs/view.md): serves the page and the Foxglove
/// WebSocket, follows every goal (the observer's copies of its progress)
/// and asks the others on its own timers (fast: the cell; slow: the rest).
using view_actor = caf::typed_actor<ping_iface, caf::reacts_to<goal_progress>,
                                    caf::reacts_to<period_atom>,
                                    caf::reacts_to<period_atom, bool>>;

} // namespace darwin
