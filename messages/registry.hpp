#pragma once
/// @file
/// Registers darwin's messages and error category with an actor system
/// configuration. Every darwin process calls this before starting CAF.

#include <string>

#include <caf/fwd.hpp>

namespace darwin {

/// Adds the type-ID block `darwin` and the "darwin" error category.
void add_message_types(caf::actor_system_config& cfg);

/// Renders an error for people: "darwin::unreachable_target: <context>",
/// also for CAF's own categories ("system::request_timeout").
std::string describe(const caf::error& e);

} // namespace darwin
