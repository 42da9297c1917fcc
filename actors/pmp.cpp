/// @file
/// The PMP service (manual 6.4.1): reach requests in, predicted positions
/// and joint angles out, through the learnt body schema. Simulated
/// requests (MSIM 0) predict; executed ones (MSIM 1) start from the robot's
/// measured joints and run through robot_io.

#include "neural/pmp/pmp.hpp"

#include <cmath>
#include <memory>

#include <caf/typed_event_based_actor.hpp>

#include "actors/lookup.hpp"
#include "actors/pmp.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"
#include "io/text/numbers.hpp"
#include "io/units.hpp"
#include "io/world/world.hpp"

namespace darwin {

namespace {

using io::deg;

/// What every generation shares: loaded once when the node starts.
struct pmp_bundle {
  io::robot_config robot;
  neural::mlp net;
  std::map<std::string, double> speeds; ///< object kind -> context speed
};

struct pmp_state {
  service_info info;
  std::shared_ptr<const pmp_bundle> bundle;
  std::unique_ptr<neural::mlp_body_model> model;
  Eigen::VectorXd q; ///< current posture of the simulated body
};

using pmp_impl = traced_actor<pmp_state, pmp_actor::base>;

Eigen::Vector3d point_of(const vec3& v) {
  return {v.x, v.y, v.z};
}

pmp_reply make_reply(const pmp_bundle& b, const neural::pmp_result& r,
                     double dt) {
  pmp_reply out;
  out.success = r.success;
  out.predicted_m = {r.predicted.x(), r.predicted.y(), r.predicted.z()};
  out.joints_rad.assign(r.q.data(), r.q.data() + r.q.size());
  out.trajectory.chain = b.robot.name;
  for (auto& j : b.robot.chain.joints())
    out.trajectory.joints.push_back(j.name);
  for (std::size_t k = 0; k < r.trajectory.size(); ++k)
    out.trajectory.points.push_back(
      {static_cast<double>(k + 1) * dt,
       std::vector<double>(r.trajectory[k].data(),
                           r.trajectory[k].data() + r.trajectory[k].size())});
  return out;
}

caf::error tool_down_error(const pmp_bundle& b, const neural::pmp_result& r,
                           const Eigen::Vector3d& x) {
  const auto& j =
    b.robot.chain.joints()[static_cast<std::size_t>(r.broken_coupling)];
  return make_error(
    errc::unreachable_target,
    "the tool cannot point down at " + io::format_mm(x) + ": " + j.name
      + " would leave the range where the body schema is "
        "trusted (off by "
      + std::to_string(r.coupling_error * 180 / M_PI) + " deg)");
}

// Solves one request from st.q (the last measured posture): a reach, a
// curved reach, or a push (over the start, down, the stroke, up: four
// tool-down reaches joined into one trajectory).
caf::expected<pmp_reply> solve(pmp_state& st, const pmp_request& req) {
  const auto& b = *st.bundle;
  if (req.body_chain != 0)
    return make_error(errc::not_supported,
                      "robot " + b.robot.name + " has one chain: BCHA 0");
  if (req.goal == pmp_goal::initialise) {
    neural::pmp_result r;
    r.success = true;
    r.q = b.robot.rest;
    r.predicted = b.net.forward(r.q);
    r.trajectory = {st.q, b.robot.rest};
    return make_reply(b, r, b.robot.pmp.duration_s);
  }
  auto check = [&](const vec3& v, const char* what) -> caf::error {
    if (!b.robot.in_trusted_workspace(point_of(v)))
      return make_error(errc::unreachable_target,
                        std::string(what) + " " + io::format_mm(point_of(v))
                          + " is outside the learnt workspace of "
                          + b.robot.name
                          + "; the body schema is not trusted there");
    return {};
  };
  if (auto e = check(req.target_m, "target"))
    return e;
  if (req.tool_down && b.robot.pmp.tool_down.empty())
    return make_error(errc::not_supported,
                      "robot " + b.robot.name
                        + " has no tool_down couplings in its robot.json");
  neural::pmp_goal_spec g;
  g.tool_down = req.tool_down;
  const auto& p = b.robot.pmp;
  if (req.use_wrist) {
    // The wrist angle is the wrist joint's rest value: outside the range
    // where the schema is sampled it would be clamped without a word.
    if (p.wrist_joint < 0)
      return make_error(errc::not_supported,
                        "robot " + b.robot.name
                          + " has no wrist joint for WRIO in its robot.json");
    const auto w = static_cast<Eigen::Index>(p.wrist_joint);
    const double lo = b.robot.sample_lower[w] / deg,
                 hi = b.robot.sample_upper[w] / deg;
    if (!(req.wrist_rad / deg >= lo && req.wrist_rad / deg <= hi)) {
      char buf[160];
      std::snprintf(
        buf, sizeof buf,
        "wrist angle %.4g deg is outside %s's range [%.1f, %.1f] "
        "deg",
        req.wrist_rad / deg,
        b.robot.chain.joints()[static_cast<std::size_t>(w)].name.c_str(), lo,
        hi);
      return make_error(errc::invalid_argument, buf);
    }
    g.has_wrist = true;
    g.wrist = req.wrist_rad;
  }
  const double dt = p.duration_s / p.steps;
  auto run = [&](const Eigen::VectorXd& q0, const neural::pmp_goal_spec& goal) {
    return neural::run_pmp(*st.model, p, q0, b.robot.rest, b.robot.sample_lower,
                           b.robot.sample_upper, goal);
  };
  if (req.goal == pmp_goal::push) {
    if (!req.has_via)
      return make_error(errc::invalid_argument,
                        "a push needs its start point (OBST): the stroke "
                        "runs from OBST to MICG");
    if (auto e = check(req.via_m, "push start"))
      return e;
    const auto stroke =
      neural::push_stroke(point_of(req.via_m), point_of(req.target_m));
    for (const auto& x : stroke)
      if (!b.robot.in_trusted_workspace(x))
        return make_error(errc::unreachable_target,
                          "the push passes outside the learnt workspace");
    int stopped = -1;
    auto all = neural::run_pmp_through(
      *st.model, p, st.q, b.robot.rest, b.robot.sample_lower,
      b.robot.sample_upper, g, stroke, &stopped);
    if (all.broken_coupling >= 0)
      return tool_down_error(b, all, stroke[static_cast<std::size_t>(stopped)]);
    return make_reply(b, all, dt);
  }
  g.target = point_of(req.target_m);
  if (req.goal == pmp_goal::reach_curve || req.trajectory_type == 1) {
    if (!req.has_via)
      return make_error(errc::invalid_argument,
                        "a curved reach needs a via point (OBST)");
    if (auto e = check(req.via_m, "via point"))
      return e;
    g.has_via = true;
    g.via = point_of(req.via_m);
  }
  auto r = run(st.q, g);
  if (r.broken_coupling >= 0)
    return tool_down_error(b, r, g.target);
  return make_reply(b, r, dt);
}

// The context speed of an object id (manual 6.4.1: the object id sets the
// speed): "fuse#1" -> the "fuse" model's speed.
double speed_of(const pmp_bundle& b, const std::string& object_id) {
  auto kind = object_id.substr(0, object_id.find('#'));
  auto i = b.speeds.find(kind);
  return i == b.speeds.end() ? 1.0 : i->second;
}

pmp_actor::behavior_type pmp_behavior(pmp_impl* self, node_context_ptr ctx) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](const pmp_request& req) -> caf::result<pmp_reply> {
      if (!req.execute) {
        // A simulated reach predicts; it does not move the body.
        auto r = solve(self->state, req);
        if (!r)
          return std::move(r.error());
        return std::move(*r);
      }
      // Executed: solve from where the robot is, run it through robot_io
      // (posture control), reply with where it ended.
      auto rp = self->make_response_promise<pmp_reply>();
      ask_service<svc::robot_io>(
        self, rp, errc::unavailable,
        "executing (MSIM 1) needs the robot_io service",
        [self, ctx, rp, req](joint_state& now) mutable {
          auto& st = self->state;
          if (now.q.size() != static_cast<std::size_t>(st.q.size())) {
            rp.deliver(make_error(
              errc::invalid_argument,
              "robot_io drives a robot of " + std::to_string(now.q.size())
                + " joints, the PMP's has " + std::to_string(st.q.size())));
            return;
          }
          st.q = Eigen::Map<const Eigen::VectorXd>(
            now.q.data(), static_cast<Eigen::Index>(now.q.size()));
          auto r = solve(st, req);
          if (!r) {
            rp.deliver(std::move(r.error()));
            return;
          }
          if (!r->success) {
            rp.deliver(std::move(*r)); // not converged: not executed
            return;
          }
          auto traj = r->trajectory;
          traj.points.insert(traj.points.begin(), joint_point{0, now.q});
          traj.speed = speed_of(*st.bundle, req.object_id);
          auto reply = std::move(*r);
          ask_service<svc::robot_io>(
            self, rp, errc::unavailable, "robot_io went away",
            [self, rp, reply](joint_state& end) mutable {
              self->state.q = Eigen::Map<const Eigen::VectorXd>(
                end.q.data(), static_cast<Eigen::Index>(end.q.size()));
              reply.executed = true;
              reply.motion_s = end.duration_s;
              rp.deliver(std::move(reply));
            },
            std::move(traj));
        },
        state_atom::value);
      return rp;
    },
  };
}

service_launcher pmp_launcher(const node_context_ptr& ctx) {
  // Load once, before any actor runs: a bad robot or model is a clear
  // start-up error (std::runtime_error), not a crash loop.
  auto bundle = std::make_shared<pmp_bundle>();
  const auto& o = ctx->options<pmp_options>();
  bundle->robot = io::load_robot(o.robot);
  auto model_path = o.model.empty() ? bundle->robot.weights_path : o.model;
  bundle->net = io::load_model_for(bundle->robot, model_path);
  for (const auto& [kind, m] :
       io::load_object_models(io::config_directory() + "/scenes/objects.json"))
    bundle->speeds[kind] = m.speed;
  std::shared_ptr<const pmp_bundle> shared = bundle;
  auto behavior = [shared, ctx](pmp_impl* self) {
    auto& st = self->state;
    st.bundle = shared;
    st.model = std::make_unique<neural::mlp_body_model>(shared->net);
    st.q = shared->robot.rest;
    return pmp_behavior(self, ctx);
  };
  return make_service<pmp_actor, pmp_state>(svc::pmp::name, behavior)(ctx);
}

} // namespace

service_descriptor pmp_descriptor() {
  return describe_service<svc::pmp, pmp_options>(
    "the neural passive motion paradigm: reaches, pushes and via points "
    "simulated or executed through the robot's learnt body schema (and "
    "its text RPC)",
    pmp_launcher);
}

} // namespace darwin
