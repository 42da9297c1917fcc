#pragma once
/// @file
/// darwin's error codes, carried across actor boundaries as caf::error with
/// the category atom "darwin" and a context string.

#include <cstdint>
#include <string>

#include <caf/atom.hpp>
#include <caf/error.hpp>
#include <caf/make_message.hpp>

namespace darwin {

/// Errors that darwin actors return as values (never as exceptions).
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
};

/// The error category atom for darwin::errc.
constexpr caf::atom_value errc_category = caf::atom("darwin");

/// Name of an error code, e.g. "unreachable_target".
const char* to_string(errc x);

/// Builds a caf::error from a code alone.
caf::error make_error(errc x);

/// Builds a caf::error carrying a human-readable context.
caf::error make_error(errc x, std::string context);

/// True if `e` carries darwin error code `x`.
bool is(const caf::error& e, errc x);

} // namespace darwin
