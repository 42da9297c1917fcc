#pragma once
/// @file
/// Factories of the services each module offers (one per actors/*.cpp).

#include "actors/node.hpp"

namespace darwin {

/// Word encoding and hubs (actors/hubs.cpp).
service_factory hubs_service();

/// The neural PMP (actors/pmp.cpp). Loads the robot and its body-schema
/// model when the node starts: a missing or corrupt model stops the node
/// with a clear error instead of a crash loop.
service_factory pmp_service();

/// The episodic memory (actors/memory.cpp). Seeds an empty memory
/// directory from the shipped one and loads the version in use when the
/// node starts; every store is persisted before it is acknowledged.
service_factory memory_service();

/// The simulated cell (actors/world.cpp): owns io::world, moves its arm,
/// renders RGB-D frames through the configured camera.
service_factory world_service();

/// Vision (actors/vision.cpp): frames (the world service, recorded frames,
/// a controller's camera or an OpenNI2 sensor) -> detection -> 6D poses,
/// from pixels only.
service_factory vision_service();

/// The object property collector (actors/opc.cpp): what and where per
/// object, with appeared / moved / vanished events.
service_factory opc_service();

/// Robot I/O with posture control (actors/robot_io.cpp), grasp
/// (actors/grasp.cpp) and align (actors/align.cpp), on the simulated
/// cell's world service.
service_factory robot_io_service();
service_factory grasp_service();
service_factory align_service();

/// The observer (actors/observer.cpp, docs/observer.md): one user goal at a
/// time, planned from memory and run through the cell's services.
service_factory observer_service();

} // namespace darwin
