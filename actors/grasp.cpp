/// @file
/// grasp (the manual's Grasp module): reaches the object where vision sees
/// it, closes, checks opening and current, lifts, checks again: the steps
/// of io::plan_grasp, run one after the other. Every
/// failure is a clear error naming it; none hangs.

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <caf/typed_event_based_actor.hpp>

#include "actors/acting_common.hpp"
#include "actors/cell_messages.hpp"
#include "actors/lookup.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/robot/grasp_plan.hpp"

namespace darwin {

namespace {

using namespace acting;

// -- grasp --------------------------------------------------------------------

using grasp_promise = joined_promise<gripper_state>;

struct grasp_state {
  service_info info;
  std::shared_ptr<const cell_bundle> bundle;
  /// The grasp in progress (its object and callers), if any.
  std::string running_id;
  std::optional<grasp_promise> running;
  /// The object this service's last grasp left in the fingers ("" none or
  /// not known): a grasp of it again, while the fingers still hold, is
  /// answered at once (a retry of a grasp that ended unseen).
  std::string held;
};

using grasp_impl = traced_actor<grasp_state, grasp_actor::base>;

// Why object `id` with its grasp point at `at` (world) is out of the
// grasp's reach: not over the task workspace.
std::optional<std::string> out_of_reach(const cell_bundle& b,
                                        const std::string& id,
                                        const Eigen::Vector3d& at) {
  for (int i = 0; i < 2; ++i)
    if (at[i] < b.workspace_min[i] || at[i] > b.workspace_max[i]) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "%s is out of reach: its grasp point (%.0f, %.0f) mm lies "
                    "outside %s's task workspace (x %.0f..%.0f, y %.0f..%.0f "
                    "mm), where grasps are made; push it closer or move it",
                    id.c_str(), at.x() * 1e3, at.y() * 1e3, b.robot.c_str(),
                    b.workspace_min.x() * 1e3, b.workspace_max.x() * 1e3,
                    b.workspace_min.y() * 1e3, b.workspace_max.y() * 1e3);
      return std::string(buf);
    }
  return std::nullopt;
}

using steps_ptr = std::shared_ptr<const std::vector<io::grasp_step>>;

// Runs step i of a grasp, then the next; delivers the gripper's last state
// (with the robot time of the grasp's motions) after the last, or the first
// failure.
void run_step(grasp_impl* self, const node_context_ptr& ctx, grasp_promise rp,
              std::shared_ptr<const cell_bundle> b, steps_ptr steps,
              std::size_t i, std::string id, gripper_state last,
              double motion_s, std::shared_ptr<std::vector<double>> joints) {
  if (i == steps->size()) {
    last.motion_s = motion_s;
    rp.deliver(last);
    return;
  }
  const auto& step = (*steps)[i];
  auto next = [=](gripper_state g, double more_s = 0) {
    run_step(self, ctx, rp, b, steps, i + 1, id, std::move(g),
             motion_s + more_s, joints);
  };
  using k = io::grasp_step::kind;
  switch (step.what) {
  case k::open:
    gripper(self, ctx, rp, gripper_action::open,
            [next](gripper_state& g) { next(g); });
    return;
  case k::move:
    // Turned across the object once the arm's joints over it are known.
    move_tcp(
      self, ctx, rp, *b, step.tcp_m, id, step.text,
      [next, last, joints](pmp_reply& r) {
        *joints = r.joints_rad;
        next(last, r.motion_s);
      },
      wrist_turning(*b, *joints, step.closing_yaw));
    return;
  case k::close:
  case k::check: {
    const bool close = step.what == k::close;
    const std::string text = step.text;
    gripper(self, ctx, rp, close ? gripper_action::close : gripper_action::stop,
            [rp, next, close, text](gripper_state& g) mutable {
              if (g.holding) {
                next(g);
                return;
              }
              std::string why = text;
              if (close) {
                char buf[96];
                std::snprintf(buf, sizeof buf,
                              ": the fingers closed to %.1f mm at %.2f A",
                              g.width_m * 1e3, g.current_a);
                why += buf;
              }
              rp.deliver(make_error(errc::grasp_failed, why));
            });
    return;
  }
  }
}

// Grasps `id` where the OPC sees it: the steps of io::plan_grasp.
void start_grasp(grasp_impl* self, const node_context_ptr& ctx,
                 grasp_promise rp, const std::string& id) {
  auto b = self->state.bundle;
  ask_service<svc::opc>(
    self, rp, errc::unavailable, "grasp needs the opc service",
    [self, ctx, rp, b, id](scene& s) mutable {
      const auto* o = find_object(s, id);
      if (o == nullptr) {
        rp.deliver(make_error(errc::not_found, "no '" + id
                                                 + "' in the scene (it "
                                                   "sees "
                                                 + seen_list(s) + ")"));
        return;
      }
      auto m = b->models.find(o->object_class);
      if (m == b->models.end()) {
        rp.deliver(make_error(errc::not_supported,
                              "no model of '" + o->object_class + "'"));
        return;
      }
      const Eigen::Vector3d at = from_pose(o->X_world_object) * m->second.grasp;
      if (auto why = out_of_reach(*b, id, at)) {
        rp.deliver(make_error(errc::unreachable_target, *why));
        return;
      }
      const Eigen::Matrix3d R = from_pose(o->X_world_object).linear();
      auto steps = std::make_shared<const std::vector<io::grasp_step>>(
        io::plan_grasp(id, at, {}, std::atan2(R(1, 0), R(0, 0))));
      run_step(self, ctx, rp, b, steps, 0, id, gripper_state{}, 0,
               std::make_shared<std::vector<double>>());
    },
    scene_atom::value);
}

grasp_actor::behavior_type grasp_behavior(grasp_impl* self,
                                          node_context_ptr ctx) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](grasp_atom,
                const std::string& id) -> caf::result<gripper_state> {
      auto& st = self->state;
      // (An error returned after make_response_promise would never be
      // delivered: the check comes first.)
      const bool busy = st.running && st.running->pending();
      if (busy && st.running_id != id)
        return make_error(errc::busy, "grasp is busy grasping " + st.running_id
                                        + "; ask again when it has answered");
      auto caller = self->make_response_promise<gripper_state>();
      if (busy) {
        st.running->join(caller);
        return caller;
      }
      grasp_promise rp{caller, [self, id](const gripper_state* g) {
                         self->state.held = g && g->holding ? id : "";
                         self->state.running.reset();
                       }};
      st.running_id = id;
      st.running = rp;
      if (st.held == id) {
        // Held already, if the fingers still say so: nothing moves.
        gripper(self, ctx, rp, gripper_action::stop,
                [self, ctx, rp, id](gripper_state& g) mutable {
                  if (g.holding) {
                    g.motion_s = 0;
                    rp.deliver(g);
                    return;
                  }
                  self->state.held.clear();
                  start_grasp(self, ctx, rp, id);
                });
        return caller;
      }
      start_grasp(self, ctx, rp, id);
      return caller;
    },
    [self, ctx](release_atom) -> caf::result<gripper_state> {
      self->state.held.clear();
      auto rp = self->make_response_promise<gripper_state>();
      gripper(self, ctx, rp, gripper_action::open,
              [rp](gripper_state& g) mutable { rp.deliver(g); });
      return rp;
    },
  };
}

} // namespace

service_descriptor grasp_descriptor() {
  return describe_service<svc::grasp>(
    "reaches, closes on and lifts an object the OPC sees, monitored by the "
    "fingers' position and force",
    cell_service<grasp_actor, grasp_state>(svc::grasp::name, grasp_behavior),
    in_cell::yes);
}

} // namespace darwin
