#include "actors/cli/console_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "io/units.hpp"

namespace darwin::cli {

namespace {

/// printf into a string (the console's fixed-point figures).
template <class... Ts>
std::string format(const char* f, Ts... xs) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, f, xs...);
  return buf;
}

} // namespace

std::string report_text(const node_report& r) {
  std::ostringstream out;
  out << "node " << r.node << ":\n";
  for (auto& c : r.children) {
    out << "  " << c.name << ": "
        << (c.escalated       ? "ESCALATED"
            : c.alive         ? "up"
            : c.restarts == 0 ? "starting"
                              : "restarting")
        << ", " << c.restarts << " restart(s)";
    if (!c.last_failure.empty())
      out << ", last failure: " << c.last_failure;
    out << "\n";
  }
  return out.str();
}

std::string peers_text(const std::vector<peer_status>& peers) {
  if (peers.empty())
    return "no peers: this node runs alone\n";
  std::ostringstream out;
  for (const auto& p : peers) {
    out << "  " << p.node << " (" << p.host << ":" << p.port << ", "
        << (p.dials ? "dialed from here" : "dials here") << "): " << p.state;
    if (p.losses > 0)
      out << ", lost " << p.losses << " time(s)";
    out << " -";
    for (const auto& s : p.services)
      out << " " << s;
    if (!p.reason.empty() && p.state != "up")
      out << "\n    " << p.reason;
    out << "\n";
  }
  return out.str();
}

std::string code_text(const word_code& c) {
  std::ostringstream out;
  out << c.word << " -> " << c.size << "-d code, active units";
  for (auto u : c.active)
    out << " " << u;
  out << "\n";
  return out.str();
}

std::string action_name(int a) {
  static const char* names[] = {"rea", "grsp", "fin", "push", "pnp", "help",
                                "int", "stac", "8",   "asm",  "obs", "ali"};
  return a >= 0 && a < 12 ? names[a] : std::to_string(a);
}

std::string
plan_text(const plan& p,
          const std::map<std::vector<uint16_t>, std::string>& names) {
  std::ostringstream out;
  if (!p.found) {
    out << "no relevant memory (" << p.why << "; " << p.cues << " cues)\n";
    return out.str();
  }
  out << "plan, reward " << p.reward << " (" << p.why << "; " << p.cues
      << " cues, " << p.recalls << " recalled):";
  for (auto& st : p.steps) {
    out << (st.exploration ? " [" : " ") << action_name(st.action);
    for (auto& o : st.objects) {
      auto n = names.find(o);
      out << " " << (n == names.end() ? "?" : n->second);
    }
    out << (st.exploration ? "]" : "") << ",";
  }
  out << "\n";
  return out.str();
}

std::string scene_text(const scene& s) {
  std::string out;
  for (const auto& o : s.objects) {
    const auto& p = o.X_world_object;
    const double yaw = 2 * std::atan2(p.qz, p.qw) / io::deg;
    out += format("  %-8s at (%.1f %.1f %.1f) mm, yaw %.1f deg, "
                  "confidence %.2f\n",
                  o.object_id.c_str(), p.p.x / io::mm, p.p.y / io::mm,
                  p.p.z / io::mm, yaw, o.confidence);
  }
  for (const auto& e : s.events)
    out += "  event: " + e + "\n";
  return out;
}

std::string gripper_text(const gripper_state& g) {
  std::string out =
    format("  gripper %.1f mm, %.2f A, %s\n", g.width_m / io::mm, g.current_a,
           g.holding ? "holding" : "empty");
  const auto& r = g.released;
  if (!r.outcome.empty())
    out += format("  released %s: %s %s hole %d (simulator: %.2f mm "
                  "sideways, %.1f mm high, %.1f deg)\n",
                  r.object.c_str(), r.outcome.c_str(), r.holder.c_str(), r.hole,
                  r.sim_sideways_error_m / io::mm, r.sim_height_m / io::mm,
                  r.sim_angle_rad / io::deg);
  return out;
}

std::string align_text(const align_report& r) {
  std::string out =
    format("  %s (hole %d; before correcting: %.2f mm "
           "sideways; robot time %.1f s)\n",
           r.why.c_str(), r.hole, r.first_sideways_m / io::mm, r.motion_s);
  if (!r.released.outcome.empty())
    out += format("  simulator: %.2f mm sideways at release\n",
                  r.released.sim_sideways_error_m / io::mm);
  return out;
}

std::string joints_text(const joint_state& s) {
  std::string out = "  " + s.chain + " joints (deg):";
  for (double q : s.q)
    out += format(" %.1f", q / io::deg);
  return out + "\n";
}

std::string memory_text(const memory_stats& s) {
  std::ostringstream out;
  out << "memory " << s.dir << ": version " << s.version << ", " << s.episodes
      << " episodes, T " << 100 * s.connectivity_density << " % ones, "
      << s.recalls << " recalls (" << s.recall_kernels << " kernels)\n";
  return out.str();
}

std::string progress_text(const goal_progress& p) {
  const std::string indent(2 * static_cast<std::size_t>(std::max(0, p.depth)),
                           ' ');
  std::string body;
  for (auto u : p.body)
    body += (body.empty() ? " [body " : " ") + std::to_string(u);
  if (!body.empty())
    body += "]";
  if (p.kind == progress_kind::accepted)
    return "observer: goal " + std::to_string(p.goal) + ": " + p.text + "\n";
  if (p.kind == progress_kind::plan_received)
    return "memory:   " + indent + "plan " + p.text + "\n";
  if (p.kind == progress_kind::replanned)
    return "memory:   " + indent + "new plan " + p.text + "\n";
  if (p.kind == progress_kind::explored)
    return "observer: " + indent + p.text + "\n";
  if (p.kind == progress_kind::step_started)
    return "observer: " + indent + p.text + "\n";
  if (p.kind == progress_kind::step_done)
    return "          " + indent + p.text + body + "\n";
  if (p.kind == progress_kind::resumed)
    return "observer: " + indent + "a service was lost (" + p.text
           + "); looking again, the step runs again\n";
  if (p.kind == progress_kind::prompt) {
    // How to answer, at the console: the help prompt's 1 or 0, the
    // reward's number or -.
    return "observer asks: " + p.text
           + (p.prompt == prompt_kind::reward ? " (answer N or answer -)\n"
                                              : " (answer 1 or answer 0)\n");
  }
  if (p.kind == progress_kind::learnt)
    return std::string(p.ok ? "memory:   " : "memory:   not learnt: ") + p.text
           + "\n";
  if (p.kind == progress_kind::done)
    return "observer: " + p.text + "\n";
  if (p.kind == progress_kind::failed)
    return "observer: goal failed: " + p.text + "\n";
  return "observer: " + std::string{to_string(p.kind)} + ": " + p.text + "\n";
}

pmp_request pmp_request_of(const io::pmp_command& c) {
  pmp_request req;
  req.goal = c.goal_code == 19   ? pmp_goal::initialise
             : c.goal_code == 21 ? pmp_goal::reach_curve
                                 : pmp_goal::reach;
  req.execute = c.execute;
  req.body_chain = static_cast<uint8_t>(c.body_chain);
  req.use_wrist = c.has_wrist;
  req.wrist_rad = c.wrist_deg * io::deg;
  req.trajectory_type = c.trajectory_type;
  req.target_m = {c.target_mm[0] * io::mm, c.target_mm[1] * io::mm,
                  c.target_mm[2] * io::mm};
  req.has_via = c.has_via;
  req.via_m = {c.via_mm[0] * io::mm, c.via_mm[1] * io::mm,
               c.via_mm[2] * io::mm};
  return req;
}

io::pmp_answer pmp_answer_of(const pmp_reply& r) {
  io::pmp_answer out;
  out.success = r.success;
  out.position_mm[0] = r.predicted_m.x / io::mm;
  out.position_mm[1] = r.predicted_m.y / io::mm;
  out.position_mm[2] = r.predicted_m.z / io::mm;
  for (double q : r.joints_rad)
    out.joints_deg.push_back(q / io::deg);
  return out;
}

} // namespace darwin::cli
