/// @file
/// A search that did not find its object looks again with the arm out of
/// the camera's way (#34: in the physics cell the arm is in the frames):
/// robot_io takes the arm to the robot's rest posture in joint space,
/// unless it is within 0.01 rad of it already, then the OPC's scene goes
/// to the goal, which finds the object now or fails the step.

#include <cmath>
#include <vector>

#include "actors/observer_requests.hpp"
#include "actors/services.hpp"

namespace darwin::observer_detail {

void look(observer_impl* self, const node_context_ptr& ctx, uint32_t id) {
  ask_for_goal<svc::opc>(self, ctx, false,
                         for_goal<scene>(self, ctx, id,
                                         [self](ob::goal& g, scene& s) {
                                           return g.on_scene(
                                             observer_messages::seen_of(
                                               s, self->state.bundle->models));
                                         }),
                         scene_atom::value);
}

void look_from_rest(observer_impl* self, const node_context_ptr& ctx,
                    uint32_t id) {
  const auto robot = self->state.bundle->robot_config;
  ask_for_goal<svc::robot_io>(
    self, ctx, false,
    [self, ctx, id, robot](joint_state& s) {
      if (!still_running(self, ctx, id))
        return;
      const auto& rest = robot->rest;
      double off = 0;
      for (std::size_t j = 0; j < s.q.size() && j < std::size_t(rest.size());
           ++j)
        off =
          std::max(off, std::abs(s.q[j] - rest[static_cast<Eigen::Index>(j)]));
      if (s.q.size() != std::size_t(rest.size()) || off <= 0.01) {
        look(self, ctx, id);
        return;
      }
      joint_trajectory t;
      t.chain = robot->name;
      for (const auto& j : robot->chain.joints())
        t.joints.push_back(j.name);
      t.points.push_back({0, s.q});
      t.points.push_back(
        {0, std::vector<double>(rest.data(), rest.data() + rest.size())});
      ask_for_goal<svc::robot_io>(
        self, ctx, false,
        [self, ctx, id](joint_state& at) {
          if (!still_running(self, ctx, id))
            return;
          self->state.robot_s += at.duration_s;
          look(self, ctx, id);
        },
        std::move(t));
    },
    state_atom::value);
}

} // namespace darwin::observer_detail
