/// @file
/// robot_io (the manual's RobotControl + PostureControl): joint paths in,
/// timed within the robot's limits and the context speed by posture
/// control, sent to the robot backend: the world service (in-process
/// simulated cell) or a TCP controller speaking the darwin-controller line
/// protocol (`darwin controller-sim`, or a bridge to a real controller);
/// joint state and gripper through the same backend. Every failure is a
/// clear error naming it; none hangs (every request has the node's
/// timeout).

#include <cmath>
#include <cstdio>

#include <caf/typed_event_based_actor.hpp>

#include "actors/ask_service.hpp"
#include "actors/cell_messages.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/files/token.hpp"
#include "io/robot/controller.hpp"
#include "io/robot/posture.hpp"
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

} // namespace darwin
