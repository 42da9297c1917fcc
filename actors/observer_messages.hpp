#pragma once
/// @file
/// The observer's translations between its core (io/observer/goal.hpp,
/// plain values) and the typed messages of the services it drives (the
/// OPC's scene, memory's plans, the PMP's, grasp's and align's replies),
/// and how it reads an error. Pure functions; internal to the actors layer.

#include <map>
#include <string>
#include <vector>

#include "actors/acting_common.hpp"
#include "actors/observer.hpp"
#include "io/observer/goal.hpp"
#include "io/world/world.hpp"
#include "messages/messages.hpp"

namespace caf {
class error;
} // namespace caf

namespace darwin::observer_messages {

/// Whether an error means the service was lost (crashed, restarting, gone,
/// too slow: CAF's own errors, unavailable, timeout, escalated,
/// connection_lost, internal), not that the primitive failed.
bool is_loss(const caf::error& e);
/// The error's code: darwin's own exactly, CAF's request timeout as
/// timeout, any other of CAF's as internal.
errc code_of(const caf::error& e);

/// The observer's options as its core's, the reach within the cell's
/// task workspace.
io::observer::goal_options goal_options_of(const observer_options& o,
                                           const acting::cell_bundle& b);

/// What the OPC saw, for the goal, with each object's size from its
/// model (when `models` knows its kind).
std::vector<io::observer::seen_object>
seen_of(const scene& s, const std::map<std::string, io::object_model>& models);
/// An executed push stroke of the fingertips from c.from_m to c.to_m
/// (tool down where the cell's robot has the couplings).
pmp_request push_of(const io::observer::command& c,
                    const acting::cell_bundle& b);

io::observer::outcome pmp_outcome(const pmp_reply& r, const std::string& what);
/// Inserted: ok, with the align's account and the simulator's truth (for
/// people to check); else failed with the align's reason.
io::observer::outcome align_outcome(const align_report& r);

/// A core report as the message to the goal's client; done and failed get
/// the goal's robot time and wall time.
goal_progress progress_of(uint32_t goal, io::observer::report r, double robot_s,
                          double wall_s);

} // namespace darwin::observer_messages
