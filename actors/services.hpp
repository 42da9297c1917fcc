#pragma once
/// @file
/// Factories of the services each module offers (one per actors/*.cpp).

#include "actors/node.hpp"

namespace darwin {

/// Word encoding and hubs (actors/hubs.cpp).
service_factory hubs_service();

} // namespace darwin
