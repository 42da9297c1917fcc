#pragma once
/// @file
/// The simulated cell's options (actors/world.cpp), and the camera's
/// (actors/vision.cpp): the cell's services (robot_io, grasp, align, the
/// observer) read the same scene.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "actors/options.hpp"
#include "io/world/cell.hpp"

namespace darwin {

struct world_options {
  /// kinematic (attach on grasp, insertion by tolerance, ray-cast frames)
  /// or mujoco (contacts, friction, gravity, MuJoCo-rendered frames).
  io::cell_engine engine = io::cell_engine::kinematic;
  std::string scene = "fuse_box"; ///< config/scenes/NAME or a path
  uint32_t seed = 0;              ///< perturbation seed (0: none)
  /// Faults of the simulated cell (io::world::faults): objects taken out
  /// when the cell opens, objects moved out of reach, the share of grasps
  /// that slip, their seed.
  std::vector<std::string> missing;
  std::vector<std::string> out_of_reach;
  uint32_t grasp_slip_percent = 0;
  uint32_t fault_seed = 1;
  /// The physics cell's settings (io::physics_options, docs/physics.md).
  uint32_t timestep_us = 1000;
  uint32_t clearance_um = 1000;
  uint32_t chamfer_um = 1000;
  uint32_t grip_force_n = 8;
  bool real_time = false;
  /// How much of a trajectory the cell runs per message: a stop halts the
  /// arm within one such period.
  uint32_t control_period_us = 4000;

  template <class F>
  void each(F&& f) {
    constexpr int64_t any = std::numeric_limits<uint32_t>::max();
    f(engine, {"world.engine",
               "the cell's engine: kinematic (no dynamics: attach on grasp, "
               "insertion by a tolerance rule; fast) or mujoco (contacts, "
               "friction and gravity; frames rendered with the arm in view)"});
    f(scene, {"world.scene", "the simulated cell's scene (config/scenes/NAME "
                             "or a path)"});
    f(seed,
      option_meta{"world.seed", "perturbation seed of the scene (0: none)"}.in(
        0, any));
    f(missing,
      {"world.missing", "objects of the scene taken out when the cell opens "
                        "(a fault for stories and benchmarks: [\"fuse#1\"])"});
    f(out_of_reach,
      {"world.out-of-reach",
       "objects of the scene moved 5-25 mm past the far edge of the robot's "
       "task workspace when the cell opens (drawn from world.fault-seed; "
       "same y and yaw): out of the grasp's reach, pushable back"});
    f(grasp_slip_percent,
      option_meta{"world.grasp-slip-percent",
                  "the share of grasps that slip out of the fingers (the "
                  "fingers close on nothing), drawn from world.fault-seed"}
        .in(0, 100));
    f(fault_seed, option_meta{"world.fault-seed",
                              "the seed of the cell's faults: a restarted "
                              "world meets the same ones again"}
                    .in(0, any));
    f(control_period_us,
      option_meta{"world.control-period-us",
                  "the cell's control period: how much of a trajectory it "
                  "runs before it reads its messages again (a stop halts "
                  "the arm within one), us of robot time"}
        .in(500, 100000));
    f(timestep_us,
      option_meta{"world.timestep-us", "the physics' step (mujoco engine), us"}
        .in(100, 5000));
    f(clearance_um,
      option_meta{"world.clearance-um",
                  "how much wider than the fuse a hole's cavity is, both "
                  "sides together (mujoco engine), um"}
        .in(50, 5000));
    f(chamfer_um,
      option_meta{"world.chamfer-um",
                  "the 45-degree chamfer round each hole's entry, its width "
                  "(mujoco engine; 0: a sharp edge), um"}
        .in(0, 4000));
    f(grip_force_n, option_meta{"world.grip-force-n",
                                "the fingers' force limit (mujoco engine), N"}
                      .in(1, 200));
    f(real_time, {"world.real-time",
                  "pace the physics to the wall clock, for people watching "
                  "(mujoco engine; else as fast as it steps)"});
  }
};

struct vision_options {
  std::string camera = "carmine"; ///< config/cameras/NAME or a path
  /// "world" (frames from the world service), a directory of recorded
  /// frames (BOP-like), tcp://HOST:PORT or openni[:URI].
  std::string source = "world";
  /// A directory: every frame vision uses is written there (BOP-like, as
  /// a recorded source reads it) with what it saw drawn on it.
  std::string record;

  template <class F>
  void each(F&& f) {
    f(camera, {"vision.camera", "the camera file (config/cameras/NAME or a "
                                "path)"});
    f(record,
      {"vision.record", "a directory: every frame vision uses is written there "
                        "(rgb/, depth/ and scene_camera.json, which "
                        "darwin.vision.source replays) and seen/ with the "
                        "detections drawn (\"\": none; costs a PNG encoding a "
                        "frame)"});
    f(source, {"vision.source",
               "\"world\" (frames from the world service), a directory of "
               "recorded frames, tcp://HOST:PORT (a darwin controller-sim's "
               "camera), or openni[:URI or FILE.oni] (a real sensor through "
               "OpenNI2)"});
  }
};

} // namespace darwin
