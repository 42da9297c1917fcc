#pragma once
/// @file
/// One traced message between two darwin actors. Plain std only: the trace
/// writers in io/ use it without CAF; messages.hpp registers it so that
/// records can travel between nodes for merged timelines.

#include <cstdint>
#include <string>

namespace darwin {

/// A message observed when an actor began to process it.
struct trace_record {
  int64_t time_ns = 0;    ///< system clock, ns since the epoch
  std::string node;       ///< node that processed the message
  std::string sender;     ///< "name#id@node" of the sender, "" if anonymous
  std::string receiver;   ///< "name#id" of the processing actor
  std::string type;       ///< message type, e.g. "pmp_request" or "'ping'"
  std::string kind;       ///< "async", "request" or "response"
  std::string request_id; ///< correlation id "sender_node/sender_id/req"
  std::string content;    ///< short rendering of the content, may be cut
};

/// No CAF type name here on purpose: the header stays CAF-free.
template <class Inspector>
typename Inspector::result_type inspect(Inspector& f, trace_record& x) {
  return f(x.time_ns, x.node, x.sender, x.receiver, x.type, x.kind,
           x.request_id, x.content);
}

} // namespace darwin
