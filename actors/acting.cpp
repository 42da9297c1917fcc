/// @file
/// robot_io (the manual's RobotControl + PostureControl): joint paths in,
/// timed within the robot's limits by posture control, sent to the robot
/// backend (the simulated cell's world service); joint state and gripper
/// through the same backend. A thin handler over io/robot/posture.

#include <caf/typed_event_based_actor.hpp>

#include "actors/ask_service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/robot/posture.hpp"
#include "io/world/world.hpp"

namespace darwin {

namespace {

struct robot_bundle {
  std::string robot;
  io::posture_limits limits;
};

struct robot_io_state {
  service_info info;
  std::shared_ptr<const robot_bundle> bundle;
};

using robot_io_impl = traced_actor<robot_io_state, robot_io_actor::base>;

// Sends `msg` to the robot backend (the world service) and delivers its
// answer to `rp`.
template <class Reply, class Promise, class... Ts>
void via_world(robot_io_impl* self, const node_context_ptr& ctx, Promise rp,
               Ts... msg) {
  ask_service<world_actor>(
    self, ctx, "world", rp, errc::connection_lost,
    "robot_io has no robot: the world service is not reachable",
    [rp](Reply& r) mutable { rp.deliver(std::move(r)); }, std::move(msg)...);
}

robot_io_actor::behavior_type robot_io_behavior(robot_io_impl* self,
                                                node_context_ptr ctx) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](const joint_trajectory& in) -> caf::result<joint_state> {
      const auto& b = *self->state.bundle;
      std::vector<Eigen::VectorXd> path;
      for (const auto& p : in.points)
        path.push_back(Eigen::Map<const Eigen::VectorXd>(
          p.q.data(), static_cast<Eigen::Index>(p.q.size())));
      joint_trajectory timed;
      timed.chain = b.robot;
      timed.joints = b.limits.names;
      try {
        auto tr = io::time_path(path, b.limits);
        for (std::size_t k = 0; k < tr.q.size(); ++k)
          timed.points.push_back(
            {tr.t[k], std::vector<double>(tr.q[k].data(),
                                          tr.q[k].data() + tr.q[k].size())});
      } catch (const io::posture_error& e) {
        return make_error(errc::invalid_argument,
                          std::string("posture control refused the "
                                      "trajectory: ")
                            + e.what());
      }
      auto rp = self->make_response_promise<joint_state>();
      via_world<joint_state>(self, ctx, rp, std::move(timed));
      return rp;
    },
    [self, ctx](state_atom) -> caf::result<joint_state> {
      auto rp = self->make_response_promise<joint_state>();
      via_world<joint_state>(self, ctx, rp, state_atom::value);
      return rp;
    },
    [self, ctx](const gripper_command& c) -> caf::result<gripper_state> {
      auto rp = self->make_response_promise<gripper_state>();
      via_world<gripper_state>(self, ctx, rp, c);
      return rp;
    },
    [self, ctx](stop_atom) -> caf::result<joint_state> {
      // The simulated arm moves a whole trajectory per request: there is
      // nothing in flight to stop; report where it rests.
      auto rp = self->make_response_promise<joint_state>();
      via_world<joint_state>(self, ctx, rp, state_atom::value);
      return rp;
    },
  };
}

} // namespace

service_factory robot_io_service() {
  return [](const node_context_ptr& ctx) -> service_launcher {
    // The robot of the cell: its URDF limits feed posture control.
    auto bundle = std::make_shared<robot_bundle>();
    auto cell = io::load_scene(ctx->world_scene, ctx->world_seed);
    bundle->robot = cell.robot().name;
    bundle->limits = io::limits_of(cell.robot().chain);
    std::shared_ptr<const robot_bundle> shared = bundle;
    auto behavior = [shared, ctx](robot_io_impl* self) {
      self->state.bundle = shared;
      return robot_io_behavior(self, ctx);
    };
    return make_service<robot_io_actor, robot_io_state>("robot_io",
                                                        behavior)(ctx);
  };
}

} // namespace darwin
