/// @file
/// The world service: the simulated cell (io::cell: the kinematic io::world
/// or the MuJoCo cell, darwin.world.engine), its arm moved through
/// the in-process robot backend (io/robot/sim_robot.cpp) and its RGB-D
/// frames rendered by the simulated camera (io::sim_camera).

#include "actors/world.hpp"

#include <cstdio>
#include <memory>
#include <optional>

#include <caf/typed_event_based_actor.hpp>

#include "actors/cell_messages.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/robot/robot_backend.hpp"
#include "io/vision/frame_source.hpp"
#include "io/world/mujoco_cell.hpp"

namespace darwin {

namespace {

struct world_bundle {
  io::camera cam;
  std::string camera_name;
};

io::world::faults faults_of(const node_context& ctx) {
  const auto& c = ctx.options<world_options>();
  io::world::faults f;
  f.missing = c.missing;
  f.grasp_slip = c.grasp_slip_percent / 100.0;
  f.seed = c.fault_seed;
  f.out_of_reach = c.out_of_reach;
  return f;
}

// The fault seed for scene seed `scene` (0 keeps the node's own).
uint32_t mix(uint32_t fault_seed, uint32_t scene) {
  if (scene == 0)
    return fault_seed;
  uint32_t x = fault_seed * 2654435761u ^ (scene + 0x9e3779b9u);
  x ^= x >> 16;
  x *= 2246822519u;
  x ^= x >> 13;
  return x;
}

// A trajectory the cell runs one control period per tick (so that a stop,
// a frame or a state request comes between two periods).
struct motion_job {
  caf::typed_response_promise<joint_state> rp;
  double at = 0;  ///< the trajectory's time reached
  double end = 0; ///< its last point's
};

struct world_state {
  service_info info;
  std::optional<motion_job> motion;
  std::shared_ptr<const world_bundle> bundle;
  std::unique_ptr<io::cell> cell;
  std::unique_ptr<io::robot_backend> arm;
  std::unique_ptr<io::sim_camera> camera;
  node_context_ptr ctx;

  // A cell opened from scene seed `seed`, with the node's faults on it:
  // its frames count from 0 (their noise seeds), as the controller-sim's
  // do after a load, and its slips are drawn from the fault seed mixed
  // with the scene's, so a scene loaded again, also after a restart, meets
  // the same noise and the same slips.
  void open(io::world w, const node_context& ctx, uint32_t seed, bool missing) {
    end_motion("a scene was loaded");
    auto f = faults_of(ctx);
    f.seed = mix(f.seed, seed);
    if (!missing) {
      f.missing.clear();
      f.out_of_reach.clear();
    }
    w.set_faults(f);
    const auto& o = ctx.options<world_options>();
    if (o.engine == io::cell_engine::mujoco) {
      io::physics_options p;
      p.timestep_s = o.timestep_us * 1e-6;
      p.clearance_m = o.clearance_um * 1e-6;
      p.chamfer_m = o.chamfer_um * 1e-6;
      p.grip_force_n = o.grip_force_n;
      p.real_time = o.real_time;
      cell = io::open_mujoco_cell(w, p);
    } else {
      cell = std::make_unique<io::world>(std::move(w));
    }
    arm = io::open_sim_robot(*cell);
    camera = std::make_unique<io::sim_camera>(*cell, bundle->cam, 0);
  }

  // Halts the running trajectory where the arm is; its request fails,
  // interrupted, saying `why`.
  void end_motion(const std::string& why) {
    if (!motion)
      return;
    auto m = std::move(*motion);
    motion.reset();
    cell->halt();
    m.rp.deliver(make_error(
      errc::interrupted, why + ": the arm halted " + seconds(m.at) + " s into "
                           + seconds(m.end) + " s of its trajectory"));
  }
  static std::string seconds(double s) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", s);
    return b;
  }
};

using world_impl = traced_actor<world_state, world_actor::base>;

caf::error moving_error(const world_state& st) {
  return make_error(errc::busy, "the arm is moving: a trajectory of "
                                  + world_state::seconds(st.motion->end)
                                  + " s runs (stop halts it)");
}

caf::error stopped_error(const io::world_error& e) {
  // The arm stops where it was when the bad point came.
  return make_error(errc::hardware_failure,
                    std::string("the simulated robot stopped: ") + e.what());
}

// The running trajectory's next control period; at its end (or a bad
// point) its request is answered, else the next tick is on its way.
void run_period(world_impl* self) {
  auto& st = self->state;
  if (!st.motion)
    return; // a tick after a stop
  auto& m = *st.motion;
  m.at += st.ctx->options<world_options>().control_period_us * 1e-6;
  bool over = false;
  try {
    over = st.cell->advance(m.at);
  } catch (const io::world_error& e) {
    auto rp = std::move(m.rp);
    st.motion.reset();
    rp.deliver(stopped_error(e));
    return;
  }
  if (!over) {
    self->send(self, period_atom::value);
    return;
  }
  auto rp = std::move(m.rp);
  st.motion.reset();
  auto s = state_of(st.cell->robot().name, st.cell->joints());
  s.max_tracking_error_rad = st.cell->max_tracking_rad();
  rp.deliver(std::move(s));
}

world_actor::behavior_type world_behavior(world_impl* self) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self](const joint_trajectory& in) -> caf::result<joint_state> {
      auto& st = self->state;
      if (st.motion)
        return moving_error(st);
      io::timed_trajectory tr;
      for (const auto& p : in.points) {
        tr.t.push_back(p.t);
        tr.q.push_back(Eigen::Map<const Eigen::VectorXd>(
          p.q.data(), static_cast<Eigen::Index>(p.q.size())));
      }
      try {
        st.cell->begin(tr);
      } catch (const io::world_error& e) {
        return stopped_error(e);
      }
      auto rp = self->make_response_promise<joint_state>();
      const double t0 = tr.t.empty() ? 0.0 : tr.t.front();
      st.motion = motion_job{rp, t0, tr.t.empty() ? 0.0 : tr.t.back()};
      run_period(self);
      return rp;
    },
    [self](period_atom) { run_period(self); },
    [self](stop_atom) {
      auto& st = self->state;
      st.end_motion("stopped by the user");
      return state_of(st.cell->robot().name, st.arm->state());
    },
    [self](state_atom) {
      auto& st = self->state;
      return state_of(st.cell->robot().name, st.arm->state());
    },
    [self](const gripper_command& c) -> caf::result<gripper_state> {
      if (self->state.motion && c.action != gripper_action::stop)
        return moving_error(self->state);
      auto& arm = *self->state.arm;
      if (c.action == gripper_action::stop)
        return gripper_of(arm.grip_state());
      auto g = arm.grip(c.action == gripper_action::close);
      auto s = gripper_of(g.reading);
      if (c.action == gripper_action::open)
        s.released = release_of(g.released);
      return s;
    },
    [self](snapshot_atom) {
      auto& st = self->state;
      return snapshot_of(*st.cell, st.bundle->cam, st.bundle->camera_name);
    },
    [self](grab_atom) {
      auto& st = self->state;
      auto f = st.camera->grab();
      return to_message(f, st.bundle->camera_name, st.camera->frames());
    },
    [self](load_atom, const std::string& scene,
           uint32_t seed) -> caf::result<uint32_t> {
      try {
        // Loaded by a benchmark or a story: the node's slip faults apply,
        // its missing and out-of-reach objects (named for the first scene)
        // do not.
        self->state.open(io::load_scene(scene, seed), *self->state.ctx, seed,
                         false);
        return static_cast<uint32_t>(self->state.cell->objects().size());
      } catch (const std::exception& e) {
        return make_error(errc::not_found, e.what());
      }
    },
    [self](remove_atom, const std::string& id) -> caf::result<std::string> {
      if (self->state.motion)
        return moving_error(self->state);
      try {
        self->state.cell->remove_object(id);
        return id;
      } catch (const io::world_error& e) {
        return make_error(errc::invalid_argument, e.what());
      }
    },
    [self](put_atom, const std::string& kind, double x, double y,
           double yaw) -> caf::result<std::string> {
      if (self->state.motion)
        return moving_error(self->state);
      try {
        return self->state.cell->put_object(kind, x, y, yaw);
      } catch (const io::world_error& e) {
        return make_error(errc::invalid_argument, e.what());
      }
    },
  };
}

service_launcher world_launcher(const node_context_ptr& ctx) {
  auto bundle = std::make_shared<world_bundle>();
  const auto& camera = ctx->options<vision_options>().camera;
  const auto& w = ctx->options<world_options>();
  bundle->cam = io::load_camera(io::camera_path(camera));
  bundle->camera_name = camera;
  // Fails early: the scene, and the faults on it.
  io::load_scene(w.scene, w.seed).set_faults(faults_of(*ctx));
  std::shared_ptr<const world_bundle> shared = bundle;
  auto behavior = [shared, ctx, w](world_impl* self) {
    self->state.bundle = shared;
    self->state.ctx = ctx;
    // A restarted cell meets the same faults again, from the same seed.
    self->state.open(io::load_scene(w.scene, w.seed), *ctx, w.seed, true);
    return world_behavior(self);
  };
  return make_service<world_actor, world_state>(svc::world::name,
                                                behavior)(ctx);
}

} // namespace

service_descriptor world_descriptor() {
  return describe_service<svc::world, world_options>(
    "the simulated cell: the arm, gripper and objects of a scene, moved by "
    "robot_io, rendered as RGB-D frames through the configured camera",
    world_launcher, in_cell::yes);
}

} // namespace darwin
