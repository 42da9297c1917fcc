#pragma once
/// @file
/// The physics cell's model, written as MJCF from what the kinematic cell
/// knows (its robot's URDF chain, hand, table, object models and poses):
/// no MuJoCo here, so the text is tested and printed (`darwin world mjcf`)
/// without the engine. docs/physics.md says why each setting is there.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/robot/robot_config.hpp"

namespace darwin::io {

class world;

/// The physics' settings (`darwin.world.*`, docs/physics.md).
struct physics_options {
  double timestep_s = 0.001;
  /// How much wider than the part a hole's cavity is (both sides together).
  double clearance_m = 0.001;
  /// The 45-degree chamfer round each hole's entry, its width: a part
  /// this much further off still slides in as it goes down.
  double chamfer_m = 0.001;
  /// The fingers' force limit: what a grasp squeezes with.
  double grip_force_n = 8;
  /// The arm's joint servos: second-order, critically damped, this
  /// bandwidth (sized from the joint-space inertia at the rest posture).
  double servo_hz = 8;
  /// Contact settings for small parts held by friction.
  int noslip_iterations = 4;
  double impratio = 10;
  /// Paces the physics to the wall clock (for people watching).
  bool real_time = false;
};

/// Every moving link's capsule radius and mass: robot.json's "bodies" where
/// given, else estimated - the radius 0.16 of the link's length within
/// [12, 100] mm (a link without length: its neighbour's), the mass that of
/// the capsule at 1200 kg/m^3.
robot_bodies resolved_bodies(const robot_config& r);

/// The gripper's masses (palm, each finger), counted in the total.
struct hand_masses {
  double palm_kg = 0.8, finger_kg = 0.05;
};

/// A hole's cavity (x, y, depth; holder frame, centred on the entry): the
/// footprint of the part it takes (the smallest model without holes) plus
/// the clearance, as deep as that part's insert depth.
Eigen::Vector3d hole_cavity(const world& w, const physics_options& o);

/// The MJCF of the cell `w` with its objects where they are now. Bodies:
/// "arm/N" (N the joint's index), "flange", "finger/l", "finger/r",
/// "obj/ID"; joints: the URDF's names, "finger/l", "finger/r"; the camera
/// "view".
std::string write_cell_mjcf(const world& w, const physics_options& o = {});

/// The robot's mass as written (base, links, gripper), kg.
double modelled_robot_mass(const world& w);

} // namespace darwin::io
