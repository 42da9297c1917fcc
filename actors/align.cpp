/// @file
/// align (the observer's Align, manual 7.3.2): the vision-measured offset
/// from the held object's tip to the hole entry plus the forward model's
/// position sets the next PMP goal, until aligned; then it descends and
/// releases. The geometry and the choice of hole are io/robot/align.*.
/// Every failure is a clear error naming it; none hangs.

#include "io/robot/align.hpp"

#include <cmath>
#include <cstdio>

#include <caf/typed_event_based_actor.hpp>

#include "actors/acting_common.hpp"
#include "actors/align_internal.hpp"
#include "actors/cell_messages.hpp"
#include "actors/lookup.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/units.hpp"

namespace darwin {

namespace {

using namespace acting;
using namespace align_internal;

// A retry of the last insertion, which ended unseen: its report when the
// OPC sees the object over the hole it went into; else the usual error.
void answer_inserted(align_impl* self, const job_ptr& j) {
  ask_service<svc::opc>(
    self, j->rp, errc::unavailable, "align needs the opc service",
    [self, j](scene& s) {
      auto& st = self->state;
      const auto* o = find_object(s, j->object);
      const auto* t = find_object(s, j->target);
      bool there = false;
      if (o != nullptr && t != nullptr && st.inserted.hole >= 0) {
        const auto& m = st.bundle->models.at(j->target_kind);
        const auto h = static_cast<std::size_t>(st.inserted.hole);
        const Eigen::Vector3d entry =
          h < m.holes.size() ? from_pose(t->X_world_object) * m.holes[h]
                             : Eigen::Vector3d::Constant(1e9);
        there =
          (from_pose(o->X_world_object).translation() - entry).head<2>().norm()
          < 0.005;
      }
      if (!there) {
        st.inserted_key.clear();
        j->rp.deliver(make_error(errc::invalid_argument,
                                 "align: the gripper holds nothing; grasp "
                                   + j->object + " first"));
        return;
      }
      auto r = st.inserted;
      r.iterations = 0;
      r.motion_s = 0;
      r.why = j->object + " is in " + j->target + " already (" + r.why + ")";
      j->rp.deliver(r);
    },
    scene_atom::value);
}

align_actor::behavior_type align_behavior(align_impl* self,
                                          node_context_ptr ctx) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](align_atom, const std::string& object,
                const std::string& target_spec) -> caf::result<align_report> {
      // Every check on the request before the response promise: an error
      // returned after make_response_promise would never be delivered.
      io::align_target t;
      try {
        t = io::parse_align_target(target_spec);
      } catch (const std::invalid_argument& e) {
        return make_error(errc::invalid_argument, e.what());
      }
      const auto& b = *self->state.bundle;
      const auto object_kind = io::kind_of(object);
      auto om = b.models.find(object_kind);
      auto tm = b.models.find(t.kind);
      if (om == b.models.end() || tm == b.models.end())
        return make_error(errc::not_supported,
                          "align knows no model of '"
                            + (om == b.models.end() ? object_kind : t.kind)
                            + "'");
      if (tm->second.holes.empty())
        return make_error(errc::invalid_argument,
                          "'" + t.id + "' has no holes to insert into");
      if (t.hole >= static_cast<int>(tm->second.holes.size()))
        return make_error(errc::invalid_argument,
                          "'" + t.id + "' has holes 0-"
                            + std::to_string(tm->second.holes.size() - 1)
                            + ", not " + std::to_string(t.hole));
      auto& st = self->state;
      const std::string key = object + " " + target_spec;
      const bool busy = st.running && st.running->pending();
      if (busy && st.running_key != key)
        return make_error(errc::busy, "align is busy with " + st.running_key
                                        + "; ask again when it has answered");
      auto caller = self->make_response_promise<align_report>();
      if (busy) {
        st.running->join(caller);
        return caller;
      }
      auto j = std::make_shared<align_job>();
      j->rp = align_promise{caller, [self, key](const align_report* r) {
                              auto& st = self->state;
                              st.running.reset();
                              if (r && r->inserted) {
                                st.inserted_key = key;
                                st.inserted = *r;
                              }
                            }};
      st.running_key = key;
      st.running = j->rp;
      j->object = object;
      j->object_kind = object_kind;
      j->target = t.id;
      j->target_kind = t.kind;
      j->hole = t.hole;
      j->report.object = object;
      j->report.target = j->target;
      j->tip_below_tcp = om->second.grasp.z();
      gripper(
        self, ctx, j->rp, gripper_action::stop,
        [self, ctx, j](gripper_state& g) {
          auto& st = self->state;
          if (!g.holding && st.inserted_key == st.running_key) {
            // Inserted by the last alignment and let go: that report, if
            // vision still sees the object in that hole.
            answer_inserted(self, j);
            return;
          }
          j->grip_width_m = g.width_m;
          if (!g.holding) {
            j->rp.deliver(make_error(errc::invalid_argument,
                                     "align: the gripper holds nothing; "
                                     "grasp "
                                       + j->object + " first"));
            return;
          }
          ask_service<svc::opc>(
            self, j->rp, errc::unavailable, "align needs the opc service",
            [self, ctx, j](scene& s) {
              const auto* t = find_object(s, j->target);
              if (t == nullptr) {
                j->rp.deliver(
                  make_error(errc::not_found, "no '" + j->target
                                                + "' in the scene (it sees "
                                                + seen_list(s) + ")"));
                return;
              }
              j->target_pose = from_pose(t->X_world_object);
              j->target_whole = t->whole;
              const Eigen::Matrix3d R = j->target_pose.linear();
              j->closing_yaw = std::atan2(R(1, 0), R(0, 0)) + M_PI / 2;
              const auto& m = self->state.bundle->models.at(j->target_kind);
              if (j->hole < 0) {
                // The first hole no seen object sits in.
                std::vector<Eigen::Vector3d> entries, others;
                for (const auto& h : m.holes)
                  entries.push_back(j->target_pose * h);
                for (const auto& o : s.objects)
                  if (o.object_class != j->target_kind)
                    others.push_back(from_pose(o.X_world_object).translation());
                const auto free = io::free_holes(entries, others);
                for (std::size_t k = 0; k < free.size() && j->hole < 0; ++k)
                  if (free[k])
                    j->hole = static_cast<int>(k);
                if (j->hole < 0) {
                  j->rp.deliver(
                    make_error(errc::not_found,
                               "every hole of " + j->target + " is taken"));
                  return;
                }
              }
              j->report.hole = j->hole;
              const Eigen::Vector3d entry =
                j->target_pose * m.holes[static_cast<std::size_t>(j->hole)];
              // Over the hole on the body model alone; vision corrects.
              const Eigen::Vector3d tcp =
                entry
                + Eigen::Vector3d{
                  0, 0, self->state.params.hover_m + j->tip_below_tcp};
              // Turned along the hole from the first move on (the held
              // part's faces then show where the fingers do not cover
              // them): the turn starts from the arm's joints now.
              ask_service<svc::robot_io>(
                self, j->rp, errc::unavailable,
                "align needs the robot_io service",
                [self, ctx, j, tcp](joint_state& now) {
                  j->joints = now.q;
                  align_move(self, ctx, j, tcp);
                },
                state_atom::value);
            },
            scene_atom::value);
        });
      return caller;
    },
  };
}

} // namespace

service_descriptor align_descriptor() {
  return describe_service<svc::align>(
    "aligns the held object over its target from vision and inserts it, "
    "corrected in closed loop",
    cell_service<align_actor, align_state>(svc::align::name, align_behavior),
    in_cell::yes);
}

} // namespace darwin
