#pragma once
/// @file
/// darwin's error codes, one enum for every layer: io's backends throw
/// them (io::coded_error), the observer's core judges outcomes by them,
/// and the actors carry them as caf::error (messages/errc.hpp). No CAF
/// here. Names are for people and for the text protocols; a name read
/// back gives its code exactly (errc_named).

#include <cstdint>
#include <string_view>

namespace darwin {

/// Errors that darwin returns as values (never as exceptions between
/// actors). New codes go at the end: the numbers travel between nodes.
enum class errc : uint8_t {
  none = 0,
  invalid_argument,   ///< a malformed request (sizes, ranges, words)
  unknown_word,       ///< a word the hubs cannot encode
  not_found,          ///< a name, object or file that does not exist
  unavailable,        ///< the service is restarting or its node is gone
  timeout,            ///< a request ran out of its configured time
  unreachable_target, ///< a target outside the learnt workspace
  not_converged,      ///< PMP relaxation ended off the target
  hardware_failure,   ///< robot, gripper or camera reported an error
  connection_lost,    ///< a TCP peer went away mid-operation
  corrupt_data,       ///< a file failed its checksum or format check
  escalated,          ///< a supervisor gave up after its restart limit
  not_supported,      ///< the request is valid but not offered here
  no_relevant_memory, ///< memory has no episode for this context
  persist_failed,     ///< a store could not be written: nothing changed
  grasp_failed,       ///< the fingers closed on nothing, or it slipped out
  internal,           ///< a bug: an actor threw
  unauthorized,       ///< motion without the credential it needs
  busy,               ///< another client holds motion control
  cancelled,          ///< the user gave up (answered 0)
  interrupted,        ///< the user stopped it while it ran (stop)
};

/// The last code: every code is 0..errc_last.
constexpr errc errc_last = errc::interrupted;

/// Name of an error code, e.g. "unreachable_target".
constexpr const char* to_string(errc x) {
  switch (x) {
  case errc::none:
    return "none";
  case errc::invalid_argument:
    return "invalid_argument";
  case errc::unknown_word:
    return "unknown_word";
  case errc::not_found:
    return "not_found";
  case errc::unavailable:
    return "unavailable";
  case errc::timeout:
    return "timeout";
  case errc::unreachable_target:
    return "unreachable_target";
  case errc::not_converged:
    return "not_converged";
  case errc::hardware_failure:
    return "hardware_failure";
  case errc::connection_lost:
    return "connection_lost";
  case errc::corrupt_data:
    return "corrupt_data";
  case errc::escalated:
    return "escalated";
  case errc::not_supported:
    return "not_supported";
  case errc::no_relevant_memory:
    return "no_relevant_memory";
  case errc::persist_failed:
    return "persist_failed";
  case errc::grasp_failed:
    return "grasp_failed";
  case errc::internal:
    return "internal";
  case errc::unauthorized:
    return "unauthorized";
  case errc::busy:
    return "busy";
  case errc::cancelled:
    return "cancelled";
  case errc::interrupted:
    return "interrupted";
  }
  return "unknown";
}

/// The code named `name` ("not_found"); false when no code has that name.
constexpr bool errc_named(std::string_view name, errc& out) {
  for (int k = 0; k <= static_cast<int>(errc_last); ++k) {
    const auto x = static_cast<errc>(k);
    if (name == to_string(x)) {
      out = x;
      return true;
    }
  }
  return false;
}

} // namespace darwin
