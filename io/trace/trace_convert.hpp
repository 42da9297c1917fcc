#pragma once
/// @file
/// Turns a recorded trace into views people and tools read.

#include <cstddef>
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

/// The actor's display name: "pmp#12@cell" -> "pmp@cell".
std::string display_name(const std::string& actor);

} // namespace darwin::io
