#pragma once
/// @file
/// The console's replies as text, and the PMP command's conversion at this
/// edge: the typed messages carry SI units (metres, radians), the console
/// prints millimetres and degrees. Pure functions of the replies.

#include <map>
#include <string>
#include <vector>

#include "io/rpc/pmp_text.hpp"
#include "messages/messages.hpp"

namespace darwin::cli {

/// Every service's health, one line each after the node's.
std::string report_text(const node_report& r);

/// The `peers` table: one line per peer node ("  action (127.0.0.1:7403):
/// up - pmp, robot_io", "lost 1 time(s): ..."), or that there are none.
std::string peers_text(const std::vector<peer_status>& peers);
/// A word's stimulus code.
std::string code_text(const word_code& c);
/// A plan as its verbs and the names of their objects (`names`: hub code ->
/// word; "?" for a code not there), exploration steps in brackets.
std::string
plan_text(const plan& p,
          const std::map<std::vector<uint16_t>, std::string>& names);
/// The name of action slot a (rea, grsp, ...; the number past the 12).
std::string action_name(int a);
/// What the OPC sees: each object's place (mm), yaw (deg) and confidence,
/// then the events.
std::string scene_text(const scene& s);
/// The gripper's width, current and load, and the last release's outcome.
std::string gripper_text(const gripper_state& g);
/// An insertion's outcome.
std::string align_text(const align_report& r);
/// The robot's joints in degrees.
std::string joints_text(const joint_state& s);
/// The memory's version, episodes, density and recalls.
std::string memory_text(const memory_stats& s);

/// A goal's progress as the console tells its story: the observer's and
/// the memory's lines, steps indented by sub-goal depth.
std::string progress_text(const goal_progress& p);

/// The text RPC's command as a typed request (mm and deg become SI).
pmp_request pmp_request_of(const io::pmp_command& c);
/// The typed reply as the text RPC's answer (SI becomes mm and deg).
io::pmp_answer pmp_answer_of(const pmp_reply& r);

} // namespace darwin::cli
