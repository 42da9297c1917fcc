#pragma once
/// @file
/// The descriptor of each service this build offers (one per actors/*.cpp;
/// their list is actors/services.cpp).

#include "actors/node.hpp"

namespace darwin {

service_descriptor hubs_descriptor();     ///< actors/hubs.cpp
service_descriptor pmp_descriptor();      ///< actors/pmp.cpp
service_descriptor memory_descriptor();   ///< actors/memory.cpp
service_descriptor world_descriptor();    ///< actors/world.cpp
service_descriptor vision_descriptor();   ///< actors/vision.cpp
service_descriptor opc_descriptor();      ///< actors/opc.cpp
service_descriptor robot_io_descriptor(); ///< actors/robot_io.cpp
service_descriptor grasp_descriptor();    ///< actors/grasp.cpp
service_descriptor align_descriptor();    ///< actors/align.cpp
service_descriptor observer_descriptor(); ///< actors/observer.cpp

} // namespace darwin
