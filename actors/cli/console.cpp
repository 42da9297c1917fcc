#include "actors/cli/console.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <caf/actor_system.hpp>
#include <caf/scoped_actor.hpp>

#include "io/text/numbers.hpp"
#include "io/units.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace darwin::cli {

namespace {

using ping_actor = caf::typed_actor<ping_iface>;

/// printf to std::cout (all of the console's replies go through one
/// stream, so a caller can redirect them).
template <class... Ts>
void say(const char* format, Ts... xs) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, format, xs...);
  std::cout << buf;
}

constexpr const char* console_help = R"(console commands (darwin run):
console commands (darwin run):
  status              restarts and health of every service
  names               every name the directory knows
  ping NAME           who serves NAME (generation, start time)
  encode WORD...      the hubs' stimulus code of each word
  restart NAME        stop and respawn a service
  fault NAME          make a service fail as if it threw (only with
                      darwin.debug.faults=true: exercises supervision)
  reach X Y Z         simulate a PMP reach to (X Y Z) mm
  plan VERB NOUN [in NOUN...]
                      ask memory for a plan (hubs turn the words into hub
                      codes; the nouns after 'in' are the scene)
  memory              the memory's version, episodes and density
  scene               what the OPC sees now (from the camera's pixels) and
                      what appeared, moved or vanished since the last look
  grasp ID            reach the object where vision sees it, close, check
                      opening and current, lift (grasp service)
  insert ID TARGET    align the held object over TARGET's free hole from
                      vision, descend, release (align service; TARGET/K
                      picks hole K)
  release             open the gripper where it is
  arm                 the robot's joints, as robot_io reads them
  quit                shut the node down
)";

} // namespace

class console::impl {
public:
  impl(caf::actor_system& sys, node_handles node, node_context_ptr ctx)
    : self_(sys)
    , node_(std::move(node))
    , ctx_(std::move(ctx)) {
    if (ctx_->sink)
      ctx_->sink->name_actor(self_->id(), "console");
  }

  /// Handles one line; returns false on quit.
  bool handle(const std::string& line) {
    std::istringstream in{line};
    std::string cmd;
    if (!(in >> cmd) || cmd[0] == '#')
      return true;
    std::vector<std::string> args;
    for (std::string a; in >> a;)
      args.push_back(a);
    if (cmd == "quit" || cmd == "exit")
      return false;
    if (cmd == "help")
      std::cout << console_help;
    else if (cmd == "status")
      status();
    else if (cmd == "names")
      names();
    else if (cmd == "ping" && args.size() == 1)
      ping(args[0]);
    else if (cmd == "encode" && !args.empty())
      for (auto& w : args)
        encode(w);
    else if (cmd == "restart" && args.size() == 1)
      restart(args[0]);
    else if (cmd == "fault" && args.size() == 1)
      fault(args[0]);
    else if (cmd == "reach" && args.size() == 3)
      reach(args);
    else if (cmd == "plan" && args.size() >= 2)
      plan_for(args);
    else if (cmd == "memory" && args.empty())
      memory_stats_line();
    else if (cmd == "scene" && args.empty())
      show_scene();
    else if (cmd == "grasp" && args.size() == 1)
      grasp(args[0]);
    else if (cmd == "release" && args.empty())
      release();
    else if (cmd == "insert" && args.size() == 2)
      insert(args[0], args[1]);
    else if (cmd == "arm" && args.empty())
      arm();
    else
      std::cout << "error: unknown command or wrong arguments: "
                << io::quoted(line) << " (try 'help')\n";
    return true;
  }

  void status() {
    self_->request(node_.root, ctx_->request_timeout, report_atom::value)
      .receive(
        [](node_report& r) {
          std::cout << "node " << r.node << ":\n";
          for (auto& c : r.children) {
            std::cout << "  " << c.name << ": "
                      << (c.escalated       ? "ESCALATED"
                          : c.alive         ? "up"
                          : c.restarts == 0 ? "starting"
                                            : "restarting")
                      << ", " << c.restarts << " restart(s)";
            if (!c.last_failure.empty())
              std::cout << ", last failure: " << c.last_failure;
            std::cout << "\n";
          }
        },
        [](caf::error& e) {
          std::cout << "error: status: " << describe(e) << "\n";
        });
  }

  void names() {
    self_->request(node_.directory, ctx_->request_timeout, lookup_atom::value)
      .receive(
        [](std::vector<std::string>& xs) {
          for (auto& x : xs)
            std::cout << "  " << x << "\n";
        },
        [](caf::error& e) {
          std::cout << "error: names: " << describe(e) << "\n";
        });
  }

  caf::actor lookup(const std::string& name) {
    caf::actor result;
    self_
      ->request(node_.directory, ctx_->request_timeout, lookup_atom::value,
                name)
      .receive(
        [&](caf::actor& a) { result = std::move(a); },
        [&](caf::error& e) { std::cout << "error: " << describe(e) << "\n"; });
    return result;
  }

  void ping(const std::string& name) {
    auto a = lookup(name);
    if (!a)
      return;
    self_
      ->request(caf::actor_cast<ping_actor>(a), ctx_->request_timeout,
                ping_atom::value)
      .receive(
        [](service_info& i) {
          std::cout << i.name << "@" << i.node << " generation " << i.generation
                    << "\n";
        },
        [&](caf::error& e) {
          std::cout << "error: ping " << name << ": " << describe(e) << "\n";
        });
  }

  void encode(const std::string& word) {
    auto a = lookup("hubs");
    if (!a)
      return;
    self_
      ->request(caf::actor_cast<hubs_actor>(a), ctx_->request_timeout,
                encode_atom::value, word)
      .receive(
        [](word_code& c) {
          std::cout << c.word << " -> " << c.size << "-d code, active units";
          for (auto u : c.active)
            std::cout << " " << u;
          std::cout << "\n";
        },
        [](caf::error& e) { std::cout << "error: " << describe(e) << "\n"; });
  }

  void restart(const std::string& name) {
    self_->request(node_.root, ctx_->request_timeout, restart_atom::value, name)
      .receive([&](bool) { std::cout << "restarting " << name << "\n"; },
               [](caf::error& e) {
                 std::cout << "error: restart: " << describe(e) << "\n";
               });
  }

  void fault(const std::string& name) {
    self_->request(node_.root, ctx_->request_timeout, fault_atom::value, name)
      .receive(
        [&](bool) { std::cout << "fault injected into " << name << "\n"; },
        [](caf::error& e) {
          std::cout << "error: fault: " << describe(e) << "\n";
        });
  }

  void reach(const std::vector<std::string>& xyz) {
    io::pmp_command c;
    static const char* axis[] = {"reach X (mm)", "reach Y (mm)",
                                 "reach Z (mm)"};
    try {
      for (int i = 0; i < 3; ++i)
        c.target_mm[i] =
          io::parse_double(xyz[static_cast<std::size_t>(i)], axis[i]);
    } catch (const std::exception& e) {
      std::cout << "error: " << e.what() << "\n";
      return;
    }
    c.has_target = true;
    try {
      std::cout << io::format_answer(run_pmp(c)) << "\n";
    } catch (const std::exception& e) {
      std::cout << "error: " << e.what() << "\n";
    }
  }

  /// A word through the hubs; prints the error and returns nothing when
  /// the hubs do not know it.
  caf::optional<hub_code> hub(bool verb, const std::string& word) {
    auto a = lookup("hubs");
    if (!a)
      return caf::none;
    caf::optional<hub_code> out;
    auto h = caf::actor_cast<hubs_actor>(a);
    auto ok = [&](hub_code& c) { out = std::move(c); };
    auto bad = [](caf::error& e) {
      std::cout << "error: " << describe(e) << "\n";
    };
    if (verb)
      self_->request(h, ctx_->request_timeout, verb_atom::value, word)
        .receive(ok, bad);
    else
      self_->request(h, ctx_->request_timeout, noun_atom::value, word)
        .receive(ok, bad);
    return out;
  }

  static std::string action_name(int a) {
    static const char* names[] = {"rea", "grsp", "fin", "push", "pnp", "help",
                                  "int", "stac", "8",   "asm",  "obs", "ali"};
    return a >= 0 && a < 12 ? names[a] : std::to_string(a);
  }

  void plan_for(const std::vector<std::string>& args) {
    auto verb = hub(true, args[0]);
    auto noun = verb ? hub(false, args[1]) : caf::none;
    if (!verb || !noun)
      return;
    plan_request req;
    req.goal_action = static_cast<uint8_t>(verb->units.at(0));
    req.goal_object = noun->units;
    std::map<std::vector<uint16_t>, std::string> names{
      {noun->units, noun->word}};
    if (args.size() > 2 && args[2] != "in") {
      std::cout << "error: plan VERB NOUN [in NOUN...]\n";
      return;
    }
    for (std::size_t i = 3; i < args.size(); ++i) {
      auto o = hub(false, args[i]);
      if (!o)
        return;
      names[o->units] = o->word;
      req.scene.push_back(o->units);
    }
    auto a = lookup("memory");
    if (!a)
      return;
    self_->request(caf::actor_cast<memory_actor>(a), ctx_->request_timeout, req)
      .receive(
        [&](plan& p) {
          if (!p.found) {
            std::cout << "no relevant memory (" << p.why << "; " << p.cues
                      << " cues)\n";
            return;
          }
          std::cout << "plan, reward " << p.reward << " (" << p.why << "; "
                    << p.cues << " cues, " << p.recalls << " recalled):";
          for (auto& st : p.steps) {
            std::cout << (st.exploration ? " [" : " ")
                      << action_name(st.action);
            for (auto& o : st.objects) {
              auto n = names.find(o);
              std::cout << " " << (n == names.end() ? "?" : n->second);
            }
            std::cout << (st.exploration ? "]" : "") << ",";
          }
          std::cout << "\n";
        },
        [](caf::error& e) { std::cout << "error: " << describe(e) << "\n"; });
  }

  void show_scene() {
    auto a = lookup("opc");
    if (!a)
      return;
    self_
      ->request(caf::actor_cast<opc_actor>(a), ctx_->request_timeout,
                scene_atom::value)
      .receive(
        [](scene& s) {
          for (const auto& o : s.objects) {
            const auto& p = o.X_world_object;
            const double yaw = 2 * std::atan2(p.qz, p.qw) * 180 / M_PI;
            say("  %-8s at (%.1f %.1f %.1f) mm, yaw %.1f deg, "
                "confidence %.2f\n",
                o.object_id.c_str(), p.p.x * 1e3, p.p.y * 1e3, p.p.z * 1e3, yaw,
                o.confidence);
          }
          for (const auto& e : s.events)
            std::cout << "  event: " << e << "\n";
        },
        [](caf::error& e) { std::cout << "error: " << describe(e) << "\n"; });
  }

  static void print_gripper(const gripper_state& g) {
    say("  gripper %.1f mm, %.2f A, %s\n", g.width_m * 1e3, g.current_a,
        g.holding ? "holding" : "empty");
    const auto& r = g.released;
    if (!r.outcome.empty())
      say("  released %s: %s %s hole %d (simulator: %.2f mm "
          "sideways, %.1f mm high, %.1f deg)\n",
          r.object.c_str(), r.outcome.c_str(), r.holder.c_str(), r.hole,
          r.sim_sideways_error_m / io::mm, r.sim_height_m / io::mm,
          r.sim_angle_rad / io::deg);
  }

  void grasp(const std::string& id) {
    auto a = lookup("grasp");
    if (!a)
      return;
    self_
      ->request(caf::actor_cast<grasp_actor>(a), ctx_->request_timeout,
                grasp_atom::value, id)
      .receive(
        [](gripper_state& g) { print_gripper(g); },
        [](caf::error& e) { std::cout << "error: " << describe(e) << "\n"; });
  }

  void release() {
    auto a = lookup("grasp");
    if (!a)
      return;
    self_
      ->request(caf::actor_cast<grasp_actor>(a), ctx_->request_timeout,
                release_atom::value)
      .receive(
        [](gripper_state& g) { print_gripper(g); },
        [](caf::error& e) { std::cout << "error: " << describe(e) << "\n"; });
  }

  void insert(const std::string& object, const std::string& target) {
    auto a = lookup("align");
    if (!a)
      return;
    self_
      ->request(caf::actor_cast<align_actor>(a), ctx_->request_timeout,
                align_atom::value, object, target)
      .receive(
        [](align_report& r) {
          say("  %s (hole %d; before correcting: %.2f mm sideways; "
              "robot time %.1f s)\n",
              r.why.c_str(), r.hole, r.first_sideways_m / io::mm, r.motion_s);
          if (!r.released.outcome.empty())
            say("  simulator: %.2f mm sideways at release\n",
                r.released.sim_sideways_error_m * 1e3);
        },
        [](caf::error& e) { std::cout << "error: " << describe(e) << "\n"; });
  }

  void arm() {
    auto a = lookup("robot_io");
    if (!a)
      return;
    self_
      ->request(caf::actor_cast<robot_io_actor>(a), ctx_->request_timeout,
                state_atom::value)
      .receive(
        [](joint_state& s) {
          std::cout << "  " << s.chain << " joints (deg):";
          for (double q : s.q)
            say(" %.1f", q * 180 / M_PI);
          std::cout << "\n";
        },
        [](caf::error& e) { std::cout << "error: " << describe(e) << "\n"; });
  }

  void memory_stats_line() {
    auto a = lookup("memory");
    if (!a)
      return;
    self_
      ->request(caf::actor_cast<memory_actor>(a), ctx_->request_timeout,
                stats_atom::value)
      .receive(
        [](memory_stats& s) {
          std::cout << "memory " << s.dir << ": version " << s.version << ", "
                    << s.episodes << " episodes, T "
                    << 100 * s.connectivity_density << " % ones, " << s.recalls
                    << " recalls (" << s.recall_kernels << " kernels)\n";
        },
        [](caf::error& e) { std::cout << "error: " << describe(e) << "\n"; });
  }

  /// One PMP request through the directory; throws with a clear message.
  io::pmp_answer run_pmp(const io::pmp_command& c) {
    auto a = lookup("pmp");
    if (!a)
      throw std::runtime_error("no pmp service on this node");
    pmp_request req;
    req.goal = c.goal_code == 19   ? pmp_goal::initialise
               : c.goal_code == 21 ? pmp_goal::reach_curve
                                   : pmp_goal::reach;
    req.execute = c.execute;
    req.body_chain = static_cast<uint8_t>(c.body_chain);
    req.use_wrist = c.has_wrist;
    // The text RPC's millimetres and degrees become SI here.
    req.wrist_rad = c.wrist_deg * io::deg;
    req.trajectory_type = c.trajectory_type;
    req.target_m = {c.target_mm[0] * io::mm, c.target_mm[1] * io::mm,
                    c.target_mm[2] * io::mm};
    req.has_via = c.has_via;
    req.via_m = {c.via_mm[0] * io::mm, c.via_mm[1] * io::mm,
                 c.via_mm[2] * io::mm};
    io::pmp_answer out;
    std::string failure;
    self_->request(caf::actor_cast<pmp_actor>(a), ctx_->request_timeout, req)
      .receive(
        [&](pmp_reply& r) {
          out.success = r.success;
          out.position_mm[0] = r.predicted_m.x / io::mm;
          out.position_mm[1] = r.predicted_m.y / io::mm;
          out.position_mm[2] = r.predicted_m.z / io::mm;
          for (double q : r.joints_rad)
            out.joints_deg.push_back(q / io::deg);
        },
        [&](caf::error& e) { failure = describe(e); });
    if (!failure.empty())
      throw std::runtime_error(failure);
    return out;
  }

private:
  caf::scoped_actor self_;
  node_handles node_;
  node_context_ptr ctx_;
};

console::console(caf::actor_system& sys, node_handles node,
                 node_context_ptr ctx)
  : impl_(std::make_unique<impl>(sys, std::move(node), std::move(ctx))) {}

console::~console() = default;

bool console::handle(const std::string& line) {
  return impl_->handle(line);
}

void console::status() {
  impl_->status();
}

io::pmp_answer console::run_pmp(const io::pmp_command& c) {
  return impl_->run_pmp(c);
}

} // namespace darwin::cli
