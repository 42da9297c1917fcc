/// @file
/// robot_io (the manual's RobotControl + PostureControl): joint paths in,
/// timed within the robot's limits and the context speed by posture
/// control, sent to the robot backend: the world service (in-process
/// simulated cell) or a TCP controller speaking the darwin-controller line
/// protocol (`darwin controller-sim`, or a bridge to a real controller);
/// joint state and gripper through the same backend. Every failure is a
/// clear error naming it; none hangs (every request has the node's
/// timeout).

#include "actors/robot_io.hpp"

#include <tuple>

#include <caf/typed_event_based_actor.hpp>

#include "actors/cell_messages.hpp"
#include "actors/lookup.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "actors/world.hpp"
#include "io/files/token.hpp"
#include "io/net/endpoint.hpp"
#include "io/robot/posture.hpp"
#include "io/robot/robot_backend.hpp"
#include "io/world/world.hpp"

namespace darwin {

namespace {

struct robot_bundle {
  std::string robot;
  io::posture_limits limits;
  std::string host; ///< the controller's; "" for the world service
  uint16_t port = 0;
  std::string token; ///< the controller's, for motion control
};

struct robot_io_state;
using robot_io_impl = traced_actor<robot_io_state, robot_io_actor::base>;
template <class T>
using promise = caf::typed_response_promise<T>;

/// Where robot_io's commands go, chosen once when the actor starts: the
/// world service's cell (through the node, so it may live elsewhere) or an
/// io::robot_backend (a TCP controller). Each call delivers to `rp`.
struct robot_link {
  virtual ~robot_link() = default;
  virtual void run(robot_io_impl* self, promise<joint_state> rp,
                   const io::timed_trajectory& tr) = 0;
  virtual void state(robot_io_impl* self, promise<joint_state> rp) = 0;
  virtual void stop(robot_io_impl* self, promise<joint_state> rp) = 0;
  virtual void gripper(robot_io_impl* self, promise<gripper_state> rp,
                       const gripper_command& c) = 0;
};

struct robot_io_state {
  service_info info;
  std::shared_ptr<const robot_bundle> bundle;
  std::unique_ptr<robot_link> link;
  /// Stopped by the user: motion is refused until resume (the observer
  /// resumes once the interrupted goal's last request is back), so that a
  /// grasp or an alignment between two motions does not move on.
  bool stopped = false;
};

caf::error stopped_error() {
  return make_error(errc::interrupted,
                    "the arm was stopped by the user: robot_io takes no "
                    "motion until what was running has ended");
}

/// A backend in this process: blocking calls within its deadline.
class backend_link : public robot_link {
public:
  backend_link(std::unique_ptr<io::robot_backend> b, std::string robot)
    : backend_(std::move(b))
    , robot_(std::move(robot)) {}

  void run(robot_io_impl*, promise<joint_state> rp,
           const io::timed_trajectory& tr) override {
    deliver(rp, [&] {
      double track = 0;
      auto s = state_of(robot_, backend_->run(tr, &track));
      s.max_tracking_error_rad = track;
      s.duration_s = tr.duration_s;
      return s;
    });
  }
  void state(robot_io_impl*, promise<joint_state> rp) override {
    deliver(rp, [&] { return state_of(robot_, backend_->state()); });
  }
  void stop(robot_io_impl*, promise<joint_state> rp) override {
    deliver(rp, [&] { return state_of(robot_, backend_->stop()); });
  }
  void gripper(robot_io_impl*, promise<gripper_state> rp,
               const gripper_command& c) override {
    deliver(rp, [&] {
      if (c.action == gripper_action::stop)
        return gripper_of(backend_->grip_state());
      auto g = backend_->grip(c.action == gripper_action::close);
      auto s = gripper_of(g.reading);
      if (c.action == gripper_action::open)
        s.released = release_of(g.released);
      return s;
    });
  }

private:
  template <class T, class F>
  static void deliver(promise<T>& rp, F f) {
    try {
      rp.deliver(f());
    } catch (const io::robot_error& e) {
      rp.deliver(make_error(e.code(), e.what()));
    }
  }
  std::unique_ptr<io::robot_backend> backend_;
  std::string robot_;
};

// Delivers the world service's answer as it is.
template <class T>
auto forward(promise<T> rp) {
  return [rp](T& r) mutable { rp.deliver(std::move(r)); };
}

/// The world service's cell, asked through the node's directory.
class world_link : public robot_link {
public:
  explicit world_link(node_context_ptr ctx)
    : ctx_(std::move(ctx)) {}

  void run(robot_io_impl* self, promise<joint_state> rp,
           const io::timed_trajectory& tr) override {
    const auto& b = *self->state.bundle;
    joint_trajectory timed;
    timed.chain = b.robot;
    timed.joints = b.limits.names;
    for (std::size_t k = 0; k < tr.q.size(); ++k)
      timed.points.push_back(
        {tr.t[k],
         std::vector<double>(tr.q[k].data(), tr.q[k].data() + tr.q[k].size())});
    const double duration = tr.duration_s;
    ask(
      self, rp,
      [rp, duration](joint_state& s) mutable {
        s.duration_s = duration;
        rp.deliver(std::move(s));
      },
      std::move(timed));
  }
  void state(robot_io_impl* self, promise<joint_state> rp) override {
    ask(self, rp, forward(rp), state_atom::value);
  }
  // The cell halts a running trajectory within one control period.
  void stop(robot_io_impl* self, promise<joint_state> rp) override {
    ask(self, rp, forward(rp), stop_atom::value);
  }
  void gripper(robot_io_impl* self, promise<gripper_state> rp,
               const gripper_command& c) override {
    ask(self, rp, forward(rp), c);
  }

private:
  template <class Promise, class OnReply, class... Ts>
  void ask(robot_io_impl* self, Promise rp, OnReply on_reply, Ts... msg) {
    ask_service<svc::world>(
      self, rp, errc::connection_lost,
      "robot_io has no robot: the world service is not reachable",
      std::move(on_reply), std::move(msg)...);
  }
  node_context_ptr ctx_;
};

robot_io_actor::behavior_type robot_io_behavior(robot_io_impl* self) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self](const joint_trajectory& in) -> caf::result<joint_state> {
      if (self->state.stopped)
        return stopped_error();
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
      auto rp = self->make_response_promise<joint_state>();
      self->state.link->run(self, rp, tr);
      return rp;
    },
    [self](state_atom) -> caf::result<joint_state> {
      auto rp = self->make_response_promise<joint_state>();
      self->state.link->state(self, rp);
      return rp;
    },
    [self](const gripper_command& c) -> caf::result<gripper_state> {
      if (self->state.stopped && c.action != gripper_action::stop)
        return stopped_error();
      auto rp = self->make_response_promise<gripper_state>();
      self->state.link->gripper(self, rp, c);
      return rp;
    },
    [self](stop_atom) -> caf::result<joint_state> {
      self->state.stopped = true;
      auto rp = self->make_response_promise<joint_state>();
      self->state.link->stop(self, rp);
      return rp;
    },
    [self](resume_atom) { self->state.stopped = false; },
  };
}

service_launcher robot_io_launcher(const node_context_ptr& ctx) {
  // The robot of the cell: its URDF limits feed posture control.
  auto bundle = std::make_shared<robot_bundle>();
  const auto& w = ctx->options<world_options>();
  const auto& o = ctx->options<robot_options>();
  auto cell = io::load_scene(w.scene, w.seed);
  bundle->robot = cell.robot().name;
  bundle->limits = io::limits_of(cell.robot().chain);
  if (o.controller != "world") {
    std::tie(bundle->host, bundle->port) = io::parse_endpoint(o.controller);
    const auto path =
      o.token_file.empty() ? io::default_token_path() : o.token_file;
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
    if (shared->host.empty())
      self->state.link = std::make_unique<world_link>(ctx);
    else
      self->state.link = std::make_unique<backend_link>(
        io::open_controller_robot(shared->host, shared->port,
                                  backend_deadline(ctx->request_timeout),
                                  shared->token, shared->robot),
        shared->robot);
    return robot_io_behavior(self);
  };
  return make_service<robot_io_actor, robot_io_state>(svc::robot_io::name,
                                                      behavior)(ctx);
}

} // namespace

service_descriptor robot_io_descriptor() {
  return describe_service<svc::robot_io, robot_options>(
    "robot I/O with posture control: trajectories to the cell's arm (the "
    "world service) or a controller over TCP",
    robot_io_launcher, in_cell::yes);
}

} // namespace darwin
