#pragma once
/// @file
/// darwin's atoms. CAF 0.17 atoms hold at most 10 characters and take no
/// type ID; they are compile-time constants.

#include <caf/atom.hpp>

namespace darwin {

using ping_atom = caf::atom_constant<caf::atom("ping")>;
using lookup_atom = caf::atom_constant<caf::atom("lookup")>;
using register_atom = caf::atom_constant<caf::atom("register")>;
using report_atom = caf::atom_constant<caf::atom("report")>;
using encode_atom = caf::atom_constant<caf::atom("encode")>;
using store_atom = caf::atom_constant<caf::atom("store")>;
using stats_atom = caf::atom_constant<caf::atom("stats")>;
using state_atom = caf::atom_constant<caf::atom("state")>;
using stop_atom = caf::atom_constant<caf::atom("stop")>;
using grasp_atom = caf::atom_constant<caf::atom("grasp")>;
using release_atom = caf::atom_constant<caf::atom("release")>;
using align_atom = caf::atom_constant<caf::atom("align")>;
using scene_atom = caf::atom_constant<caf::atom("scene")>;
using detect_atom = caf::atom_constant<caf::atom("detect")>;
using crash_atom = caf::atom_constant<caf::atom("crash")>;
using restart_atom = caf::atom_constant<caf::atom("restart")>;
/// Debug only (darwin.debug.faults): make a service fail as if it threw.
using fault_atom = caf::atom_constant<caf::atom("fault")>;
using verb_atom = caf::atom_constant<caf::atom("verb")>;
using noun_atom = caf::atom_constant<caf::atom("noun")>;
using explore_atom = caf::atom_constant<caf::atom("explore")>;
using grab_atom = caf::atom_constant<caf::atom("grab")>;
using load_atom = caf::atom_constant<caf::atom("load")>;
using remove_atom = caf::atom_constant<caf::atom("remove")>;
using put_atom = caf::atom_constant<caf::atom("put")>;
/// robot_io: motion is allowed again after a stop.
using resume_atom = caf::atom_constant<caf::atom("resume")>;
/// The world's own: the running trajectory's next control period.
using period_atom = caf::atom_constant<caf::atom("period")>;
/// The observer's own timer: a goal's deadline passed.
using deadline_atom = caf::atom_constant<caf::atom("deadline")>;
/// Between the directories of a deployment's nodes: a peer introduces
/// itself; the table of peers; dial a peer (again); a remote service's
/// handle is (back) up; a request waiting for its node ran out of time.
using hello_atom = caf::atom_constant<caf::atom("hello")>;
using peers_atom = caf::atom_constant<caf::atom("peers")>;
using dial_atom = caf::atom_constant<caf::atom("dial")>;
using up_atom = caf::atom_constant<caf::atom("up")>;
/// The live view's: the world's cell now (cell_snapshot); the OPC's scene
/// as last seen, without a new look; the observer's goals' progress, a
/// copy to a watcher too.
using snapshot_atom = caf::atom_constant<caf::atom("snapshot")>;
using known_atom = caf::atom_constant<caf::atom("known")>;
using watch_atom = caf::atom_constant<caf::atom("watch")>;
using expire_atom = caf::atom_constant<caf::atom("expire")>;

} // namespace darwin
