#pragma once
/// @file
/// Each service's name and typed handle, declared once: `lookup<svc::pmp>`
/// (actors/lookup.hpp) finds the PMP as a pmp_actor. The name is the one
/// of a deployment's `actors` list; the directory alone sees it as text.

#include "messages/interfaces.hpp"

namespace darwin::svc {

/// The services this build offers, each on one line: its tag (the name
/// of a deployment's `actors` list) and its typed handle. Adding a service
/// is this one line and its own file, actors/<tag>.cpp, which defines
/// `service_descriptor <tag>_descriptor()` (its options, summary and
/// factory); every table of a node, the directory and the docs is made
/// from this list (actors/services.cpp).
#define DARWIN_SERVICES(X)                                                     \
  X(hubs, hubs_actor)                                                          \
  X(pmp, pmp_actor)                                                            \
  X(memory, memory_actor)                                                      \
  X(world, world_actor)                                                        \
  X(vision, vision_actor)                                                      \
  X(opc, opc_actor)                                                            \
  X(robot_io, robot_io_actor)                                                  \
  X(grasp, grasp_actor)                                                        \
  X(align, align_actor)                                                        \
  X(observer, observer_actor)                                                  \
  X(view, view_actor)

#define DARWIN_SERVICE_TAG(tag, handle_type)                                   \
  struct tag {                                                                 \
    static constexpr const char* name = #tag;                                  \
    using handle = handle_type;                                                \
  };

DARWIN_SERVICES(DARWIN_SERVICE_TAG)

#undef DARWIN_SERVICE_TAG

} // namespace darwin::svc
