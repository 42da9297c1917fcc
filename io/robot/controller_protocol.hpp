#pragma once
/// @file
/// The robot controller line protocol (version 2). Its ends: the
/// simulated controller's session (io/robot/controller_session.hpp, `darwin
/// controller-sim`) and the blocking client robot_io uses to drive any
/// controller that speaks it (io/robot/controller_client.hpp). One command per
/// line, one reply line per command; numbers in SI units (rad, s, m, A);
/// replies start with `ok` or with `err CODE message`. docs/protocols.md has
/// the whole protocol.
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
/// a lease taken by an authenticated client at its hello (or its first
/// motion) while no one holds it, released when it disconnects or after
/// `lease_timeout_s` without a command; others get `err busy` naming the
/// holder; the third wrong token closes the connection. Every trajectory point
/// is checked against the URDF's position, velocity and acceleration limits and
/// for finite, strictly increasing times before the arm moves (`err
/// invalid_argument point K: JOINT ...`); a `move` is timed within the
/// limits. A connection that drops mid-trajectory stops the arm at the last
/// point that arrived.

#include <string>

#include "io/robot/robot_backend.hpp"

namespace darwin::io {

/// Failure talking to a controller, with its errc (connection_lost,
/// hardware_failure, invalid_argument, ...): a robot backend's error.
class controller_error : public robot_error {
public:
  using robot_error::robot_error;
};

/// A name on the wire: `-` stands for an empty one.
inline std::string name_or_dash(const std::string& s) {
  return s.empty() ? "-" : s;
}
inline std::string undash(const std::string& s) {
  return s == "-" ? "" : s;
}

} // namespace darwin::io
