#pragma once
/// @file
/// The descriptor of each service this build offers (one per actors/*.cpp;
/// their one list is messages/services.hpp).

#include "actors/node.hpp"
#include "messages/services.hpp"

namespace darwin {

/// `<tag>_descriptor()`, defined in actors/<tag>.cpp, for every service
/// of messages/services.hpp's list.
#define DARWIN_DECLARE_DESCRIPTOR(tag, handle_type)                            \
  service_descriptor tag##_descriptor();
DARWIN_SERVICES(DARWIN_DECLARE_DESCRIPTOR)
#undef DARWIN_DECLARE_DESCRIPTOR

} // namespace darwin
