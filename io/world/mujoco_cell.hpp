#pragma once
/// @file
/// The physics engine of the cell (io/world/cell.hpp): MuJoCo steps the
/// arm, the gripper and the objects of a scene with contacts, friction and
/// gravity, and renders the cameras offscreen (OSMesa). Only
/// io/world/mujoco_cell.cpp includes MuJoCo.

#include <memory>

#include "io/world/cell.hpp"
#include "io/world/cell_model.hpp"

namespace darwin::io {

class world;

/// The physics cell of the kinematic cell `w`: its robot, hand, table and
/// objects where they are, its faults (missing and out-of-reach objects as
/// set; a grasp that slips is a grip too weak to hold, drawn from the
/// fault seed). Throws world_error naming MuJoCo's complaint when the model
/// does not compile.
std::unique_ptr<cell> open_mujoco_cell(const world& w,
                                       const physics_options& o = {});

/// The mass of everything that moves in the compiled model of `w` (the
/// arm's links, the gripper, the objects), kg: what the model check
/// compares with robot.json and objects.json.
double compiled_mass_kg(const world& w, const physics_options& o = {});

} // namespace darwin::io
