/// @file
/// The acting services (issue: acting):
/// - robot_io (the manual's RobotControl + PostureControl): joint paths in,
///   timed within the robot's limits and the context speed by posture
///   control, sent to the robot backend: the world service (in-process
///   simulated cell) or a TCP controller speaking the darwin-controller line
///   protocol (`darwin controller-sim`, or a bridge to a real controller);
///   joint state and gripper through the same backend.
/// - grasp (the manual's Grasp module): reaches the object where vision
///   sees it, closes, checks opening and current, lifts, checks again.
/// - align (the observer's Align, manual 7.3.2): the vision-measured offset
///   from the fuse tip to the hole entry plus the forward model's position
///   sets the next PMP goal, until aligned; then it descends and releases.
/// Every failure is a clear error naming it; none hangs (every request has
/// the node's timeout).

#include <cmath>
#include <cstdio>

#include <caf/typed_event_based_actor.hpp>

#include "actors/ask_service.hpp"
#include "actors/cell_messages.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/files/token.hpp"
#include "io/robot/align.hpp"
#include "io/robot/controller.hpp"
#include "io/robot/posture.hpp"
#include "io/text/numbers.hpp"
#include "io/world/world.hpp"

namespace darwin {

namespace {

// -- robot_io -----------------------------------------------------------------

struct robot_bundle {
  std::string robot;
  io::posture_limits limits;
  std::string controller; ///< "" world service, else host:port
  std::string token;      ///< the controller's, for motion control
};

struct robot_io_state {
  service_info info;
  std::shared_ptr<const robot_bundle> bundle;
  std::unique_ptr<io::controller_client> ctl;
  bool checked = false; ///< the controller's robot was compared to ours
};

using robot_io_impl = traced_actor<robot_io_state, robot_io_actor::base>;

errc errc_of(const io::controller_error& e) {
  const auto& c = e.code();
  if (c == "connection_lost")
    return errc::connection_lost;
  if (c == "invalid_argument")
    return errc::invalid_argument;
  if (c == "not_found")
    return errc::not_found;
  if (c == "not_supported")
    return errc::not_supported;
  if (c == "unauthorized")
    return errc::unauthorized;
  if (c == "busy")
    return errc::busy;
  return errc::hardware_failure;
}

// Sends `msg` to the world service and delivers its answer to `rp`.
template <class Reply, class Promise, class... Ts>
void via_world(robot_io_impl* self, const node_context_ptr& ctx, Promise rp,
               Ts... msg) {
  ask_service<world_actor>(
    self, ctx, "world", rp, errc::connection_lost,
    "robot_io has no robot: the world service is not reachable",
    [rp](Reply& r) mutable { rp.deliver(std::move(r)); }, std::move(msg)...);
}

// Runs `f` against the TCP controller; its errors become caf errors.
template <class F>
auto via_tcp(robot_io_impl* self, F f) -> caf::result<decltype(f())> {
  auto& st = self->state;
  try {
    if (!st.checked) {
      auto robot = st.ctl->robot();
      if (robot != st.bundle->robot)
        return make_error(errc::invalid_argument,
                          "controller " + st.ctl->address() + " drives robot '"
                            + robot + "', this cell's robot is '"
                            + st.bundle->robot + "'");
      st.checked = true;
    }
    return f();
  } catch (const io::controller_error& e) {
    if (e.code() == "connection_lost")
      st.checked = false;
    return make_error(errc_of(e), e.what());
  }
}

joint_state state_msg(const robot_bundle& b, const Eigen::VectorXd& q,
                      double track) {
  joint_state s;
  s.chain = b.robot;
  s.q.assign(q.data(), q.data() + q.size());
  s.qd.assign(static_cast<std::size_t>(q.size()), 0.0);
  s.stamp_ns = io::trace_sink::now_ns();
  s.max_tracking_error_rad = track;
  return s;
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
      io::timed_trajectory tr;
      try {
        io::posture_options o;
        o.speed = in.speed;
        tr = io::time_path(path, b.limits, o);
      } catch (const io::posture_error& e) {
        return make_error(errc::invalid_argument,
                          std::string("posture control refused the "
                                      "trajectory: ")
                            + e.what());
      }
      if (self->state.ctl)
        return via_tcp(self, [&] {
          double track = 0;
          auto q = self->state.ctl->run(tr.t, tr.q, &track);
          auto s = state_msg(b, q, track);
          s.duration_s = tr.duration_s;
          return s;
        });
      joint_trajectory timed;
      timed.chain = b.robot;
      timed.joints = b.limits.names;
      timed.speed = in.speed;
      for (std::size_t k = 0; k < tr.q.size(); ++k)
        timed.points.push_back(
          {tr.t[k], std::vector<double>(tr.q[k].data(),
                                        tr.q[k].data() + tr.q[k].size())});
      auto rp = self->make_response_promise<joint_state>();
      const double duration = tr.duration_s;
      ask_service<world_actor>(
        self, ctx, "world", rp, errc::connection_lost,
        "robot_io has no robot: the world service is not reachable",
        [rp, duration](joint_state& s) mutable {
          s.duration_s = duration;
          rp.deliver(std::move(s));
        },
        std::move(timed));
      return rp;
    },
    [self, ctx](state_atom) -> caf::result<joint_state> {
      if (self->state.ctl)
        return via_tcp(self, [&] {
          return state_msg(*self->state.bundle, self->state.ctl->state(), 0);
        });
      auto rp = self->make_response_promise<joint_state>();
      via_world<joint_state>(self, ctx, rp, state_atom::value);
      return rp;
    },
    [self, ctx](const gripper_command& c) -> caf::result<gripper_state> {
      if (self->state.ctl)
        return via_tcp(self, [&] {
          if (c.action == gripper_action::stop)
            return gripper_of(self->state.ctl->grip_state());
          auto g = self->state.ctl->grip(c.action == gripper_action::close);
          auto s = gripper_of(g.reading);
          if (c.action == gripper_action::open)
            s.released = release_of(g.released);
          return s;
        });
      auto rp = self->make_response_promise<gripper_state>();
      via_world<gripper_state>(self, ctx, rp, c);
      return rp;
    },
    [self, ctx](stop_atom) -> caf::result<joint_state> {
      if (self->state.ctl)
        return via_tcp(self, [&] {
          return state_msg(*self->state.bundle, self->state.ctl->stop(), 0);
        });
      // The in-process arm runs a whole trajectory per request: nothing is
      // in flight to stop; report where it rests.
      auto rp = self->make_response_promise<joint_state>();
      via_world<joint_state>(self, ctx, rp, state_atom::value);
      return rp;
    },
  };
}

// -- what grasp and align know of the cell
// -------------------------------------

struct cell_bundle {
  std::map<std::string, io::object_model> models;
  double finger_length_m = 0;
  /// The robot has tool-down couplings (the industrial arms): grasp and
  /// align point the tool at the table. Without (the iCub) the hand's
  /// grasp point is the flange itself and reaches leave the wrist to the
  /// PMP's comfort.
  bool tool_down = false;
};

std::shared_ptr<const cell_bundle> load_cell(const node_context_ptr& ctx) {
  auto b = std::make_shared<cell_bundle>();
  auto cell = io::load_scene(ctx->world_scene, ctx->world_seed);
  b->models = cell.models();
  b->finger_length_m = cell.finger_length();
  b->tool_down = !cell.robot().pmp.tool_down.empty();
  if (!b->tool_down && b->finger_length_m > 0)
    throw std::runtime_error(
      "scene '" + ctx->world_scene + "': the hand's tool point is "
      + std::to_string(b->finger_length_m) + " m off the flange, but robot "
      + cell.robot().name
      + " has no tool_down couplings to point it (set finger_length_m 0)");
  return b;
}

vec3 mm_of(const Eigen::Vector3d& m) {
  return {m.x() * 1e3, m.y() * 1e3, m.z() * 1e3};
}

Eigen::Vector3d m_of(const vec3& mm) {
  return Eigen::Vector3d{mm.x, mm.y, mm.z} * 1e-3;
}

// An executed reach that puts the tool point at `tcp` (tool down when the
// robot has the couplings).
pmp_request reach_tcp(const cell_bundle& b, const Eigen::Vector3d& tcp,
                      const std::string& object) {
  pmp_request r;
  r.goal = pmp_goal::reach;
  r.execute = true;
  r.tool_down = b.tool_down;
  r.object_id = object;
  // Tool down: the flange sits the finger length above the fingertips.
  r.target_mm = mm_of(tcp + Eigen::Vector3d{0, 0, b.finger_length_m});
  return r;
}

// The tool point the forward model predicts for a tool-down reply.
Eigen::Vector3d tcp_of(const cell_bundle& b, const pmp_reply& r) {
  return m_of(r.predicted_mm) - Eigen::Vector3d{0, 0, b.finger_length_m};
}

// -- grasp --------------------------------------------------------------------

struct grasp_state {
  service_info info;
  std::shared_ptr<const cell_bundle> bundle;
};

using grasp_impl = traced_actor<grasp_state, grasp_actor::base>;

constexpr double approach_m = 0.05; // above the grasp point before descending
constexpr double lift_m = 0.08;

// Executes a tool-down reach through the PMP; a reach that does not
// converge is an error naming what it was for.
template <class Self, class Promise, class Next>
void move_tcp(Self* self, const node_context_ptr& ctx, Promise rp,
              const cell_bundle& b, const Eigen::Vector3d& tcp,
              const std::string& object, const std::string& what, Next next) {
  ask_service<pmp_actor>(
    self, ctx, "pmp", rp, errc::unavailable, "acting needs the pmp service",
    [rp, what, tcp, next](pmp_reply& r) mutable {
      if (!r.success || !r.executed) {
        rp.deliver(make_error(errc::not_converged,
                              "the PMP did not converge " + what + " at "
                                + io::format_mm(tcp) + ": not executed"));
        return;
      }
      next(r);
    },
    reach_tcp(b, tcp, object));
}

template <class Self, class Promise, class Next>
void gripper(Self* self, const node_context_ptr& ctx, Promise rp,
             gripper_action a, Next next) {
  gripper_command c;
  c.action = a;
  c.width_m = io::world::max_opening_m;
  ask_service<robot_io_actor>(self, ctx, "robot_io", rp, errc::unavailable,
                              "acting needs the robot_io service", next, c);
}

const object_pose* find_object(const scene& s, const std::string& id) {
  for (const auto& o : s.objects)
    if (o.object_id == id)
      return &o;
  return nullptr;
}

std::string seen_list(const scene& s) {
  std::string out;
  for (const auto& o : s.objects)
    out += (out.empty() ? "" : ", ") + o.object_id;
  return out.empty() ? "nothing" : out;
}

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

// -- align --------------------------------------------------------------------

struct align_params {
  double hover_m = 0.006;    ///< fuse tip above the entry while aligning
  double release_m = 0.002;  ///< fuse tip above the entry when released
  double aligned_m = 0.0005; ///< sideways offset (vision) counted aligned
  int max_iterations = 8;
};

struct align_state {
  service_info info;
  std::shared_ptr<const cell_bundle> bundle;
  align_params params;
};

using align_impl = traced_actor<align_state, align_actor::base>;

/// One alignment in progress.
struct align_job {
  caf::typed_response_promise<align_report> rp;
  std::string object, target;
  std::string target_kind, object_kind;
  Eigen::Isometry3d target_pose = Eigen::Isometry3d::Identity();
  int hole = -1;
  Eigen::Vector3d tcp = Eigen::Vector3d::Zero(); ///< forward model, now
  double tip_below_tcp = 0; ///< the held object's grasp height
  bool descended = false;
  align_report report;
};

using job_ptr = std::shared_ptr<align_job>;

void align_measure(align_impl* self, const node_context_ptr& ctx, job_ptr j);

// Executes a correction of the tool point and measures again.
void align_move(align_impl* self, const node_context_ptr& ctx, job_ptr j,
                const Eigen::Vector3d& tcp) {
  const auto& b = *self->state.bundle;
  move_tcp(self, ctx, j->rp, b, tcp, j->object, "aligning over " + j->target,
           [self, ctx, j](pmp_reply& r) {
             j->tcp = tcp_of(*self->state.bundle, r);
             j->report.motion_s += r.motion_s;
             align_measure(self, ctx, j);
           });
}

void align_release(align_impl* self, const node_context_ptr& ctx, job_ptr j) {
  gripper(self, ctx, j->rp, gripper_action::open, [j](gripper_state& g) {
    j->report.released = g.released;
    j->report.inserted = g.released.outcome == "inserted";
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "%s after %u corrections: vision offset %.2f mm sideways, "
                  "%.1f mm above the entry",
                  j->report.inserted ? "inserted" : "released, not inserted,",
                  j->report.iterations, j->report.sideways_mm,
                  j->report.height_mm);
    j->report.why = buf;
    j->rp.deliver(j->report);
  });
}

void align_measure(align_impl* self, const node_context_ptr& ctx, job_ptr j) {
  ask_service<vision_actor>(
    self, ctx, "vision", j->rp, errc::unavailable, "align needs vision",
    [self, ctx, j](std::vector<object_pose>& seen) {
      const auto& b = *self->state.bundle;
      const auto& P = self->state.params;
      // The target: the object of its kind nearest where the OPC had it;
      // the held object: the one of its kind nearest the tool point.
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
        const Eigen::Vector3d tip =
          j->tcp - Eigen::Vector3d{0, 0, j->tip_below_tcp};
        if (o.object_class == j->object_kind && (p - tip).norm() < dh) {
          dh = (p - tip).norm();
          held = &o;
        }
      }
      if (target == nullptr || held == nullptr) {
        std::string sees;
        for (const auto& o : seen)
          sees += (sees.empty() ? "" : ", ") + o.object_class + " at "
                  + io::format_mm(Eigen::Vector3d{o.X_world_object.p.x,
                                                  o.X_world_object.p.y,
                                                  o.X_world_object.p.z});
        const Eigen::Vector3d where =
          target == nullptr
            ? Eigen::Vector3d(j->target_pose.translation())
            : Eigen::Vector3d(j->tcp - Eigen::Vector3d{0, 0, j->tip_below_tcp});
        j->rp.deliver(make_error(
          errc::not_found,
          "align: vision does not see "
            + (target == nullptr ? j->target : j->object) + " within 30 mm of "
            + io::format_mm(where) + " (it sees "
            + (sees.empty() ? std::string("nothing") : sees) + ")"));
        return;
      }
      const auto& m = b.models.at(j->target_kind);
      const Eigen::Isometry3d T = from_pose(target->X_world_object);
      const Eigen::Vector3d entry =
        T * m.holes[static_cast<std::size_t>(j->hole)];
      const Eigen::Vector3d axis = T.linear().col(2);
      // The fuse's frame sits at its tip (the centre of its bottom face).
      const auto off = io::measure_alignment(
        entry, axis, from_pose(held->X_world_object).translation());
      j->report.sideways_mm = off.side.norm() * 1e3;
      if (j->report.iterations == 0)
        j->report.first_sideways_mm = j->report.sideways_mm;
      j->report.height_mm = off.height_m * 1e3;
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
      if (!aligned
          && static_cast<int>(j->report.iterations) >= P.max_iterations) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "not aligned after %d corrections: vision still sees "
                      "%.2f mm sideways, %.1f mm above the entry; the fuse is "
                      "still held",
                      P.max_iterations, off.side.norm() * 1e3,
                      off.height_m * 1e3);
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
    },
    detect_atom::value);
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
      auto j = std::make_shared<align_job>();
      j->rp = self->make_response_promise<align_report>();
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
          if (!g.holding) {
            j->rp.deliver(make_error(errc::invalid_argument,
                                     "align: the gripper holds nothing; "
                                     "grasp "
                                       + j->object + " first"));
            return;
          }
          ask_service<opc_actor>(
            self, ctx, "opc", j->rp, errc::unavailable,
            "align needs the opc service",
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
              align_move(self, ctx, j, tcp);
            },
            scene_atom::value);
        });
      return j->rp;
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
    if (ctx->robot_controller != "world") {
      auto [host, port] = io::parse_endpoint(ctx->robot_controller);
      bundle->controller = host + ":" + std::to_string(port);
      const auto path = ctx->robot_token_file.empty() ? io::default_token_path()
                                                      : ctx->robot_token_file;
      try {
        bundle->token = io::read_token(path);
      } catch (const std::exception& e) {
        throw std::runtime_error(
          std::string("robot_io needs the controller's token for motion: ")
          + e.what()
          + " (darwin controller-sim writes it when it starts; "
            "darwin.robot.token-file names another)");
      }
    }
    std::shared_ptr<const robot_bundle> shared = bundle;
    auto behavior = [shared, ctx](robot_io_impl* self) {
      self->state.bundle = shared;
      if (!shared->controller.empty()) {
        auto [host, port] = io::parse_endpoint(shared->controller);
        // Half the request timeout: the client's deadline expires before
        // the caller's, so the caller hears connection_lost, not timeout.
        self->state.ctl = std::make_unique<io::controller_client>(
          host, port,
          std::chrono::duration_cast<std::chrono::milliseconds>(
            ctx->request_timeout)
            / 2,
          shared->token);
      }
      return robot_io_behavior(self, ctx);
    };
    return make_service<robot_io_actor, robot_io_state>("robot_io",
                                                        behavior)(ctx);
  };
}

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

service_factory align_service() {
  return [](const node_context_ptr& ctx) -> service_launcher {
    auto shared = load_cell(ctx);
    auto behavior = [shared, ctx](align_impl* self) {
      self->state.bundle = shared;
      return align_behavior(self, ctx);
    };
    return make_service<align_actor, align_state>("align", behavior)(ctx);
  };
}

} // namespace darwin
