#pragma once
/// @file
/// A service, declared once next to its actor: its name and typed handle
/// (messages/services.hpp), its options (the service's header), what it
/// is for, and its factory. From the one list of descriptors
/// (actors/services.cpp) come the node's service table, the directory's
/// remote fronts, the cell's services, the CAF option groups and the
/// options table of `darwin options` and docs/running.md.
///
/// A service file ends with its descriptor:
/// ```
/// service_descriptor hubs_descriptor() {
///   return describe_service<svc::hubs, hubs_options>(
///     "word encoding, the hubs' maps and retro-activation", factory);
/// }
/// ```

#include <string>
#include <vector>

#include "actors/node.hpp"
#include "actors/options.hpp"
#include "actors/remote_front.hpp"
#include "messages/services.hpp"

namespace darwin {

/// Does the service drive the simulated cell's robot (and so needs the
/// PMP's robot to be the cell's)?
enum class in_cell : bool { no = false, yes = true };

/// The descriptor of service S (a tag of messages/services.hpp) whose
/// options are the structs Options...
template <class S, class... Options>
service_descriptor describe_service(std::string summary,
                                    service_factory factory,
                                    in_cell cell = in_cell::no) {
  service_descriptor d;
  d.name = S::name;
  d.summary = std::move(summary);
  d.options = {option_block::of<Options>()...};
  d.cell = cell == in_cell::yes;
  d.factory = std::move(factory);
  d.remote = spawn_remote_front<typename S::handle>;
  return d;
}

} // namespace darwin
