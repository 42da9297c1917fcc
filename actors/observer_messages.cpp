#include "actors/observer_messages.hpp"

#include <cmath>
#include <cstdio>

#include <caf/error.hpp>

#include "actors/acting_common.hpp"
#include "actors/cell_messages.hpp"
#include "messages/errc.hpp"

namespace darwin::observer_messages {

io::observer::goal_options goal_options_of(const observer_options& o,
                                           const acting::cell_bundle& b) {
  io::observer::goal_options g;
  g.max_resumes = static_cast<int>(o.max_resumes);
  g.explore = o.explore;
  g.explore_seed = o.explore_seed;
  g.learn = o.learn;
  g.store_failures = o.store_failures;
  g.reach_min_m = b.workspace_min.head<2>();
  g.reach_max_m = b.workspace_max.head<2>();
  return g;
}

namespace ob = io::observer;

namespace {

std::vector<uint16_t> units(const std::vector<int>& v) {
  return {v.begin(), v.end()};
}

} // namespace

bool is_loss(const caf::error& e) {
  if (e.category() != errc_category)
    return true; // CAF's own: request_timeout, request_receiver_down, ...
  switch (static_cast<errc>(e.code())) {
  case errc::unavailable:
  case errc::timeout:
  case errc::escalated:
  case errc::connection_lost:
  case errc::internal:
    return true;
  default:
    return false;
  }
}

errc code_of(const caf::error& e) {
  if (e.category() == errc_category)
    return static_cast<errc>(e.code());
  return e == caf::sec::request_timeout ? errc::timeout : errc::internal;
}

std::vector<ob::seen_object>
seen_of(const scene& s, const std::map<std::string, io::object_model>& models) {
  std::vector<ob::seen_object> seen;
  for (const auto& o : s.objects) {
    ob::seen_object x;
    x.id = o.object_id;
    x.kind = o.object_class;
    x.at_m = from_pose(o.X_world_object).translation();
    x.yaw_rad = 2 * std::atan2(o.X_world_object.qz, o.X_world_object.qw);
    if (auto m = models.find(o.object_class); m != models.end()) {
      x.size_m = m->second.size;
      x.grasp_m = m->second.grasp;
      const Eigen::Isometry3d pose = from_pose(o.X_world_object);
      for (const auto& h : m->second.holes)
        x.holes_m.push_back(pose * h);
    }
    seen.push_back(std::move(x));
  }
  return seen;
}

pmp_request push_of(const ob::command& c, const acting::cell_bundle& b) {
  pmp_request r;
  r.goal = pmp_goal::push;
  r.execute = true;
  r.object_id = c.object;
  // Tool down (the industrial arms): the fingertips come down behind the
  // object and run along the stroke; the flange is the finger length above.
  r.tool_down = b.tool_down;
  const Eigen::Vector3d up{0, 0, b.finger_length_m};
  r.target_m = acting::vec_of(c.to_m + up);
  r.has_via = true;
  r.via_m = acting::vec_of(c.from_m + up);
  return r;
}

ob::outcome pmp_outcome(const pmp_reply& r, const std::string& what) {
  if (r.success && r.executed)
    return ob::outcome::success();
  return ob::outcome::failure(errc::not_converged,
                              "the PMP did not converge " + what);
}

// The cell's own verdict (the physics' in a MuJoCo cell: where the part
// came to rest), beside the robot's; empty when nothing was let go.
std::string cell_verdict(const release_report& r) {
  if (r.outcome.empty())
    return "";
  const double h = r.sim_height_m;
  char where[120];
  std::snprintf(where, sizeof where, "its tip %.1f mm %s the entry, ",
                std::abs(h) * 1e3, h < 0 ? "below" : "above");
  char buf[300];
  if (r.outcome == "inserted")
    std::snprintf(buf, sizeof buf,
                  "; simulator: inserted %s hole %d, %s%.2f mm off the "
                  "hole's axis",
                  r.holder.c_str(), r.hole, where,
                  r.sim_sideways_error_m * 1e3);
  else
    std::snprintf(buf, sizeof buf,
                  "; simulator: %s, %s%.2f mm off the axis of the nearest "
                  "hole",
                  r.outcome.c_str(), where, r.sim_sideways_error_m * 1e3);
  return buf;
}

ob::outcome align_outcome(const align_report& r) {
  if (!r.inserted)
    return ob::outcome::failure(errc::not_converged,
                                r.why + cell_verdict(r.released));
  return ob::outcome::success(r.why + cell_verdict(r.released));
}

progress_kind kind_of(ob::report::kind k) {
  using rk = ob::report::kind;
  switch (k) {
  case rk::accepted:
    return progress_kind::accepted;
  case rk::plan_received:
    return progress_kind::plan_received;
  case rk::step_started:
    return progress_kind::step_started;
  case rk::step_done:
    return progress_kind::step_done;
  case rk::replanned:
    return progress_kind::replanned;
  case rk::explored:
    return progress_kind::explored;
  case rk::resumed:
    return progress_kind::resumed;
  case rk::prompt:
    return progress_kind::prompt;
  case rk::done:
    return progress_kind::done;
  case rk::failed:
    return progress_kind::failed;
  }
  throw std::logic_error("observer: a report kind without a progress kind");
}

goal_progress progress_of(uint32_t goal, ob::report r, double robot_s,
                          double wall_s) {
  goal_progress p;
  p.goal = goal;
  p.kind = kind_of(r.what);
  // The core's only prompt is seek help.
  if (p.kind == progress_kind::prompt)
    p.prompt = prompt_kind::help;
  p.depth = r.depth;
  p.ok = r.ok;
  p.text = std::move(r.text);
  p.body = units(r.body);
  if (p.kind == progress_kind::done || p.kind == progress_kind::failed) {
    char buf[120];
    // Robot time counts the steps that answered with their motions (a
    // failed one answers with its error only): without any, the wall time
    // alone, not "0.0x real time".
    if (robot_s > 0 && wall_s > 0)
      std::snprintf(buf, sizeof buf,
                    " (robot time %.1f s, wall time %.1f s: %.1fx real time)",
                    robot_s, wall_s, robot_s / wall_s);
    else
      std::snprintf(buf, sizeof buf, " (wall time %.1f s)", wall_s);
    p.text += buf;
  }
  return p;
}

} // namespace darwin::observer_messages
