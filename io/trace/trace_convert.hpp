#pragma once
/// @file
/// Turns a recorded trace into views people and tools read.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "messages/trace_record.hpp"

namespace darwin::io {

/// Chrome trace event format (loads in Perfetto and chrome://tracing): one
/// process per node, one thread per actor, a short slice per processed
/// message, and flow arrows from each request to its response.
std::string to_perfetto(const std::vector<trace_record>& records);

/// A Mermaid sequence diagram: requests as solid arrows, responses dashed,
/// asynchronous messages open-headed, supervisor events as notes. At most
/// `max_messages` records are drawn; the rest are counted in a final note.
std::string to_mermaid(const std::vector<trace_record>& records,
                       std::size_t max_messages = 300);

/// The records of user goal `goal` alone: from the user_goal request the
/// observer answered with that goal's acceptance to the goal's done or
/// failed progress, without the directory's lookups and their replies.
/// Throws std::invalid_argument when the trace holds no such goal (naming
/// the goals it holds).
std::vector<trace_record> goal_records(const std::vector<trace_record>& records,
                                       uint32_t goal);

/// The actor's display name: "pmp#12@cell" -> "pmp@cell".
std::string display_name(const std::string& actor);

} // namespace darwin::io
