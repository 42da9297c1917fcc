/// @file
/// grasp (the manual's Grasp module): reaches the object where vision sees
/// it, closes, checks opening and current, lifts, checks again. Every
/// failure is a clear error naming it; none hangs.

#include <cmath>
#include <cstdio>

#include <caf/typed_event_based_actor.hpp>

#include "actors/acting_common.hpp"
#include "actors/ask_service.hpp"
#include "actors/cell_messages.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"

namespace darwin {

namespace {

using namespace acting;

// -- grasp --------------------------------------------------------------------

struct grasp_state {
  service_info info;
  std::shared_ptr<const cell_bundle> bundle;
};

using grasp_impl = traced_actor<grasp_state, grasp_actor::base>;

constexpr double approach_m = 0.05; // above the grasp point before descending
constexpr double lift_m = 0.08;

grasp_actor::behavior_type grasp_behavior(grasp_impl* self,
                                          node_context_ptr ctx) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](grasp_atom,
                const std::string& id) -> caf::result<gripper_state> {
      auto rp = self->make_response_promise<gripper_state>();
      auto b = self->state.bundle;
      ask_service<opc_actor>(
        self, ctx, "opc", rp, errc::unavailable, "grasp needs the opc service",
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
          const Eigen::Vector3d at =
            from_pose(o->X_world_object) * m->second.grasp;
          const Eigen::Vector3d up{0, 0, approach_m};
          gripper(self, ctx, rp, gripper_action::open, [=](gripper_state&) {
            move_tcp(
              self, ctx, rp, *b, at + up, id, "over " + id, [=](pmp_reply&) {
                move_tcp(
                  self, ctx, rp, *b, at, id, "down to " + id, [=](pmp_reply&) {
                    gripper(self, ctx, rp, gripper_action::close,
                            [=](gripper_state& g) mutable {
                              if (!g.holding) {
                                char buf[160];
                                std::snprintf(buf, sizeof buf,
                                              "empty grasp of %s: the fingers "
                                              "closed to %.1f mm at %.2f A",
                                              id.c_str(), g.width_m * 1e3,
                                              g.current_a);
                                rp.deliver(make_error(errc::grasp_failed, buf));
                                return;
                              }
                              const Eigen::Vector3d lift{0, 0, lift_m};
                              move_tcp(
                                self, ctx, rp, *b, at + lift, id,
                                "lifting " + id, [=](pmp_reply&) {
                                  gripper(
                                    self, ctx, rp, gripper_action::stop,
                                    [=](gripper_state& after) mutable {
                                      if (!after.holding)
                                        rp.deliver(make_error(
                                          errc::grasp_failed,
                                          id + " was lost while lifting"));
                                      else
                                        rp.deliver(after);
                                    });
                                });
                            });
                  });
              });
          });
        },
        scene_atom::value);
      return rp;
    },
    [self, ctx](release_atom) -> caf::result<gripper_state> {
      auto rp = self->make_response_promise<gripper_state>();
      gripper(self, ctx, rp, gripper_action::open,
              [rp](gripper_state& g) mutable { rp.deliver(g); });
      return rp;
    },
  };
}

} // namespace

service_factory grasp_service() {
  return [](const node_context_ptr& ctx) -> service_launcher {
    auto shared = load_cell(ctx);
    auto behavior = [shared, ctx](grasp_impl* self) {
      self->state.bundle = shared;
      return grasp_behavior(self, ctx);
    };
    return make_service<grasp_actor, grasp_state>("grasp", behavior)(ctx);
  };
}

} // namespace darwin
