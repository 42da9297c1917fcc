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

/// One node's trace shifted onto the merged timeline.
struct node_alignment {
  std::string node;
  int64_t offset_ns = 0; ///< added to the node's times
  std::size_t pairs = 0; ///< request/response pairs that bounded it
  std::string reference; ///< the node it was aligned to ("" for the first)
};

/// The traces of several nodes (one node per trace, the first is the
/// reference) as one timeline. Clocks are aligned from the requests between
/// nodes: a request is received after the requester sent it and its
/// response after the responder answered, which bounds each pair of clocks'
/// offset from both sides; the middle of the bounds is taken (0 when they
/// allow it, e.g. one machine). Records are sorted by aligned time.
/// Throws std::invalid_argument for an empty trace or a node given twice.
std::vector<trace_record>
merge_traces(const std::vector<std::vector<trace_record>>& traces,
             std::vector<node_alignment>* alignment = nullptr);

/// The actor's display name: "pmp#12@cell" -> "pmp@cell".
std::string display_name(const std::string& actor);

} // namespace darwin::io
