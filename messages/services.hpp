#pragma once
/// @file
/// Each service's name and typed handle, declared once: `lookup<svc::pmp>`
/// (actors/lookup.hpp) finds the PMP as a pmp_actor. The name is the one
/// of a deployment's `actors` list; the directory alone sees it as text.

#include "messages/interfaces.hpp"

namespace darwin::svc {

#define DARWIN_SERVICE(tag, handle_type)                                       \
  struct tag {                                                                 \
    static constexpr const char* name = #tag;                                  \
    using handle = handle_type;                                                \
  }

DARWIN_SERVICE(hubs, hubs_actor);
DARWIN_SERVICE(pmp, pmp_actor);
DARWIN_SERVICE(memory, memory_actor);
DARWIN_SERVICE(world, world_actor);
DARWIN_SERVICE(vision, vision_actor);
DARWIN_SERVICE(opc, opc_actor);
DARWIN_SERVICE(robot_io, robot_io_actor);
DARWIN_SERVICE(grasp, grasp_actor);
DARWIN_SERVICE(align, align_actor);
DARWIN_SERVICE(observer, observer_actor);

#undef DARWIN_SERVICE

} // namespace darwin::svc
