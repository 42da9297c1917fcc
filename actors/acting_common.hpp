#pragma once
/// @file
/// What the grasp and align services share (actors/grasp.cpp,
/// actors/align.cpp): what they know of the cell, and the asks they make
/// of the PMP and robot_io. Internal to the actors layer.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "actors/cell_messages.hpp"
#include "actors/lookup.hpp"
#include "actors/node_context.hpp"
#include "actors/supervisor.hpp"
#include "actors/world.hpp"
#include "io/robot/grasp_plan.hpp"
#include "io/text/numbers.hpp"
#include "io/world/world.hpp"
#include "messages/interfaces.hpp"

namespace darwin::acting {

// -- one answer for a request and its retries
// ----------------------------------

/// The callers of one grasp or align in progress. A retry of the same
/// request while it runs (the observer's, after a request timeout: "no
/// answer yet" is not "lost") joins it: the arm moves once, every caller
/// gets its one answer. Used as the acting helpers' Promise; all on the
/// service's own actor.
template <class T>
class joined_promise {
public:
  /// `on_end(answer or nullptr for an error)` runs once, before the callers
  /// are answered.
  explicit joined_promise(caf::typed_response_promise<T> first,
                          std::function<void(const T*)> on_end = {})
    : c_(std::make_shared<callers>()) {
    c_->rps.push_back(std::move(first));
    c_->on_end = std::move(on_end);
  }
  joined_promise()
    : c_(std::make_shared<callers>()) {}

  /// Another caller of the same request, answered with the first.
  void join(caf::typed_response_promise<T> rp) {
    c_->rps.push_back(std::move(rp));
  }
  std::size_t callers_count() const { return c_->rps.size(); }
  bool pending() const { return !c_->done; }

  void deliver(T x) {
    if (end(&x))
      for (auto& r : take())
        r.deliver(x);
  }
  void deliver(caf::error e) {
    if (end(nullptr))
      for (auto& r : take())
        r.deliver(e);
  }

private:
  struct callers {
    std::vector<caf::typed_response_promise<T>> rps;
    std::function<void(const T*)> on_end;
    bool done = false;
  };
  bool end(const T* x) {
    if (c_->done)
      return false;
    c_->done = true;
    if (c_->on_end)
      c_->on_end(x);
    return true;
  }
  std::vector<caf::typed_response_promise<T>> take() {
    auto rps = std::move(c_->rps);
    c_->rps.clear();
    return rps;
  }
  std::shared_ptr<callers> c_;
};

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
  /// The robot's task workspace (base frame): grasps are made only of
  /// objects whose grasp point lies over it (the body schema is trusted a
  /// margin beyond it, which pushes may use).
  std::string robot;
  Eigen::Vector3d workspace_min = Eigen::Vector3d::Zero(),
                  workspace_max = Eigen::Vector3d::Zero();
  /// The robot (its chain turns the fingers to a yaw by the wrist).
  std::shared_ptr<const io::robot_config> robot_config;
  io::hand_model hand; ///< its pads are what vision sees of the grip
};

inline std::shared_ptr<const cell_bundle>
load_cell(const node_context_ptr& ctx) {
  auto b = std::make_shared<cell_bundle>();
  const auto& w = ctx->options<world_options>();
  auto cell = io::load_scene(w.scene, w.seed);
  b->models = cell.models();
  b->finger_length_m = cell.finger_length();
  b->tool_down = !cell.robot().pmp.tool_down.empty();
  b->robot = cell.robot().name;
  b->workspace_min = cell.robot().workspace_min;
  b->workspace_max = cell.robot().workspace_max;
  b->robot_config = std::make_shared<io::robot_config>(cell.robot());
  b->hand = cell.hand();
  if (!b->tool_down && b->finger_length_m > 0)
    throw std::runtime_error(
      "scene '" + w.scene + "': the hand's tool point is "
      + std::to_string(b->finger_length_m) + " m off the flange, but robot "
      + cell.robot().name
      + " has no tool_down couplings to point it (set finger_length_m 0)");
  return b;
}

// A service over the cell (grasp, align): the cell is read once when the
// node starts, every generation shares it (State has `bundle`), and
// `behavior(self, ctx)` gives the actor's handlers.
template <class Iface, class State, class Behavior>
service_factory cell_service(std::string name, Behavior behavior) {
  return [name, behavior](const node_context_ptr& ctx) -> service_launcher {
    auto shared = load_cell(ctx);
    using impl = traced_actor<State, typename Iface::base>;
    auto init = [shared, ctx, behavior](impl* self) {
      self->state.bundle = shared;
      return behavior(self, ctx);
    };
    return make_service<Iface, State>(name, init)(ctx);
  };
}

inline vec3 vec_of(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

inline Eigen::Vector3d point_of(const vec3& v) {
  return Eigen::Vector3d{v.x, v.y, v.z};
}

// An executed reach that puts the tool point at `tcp` (tool down when the
// robot has the couplings).
inline pmp_request reach_tcp(const cell_bundle& b, const Eigen::Vector3d& tcp,
                             const std::string& object,
                             std::optional<double> wrist = std::nullopt) {
  pmp_request r;
  if (wrist) {
    r.use_wrist = true;
    r.wrist_rad = *wrist;
  }
  r.goal = pmp_goal::reach;
  r.execute = true;
  r.tool_down = b.tool_down;
  r.object_id = object;
  // Tool down: the flange sits the finger length above the fingertips.
  r.target_m = vec_of(tcp + Eigen::Vector3d{0, 0, b.finger_length_m});
  return r;
}

// The tool point the forward model predicts for a tool-down reply.
inline Eigen::Vector3d tcp_of(const cell_bundle& b, const pmp_reply& r) {
  return point_of(r.predicted_m) - Eigen::Vector3d{0, 0, b.finger_length_m};
}

// The wrist's value that turns the fingers at `joints` (a reply's) to close
// along `yaw`; nullopt without a yaw, joints, tool-down couplings or a turn
// inside the wrist's limits (the fingers then stay as the reach leaves
// them).
inline std::optional<double> wrist_turning(const cell_bundle& b,
                                           const std::vector<double>& joints,
                                           std::optional<double> yaw) {
  if (!yaw || !b.tool_down || !b.robot_config
      || joints.size() != b.robot_config->chain.dof())
    return std::nullopt;
  return io::wrist_for_closing(
    *b.robot_config,
    Eigen::Map<const Eigen::VectorXd>(joints.data(),
                                      static_cast<Eigen::Index>(joints.size())),
    *yaw);
}

// Executes a tool-down reach through the PMP (the wrist at `wrist` when
// given); a reach that does not converge is an error naming what it was
// for.
template <class Self, class Promise, class Next>
void move_tcp(Self* self, const node_context_ptr&, Promise rp,
              const cell_bundle& b, const Eigen::Vector3d& tcp,
              const std::string& object, const std::string& what, Next next,
              std::optional<double> wrist = std::nullopt) {
  ask_service<svc::pmp>(
    self, rp, errc::unavailable, "acting needs the pmp service",
    [rp, what, tcp, next](pmp_reply& r) mutable {
      if (!r.success || !r.executed) {
        rp.deliver(make_error(errc::not_converged,
                              "the PMP did not converge " + what + " at "
                                + io::format_mm(tcp) + ": not executed"));
        return;
      }
      next(r);
    },
    reach_tcp(b, tcp, object, wrist));
}

template <class Self, class Promise, class Next>
void gripper(Self* self, const node_context_ptr&, Promise rp, gripper_action a,
             Next next) {
  gripper_command c;
  c.action = a;
  c.width_m = io::world::max_opening_m;
  ask_service<svc::robot_io>(self, rp, errc::unavailable,
                             "acting needs the robot_io service", next, c);
}

inline const object_pose* find_object(const scene& s, const std::string& id) {
  for (const auto& o : s.objects)
    if (o.object_id == id)
      return &o;
  return nullptr;
}

inline std::string seen_list(const scene& s) {
  std::string out;
  for (const auto& o : s.objects)
    out += (out.empty() ? "" : ", ") + o.object_id;
  return out.empty() ? "nothing" : out;
}

} // namespace darwin::acting
