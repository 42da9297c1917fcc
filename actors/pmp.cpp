/// @file
/// The PMP service (manual 6.4.1): reach requests in, predicted positions
/// and joint angles out, through the learnt body schema. Simulation only
/// until robot_io exists; execution requests are refused and say so.

#include "neural/pmp/pmp.hpp"

#include <cmath>
#include <memory>

#include <caf/typed_event_based_actor.hpp>

#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"

namespace darwin {

namespace {

constexpr double deg = M_PI / 180.0;

/// What every generation shares: loaded once when the node starts.
struct pmp_bundle {
  io::robot_config robot;
  neural::mlp net;
};

struct pmp_state {
  service_info info;
  std::shared_ptr<const pmp_bundle> bundle;
  std::unique_ptr<neural::mlp_body_model> model;
  Eigen::VectorXd q; ///< current posture of the simulated body
};

using pmp_impl = traced_actor<pmp_state, pmp_actor::base>;

std::string mm(const vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.1f %.1f %.1f) mm", v.x, v.y, v.z);
  return buf;
}

pmp_reply make_reply(const pmp_bundle& b, const neural::pmp_result& r,
                     double dt) {
  pmp_reply out;
  out.success = r.success;
  out.predicted_mm = {r.predicted.x() * 1e3, r.predicted.y() * 1e3,
                      r.predicted.z() * 1e3};
  for (Eigen::Index i = 0; i < r.q.size(); ++i)
    out.joints_deg.push_back(r.q[i] / deg);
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

pmp_actor::behavior_type pmp_behavior(pmp_impl* self) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self](const pmp_request& req) -> caf::result<pmp_reply> {
      auto& st = self->state;
      const auto& b = *st.bundle;
      if (req.execute)
        return make_error(errc::not_supported,
                          "execution needs robot_io, which this build does "
                          "not have yet: simulate (MSIM 0)");
      if (req.body_chain != 0)
        return make_error(errc::not_supported,
                          "robot " + b.robot.name + " has one chain: BCHA 0");
      if (req.goal == pmp_goal::push)
        return make_error(errc::not_supported,
                          "push needs the simulated cell (world), which "
                          "this build does not have yet");
      if (req.goal == pmp_goal::initialise) {
        st.q = b.robot.rest;
        neural::pmp_result r;
        r.success = true;
        r.q = st.q;
        r.predicted = b.net.forward(st.q);
        return make_reply(b, r, 0);
      }
      neural::pmp_goal_spec g;
      g.target =
        Eigen::Vector3d{req.target_mm.x, req.target_mm.y, req.target_mm.z}
        * 1e-3;
      if (!b.robot.in_trusted_workspace(g.target))
        return make_error(errc::unreachable_target,
                          "target " + mm(req.target_mm)
                            + " is outside the learnt workspace "
                              "of "
                            + b.robot.name
                            + "; the body schema is not trusted there");
      if (req.goal == pmp_goal::reach_curve || req.trajectory_type == 1) {
        if (!req.has_via)
          return make_error(errc::invalid_argument,
                            "a curved reach needs a via point (OBST)");
        g.has_via = true;
        g.via =
          Eigen::Vector3d{req.via_mm.x, req.via_mm.y, req.via_mm.z} * 1e-3;
        if (!b.robot.in_trusted_workspace(g.via))
          return make_error(errc::unreachable_target,
                            "via point " + mm(req.via_mm)
                              + " is outside the learnt workspace");
      }
      if (req.use_wrist) {
        g.has_wrist = true;
        g.wrist = req.wrist_deg * deg;
      }
      const auto& p = b.robot.pmp;
      auto r = neural::run_pmp(*st.model, p, st.q, b.robot.rest,
                               b.robot.sample_lower, b.robot.sample_upper, g);
      // A simulated reach predicts; it does not move the body.
      return make_reply(b, r, p.duration_s / p.steps);
    },
  };
}

} // namespace

service_factory pmp_service() {
  return [](const node_context_ptr& ctx) -> service_launcher {
    // Load once, before any actor runs: a bad robot or model is a clear
    // start-up error (std::runtime_error), not a crash loop.
    auto bundle = std::make_shared<pmp_bundle>();
    bundle->robot = io::load_robot(ctx->pmp_robot);
    auto model_path =
      ctx->pmp_model.empty() ? bundle->robot.weights_path : ctx->pmp_model;
    std::string model_robot;
    bundle->net = io::load_model(model_path, &model_robot);
    if (model_robot != bundle->robot.name)
      throw std::runtime_error("model '" + model_path + "' is for robot '"
                               + model_robot + "', not '" + bundle->robot.name
                               + "'");
    if (bundle->net.inputs() != static_cast<int>(bundle->robot.chain.dof())
        || bundle->net.outputs() != 3)
      throw std::runtime_error("model '" + model_path + "' does not fit robot "
                               + bundle->robot.name);
    std::shared_ptr<const pmp_bundle> shared = bundle;
    auto behavior = [shared](pmp_impl* self) {
      auto& st = self->state;
      st.bundle = shared;
      st.model = std::make_unique<neural::mlp_body_model>(shared->net);
      st.q = shared->robot.rest;
      return pmp_behavior(self);
    };
    return make_service<pmp_actor, pmp_state>("pmp", behavior)(ctx);
  };
}

} // namespace darwin
