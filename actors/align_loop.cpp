/// @file
/// align's closed loop (manual 7.3.2): the vision-measured offset from the
/// held object's tip to the hole entry plus the forward model's position
/// sets the next PMP goal, until aligned; then it descends and releases.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "actors/align_internal.hpp"
#include "actors/cell_messages.hpp"
#include "actors/lookup.hpp"
#include "actors/services.hpp"
#include "io/robot/align.hpp"
#include "io/robot/grasp_plan.hpp"
#include "io/units.hpp"

namespace darwin::align_internal {

void align_move(align_impl* self, const node_context_ptr& ctx, job_ptr j,
                const Eigen::Vector3d& tcp) {
  const auto& b = *self->state.bundle;
  move_tcp(
    self, ctx, j->rp, b, tcp, j->object, "aligning over " + j->target,
    [self, ctx, j](pmp_reply& r) {
      j->tcp = tcp_of(*self->state.bundle, r);
      j->joints = r.joints_rad;
      j->report.motion_s += r.motion_s;
      align_measure(self, ctx, j);
    },
    wrist_turning(b, j->joints, j->closing_yaw));
}

void align_release(align_impl* self, const node_context_ptr& ctx, job_ptr j) {
  gripper(self, ctx, j->rp, gripper_action::open, [j](gripper_state& g) {
    j->report.released = g.released;
    j->report.inserted = g.released.outcome == "inserted";
    const double h = j->report.height_m;
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "%s after %u correction%s: vision offset %.2f mm "
                  "sideways, %.1f mm %s the entry",
                  j->report.inserted ? "inserted" : "released, not inserted,",
                  j->report.iterations, j->report.iterations == 1 ? "" : "s",
                  j->report.sideways_m / io::mm, std::abs(h) / io::mm,
                  h < 0 ? "below" : "above");
    j->report.why = buf;
    j->rp.deliver(j->report);
  });
}

// One correction, or the descent, or the release, from where vision sees
// the target and the held object's tip.
void align_step(align_impl* self, const node_context_ptr& ctx, job_ptr j,
                const Eigen::Isometry3d& T, const Eigen::Vector3d& tip) {
  const auto& b = *self->state.bundle;
  const auto& P = self->state.params;
  const auto& m = b.models.at(j->target_kind);
  const Eigen::Vector3d entry = T * m.holes[static_cast<std::size_t>(j->hole)];
  const Eigen::Vector3d axis = T.linear().col(2);
  // The fuse's frame sits at its tip (the centre of its bottom face).
  const auto off = io::measure_alignment(entry, axis, tip);
  j->report.sideways_m = off.side.norm();
  if (j->report.iterations == 0)
    j->report.first_sideways_m = j->report.sideways_m;
  j->report.height_m = off.height_m;
  io::align_tolerance tol;
  tol.sideways_m = P.aligned_m;
  const bool aligned =
    io::is_aligned(off, j->descended ? P.release_m : P.hover_m, tol);
  if (aligned && j->descended) {
    align_release(self, ctx, j);
    return;
  }
  // Aligned at the hover height: descend (always allowed); otherwise
  // correct, within the budget.
  if (!aligned && static_cast<int>(j->report.iterations) >= P.max_iterations) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "not aligned after %d corrections: vision still sees "
                  "%.2f mm sideways, %.1f mm %s the entry; the fuse is "
                  "still held",
                  P.max_iterations, off.side.norm() * 1e3,
                  std::abs(off.height_m) * 1e3,
                  off.height_m < 0 ? "below" : "above");
    j->report.why = buf;
    j->rp.deliver(j->report);
    return;
  }
  if (aligned)
    j->descended = true;
  ++j->report.iterations;
  // The measured offset plus where the forward model says the tool is:
  // the next goal (manual 7.3.2).
  const Eigen::Vector3d goal = io::next_tool_goal(
    j->tcp, off, axis, j->descended ? P.release_m : P.hover_m);
  align_move(self, ctx, j, goal);
}

// The held part's tip from `params::held_frames` frames (each with its
// own sensor noise), the median of each axis: one frame's fit is +-0.5 mm
// sideways, and the loop chased that noise.
void measure_held(align_impl* self, const node_context_ptr& ctx, job_ptr j,
                  const Eigen::Isometry3d& T, const held_query& q,
                  const Eigen::Vector3d& predicted,
                  std::shared_ptr<std::vector<Eigen::Vector3d>> tips) {
  ask_service<svc::vision>(
    self, j->rp, errc::unavailable, "align needs vision",
    [self, ctx, j, T, q, predicted, tips](object_pose& h) {
      tips->push_back(from_pose(h.X_world_object).translation());
      if (static_cast<int>(tips->size()) < self->state.params.held_frames) {
        measure_held(self, ctx, j, T, q, predicted, tips);
        return;
      }
      Eigen::Vector3d tip;
      for (int a = 0; a < 3; ++a) {
        std::vector<double> v;
        for (const auto& t : *tips)
          v.push_back(t[a]);
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        tip[a] = v[v.size() / 2];
      }
      // Sideways from what vision fits (across the fingers from their
      // pads, which centre the part); the height from the body model: the
      // part's bottom edge is the pixels the depth drops (vision's height
      // is 1-7 mm off there, the body model's 0.2).
      tip.z() = predicted.z();
      align_step(self, ctx, j, T, tip);
    },
    q);
}

void align_measure(align_impl* self, const node_context_ptr& ctx, job_ptr j) {
  ask_service<svc::vision>(
    self, j->rp, errc::unavailable, "align needs vision",
    [self, ctx, j](std::vector<object_pose>& seen) {
      const auto& b = *self->state.bundle;
      // The target: the object of its kind nearest where the OPC had it;
      // the held object: the one of its kind nearest the tool point.
      const Eigen::Vector3d predicted =
        j->tcp - Eigen::Vector3d{0, 0, j->tip_below_tcp};
      const object_pose *target = nullptr, *held = nullptr;
      double dt = 0.03, dh = 0.03;
      for (const auto& o : seen) {
        const Eigen::Vector3d p{o.X_world_object.p.x, o.X_world_object.p.y,
                                o.X_world_object.p.z};
        if (o.object_class == j->target_kind
            && (p - j->target_pose.translation()).norm() < dt) {
          dt = (p - j->target_pose.translation()).norm();
          target = &o;
        }
        if (o.object_class == j->object_kind && (p - predicted).norm() < dh) {
          dh = (p - predicted).norm();
          held = &o;
        }
      }
      auto not_seen = [j, &seen](const std::string& what,
                                 const Eigen::Vector3d& where) {
        std::string sees;
        for (const auto& o : seen)
          sees += (sees.empty() ? "" : ", ") + o.object_class + " at "
                  + io::format_mm(Eigen::Vector3d{o.X_world_object.p.x,
                                                  o.X_world_object.p.y,
                                                  o.X_world_object.p.z});
        j->rp.deliver(
          make_error(errc::not_found,
                     "align: vision does not see " + what + " within 30 mm of "
                       + io::format_mm(where) + " (it sees "
                       + (sees.empty() ? std::string("nothing") : sees) + ")"));
      };
      // The target as the OPC had it when vision saw its whole top face,
      // before the arm came over it (with the arm above, its shadow and
      // occlusion put the hole 0.3-1.3 mm off, measured); else this frame's.
      if (target == nullptr && !j->target_whole) {
        not_seen(j->target, j->target_pose.translation());
        return;
      }
      const Eigen::Isometry3d T =
        j->target_whole ? j->target_pose : from_pose(target->X_world_object);
      const auto* yaw_from =
        b.tool_down && b.robot_config ? b.robot_config.get() : nullptr;
      if (yaw_from == nullptr || j->joints.size() != yaw_from->chain.dof()) {
        // The table-top pipeline's pose of the held object (the iCub's
        // hand, or before the first reach's joints are known).
        if (held == nullptr) {
          not_seen(j->object, predicted);
          return;
        }
        align_step(self, ctx, j, T,
                   from_pose(held->X_world_object).translation());
        return;
      }
      // Tool down: the part hangs upright, across the fingers' closing
      // direction; its box is fitted to the faces the camera sees.
      held_query q;
      q.object_class = j->object_kind;
      q.predicted_m = vec_of(predicted);
      q.yaw_rad = io::closing_yaw(
                    *yaw_from, Eigen::Map<const Eigen::VectorXd>(
                                 j->joints.data(),
                                 static_cast<Eigen::Index>(j->joints.size())))
                  - M_PI / 2;
      if (b.hand.kind == "two_finger") {
        // The pads, in the part's frame: tool down, a point d below the
        // flange is finger_length - d above the tool point.
        const auto pads = io::pads_of(b.hand);
        const double L = b.hand.finger_length_m;
        q.pads_across_m = j->grip_width_m + 2 * pads.thickness_m;
        q.pads_along_m = pads.width_m;
        q.pads_low_m = j->tip_below_tcp + L - pads.bottom_m;
        q.pads_high_m = j->tip_below_tcp + L - pads.top_m;
        q.pads_grey = pads.grey;
      }
      measure_held(self, ctx, j, T, q, predicted,
                   std::make_shared<std::vector<Eigen::Vector3d>>());
    },
    detect_atom::value);
}

} // namespace darwin::align_internal
