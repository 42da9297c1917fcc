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

/// A darwin error's own words without its code, for a text that says the
/// code apart ("grasp_failed: grasp: the fingers closed on nothing", not
/// "grasp_failed: grasp: darwin::grasp_failed: the fingers ..."); any
/// other error, or one without words, as describe says it.
std::string message_of(const caf::error& e);

/// A digest (16 hex digits) of darwin's message set: every type of the
/// type-ID block with the shape of its fields, and every typed interface.
/// Nodes of one deployment must have the same (actors/directory.cpp
/// refuses a peer whose digest differs).
std::string protocol_digest(const caf::actor_system& sys);

} // namespace darwin
