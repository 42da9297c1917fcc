/// @file
/// The console's words (docs/console.md): what each one asks of the node
/// and its services, and how the answer is written.

#include <cmath>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <caf/actor_system.hpp>
#include <caf/event_based_actor.hpp>
#include <caf/scoped_actor.hpp>
#include <caf/send.hpp>

#include "actors/cli/console_commands.hpp"
#include "actors/cli/console_internal.hpp"
#include "actors/cli/console_text.hpp"
#include "actors/traced.hpp"
#include "io/hubs/vocabulary_file.hpp"
#include "io/text/numbers.hpp"
#include "io/text/words.hpp"
#include "io/units.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace darwin::cli::console_detail {

namespace {

void reach(console_impl* self, const std::vector<std::string>& xyz,
           line_done d) {
  static const char* axis[] = {"reach X (mm)", "reach Y (mm)", "reach Z (mm)"};
  io::pmp_command c;
  try {
    for (int i = 0; i < 3; ++i)
      c.target_mm[i] =
        io::parse_double(xyz[static_cast<std::size_t>(i)], axis[i]);
  } catch (const std::exception& e) {
    return d.fail(e.what());
  }
  c.has_target = true;
  ask<svc::pmp, pmp_reply>(
    self, d,
    [](pmp_reply& r) { return io::format_answer(pmp_answer_of(r)) + "\n"; },
    pmp_request_of(c));
}

// `world remove ID`, `world put KIND X Y YAW` (mm, deg).
void world_fault(console_impl* self, const std::vector<std::string>& a,
                 line_done d) {
  const std::string usage = "world remove ID | world put KIND X Y YAW";
  if (io::same_word(a[0], "remove") && a.size() == 2) {
    return ask<svc::world, std::string>(
      self, d,
      [](std::string& id) { return "removed " + id + " from the cell\n"; },
      remove_atom::value, a[1]);
  }
  if (!io::same_word(a[0], "put") || a.size() != 5)
    return d.fail("'world' takes remove ID or put KIND X Y YAW: " + usage);
  double x = 0, y = 0, yaw = 0;
  try {
    x = io::parse_double(a[2], "world put X (mm)") * 1e-3;
    y = io::parse_double(a[3], "world put Y (mm)") * 1e-3;
    yaw = io::parse_double(a[4], "world put YAW (deg)") * io::deg;
  } catch (const std::exception& e) {
    return d.fail(e.what());
  }
  if (std::abs(yaw) > 2 * M_PI)
    return d.fail("world put YAW (deg) must be within -360 to 360, not "
                  + io::quoted(a[4]));
  ask<svc::world, std::string>(
    self, d, [](std::string& id) { return "put " + id + " on the table\n"; },
    put_atom::value, a[1], x, y, yaw);
}

// The node's words: help, the goal's answer, the services and peers.
void add_node_words(std::map<std::string, handler>& table) {
  using args_t = const std::vector<std::string>&;
  table.insert({
    {"help",
     [](console_impl* self, args_t a, line_done d) {
       if (a.empty()) {
         d.write(help_text(self->state.verbs));
         return d.finish(true);
       }
       if (auto h = help_text(a[0])) {
         d.write(*h);
         return d.finish(true);
       }
       if (is_verb(self->state, a[0])) {
         d.write(a[0]
                 + " NOUN...: a goal for the observer (docs/observer.md)\n");
         return d.finish(true);
       }
       d.fail(unknown_word(a[0], self->state.verbs));
     }},
    {"answer",
     [](console_impl* self, args_t a, line_done d) { answer(self, a[0], d); }},
    {"status",
     [](console_impl* self, args_t, line_done d) {
       ask_actor<node_report>(
         self, self->state.node.root, d,
         "status: ", [](node_report& r) { return report_text(r); },
         report_atom::value);
     }},
    {"names",
     [](console_impl* self, args_t, line_done d) {
       ask_actor<std::vector<std::string>>(
         self, self->state.node.directory, d, "names: ",
         [](std::vector<std::string>& xs) {
           std::string out;
           for (auto& x : xs)
             out += "  " + x + "\n";
           return out;
         },
         lookup_atom::value);
     }},
    {"peers",
     [](console_impl* self, args_t, line_done d) {
       ask_actor<std::vector<peer_status>>(
         self, self->state.node.directory, d,
         "peers: ", [](std::vector<peer_status>& xs) { return peers_text(xs); },
         peers_atom::value);
     }},
    {"ping",
     [](console_impl* self, args_t a, line_done d) {
       const auto name = a[0];
       with_named_service(self, name, d, [self, name, d](caf::actor x) {
         ask_actor<service_info>(
           self, caf::actor_cast<ping_actor>(x), d, "ping " + name + ": ",
           [](service_info& i) {
             return i.name + "@" + i.node + " generation "
                    + std::to_string(i.generation) + "\n";
           },
           ping_atom::value);
       });
     }},
  });
}

// The words that ask the hubs and the supervisor: encode, restart, fault.
void add_service_words(std::map<std::string, handler>& table) {
  using args_t = const std::vector<std::string>&;
  table.insert({
    {"encode",
     [](console_impl* self, args_t a, line_done d) {
       // One line per word, in order; the line fails if any word does.
       struct acc {
         std::vector<std::string> text;
         std::size_t left = 0;
         bool ok = true;
       };
       auto s = std::make_shared<acc>();
       s->text.resize(a.size());
       s->left = a.size();
       with_service<svc::hubs>(self, d, [self, a, s, d](svc::hubs::handle h) {
         for (std::size_t i = 0; i < a.size(); ++i) {
           auto done = [s, d] {
             if (--s->left > 0)
               return;
             for (auto& t : s->text)
               d.write(t);
             d.finish(s->ok);
           };
           self
             ->request(caf::actor_cast<hubs_actor>(h),
                       self->state.ctx->request_timeout, encode_atom::value,
                       a[i])
             .then(
               [s, i, done](word_code& c) {
                 s->text[i] = code_text(c);
                 done();
               },
               [s, i, done](caf::error& e) {
                 s->text[i] = "error: " + describe(e) + "\n";
                 s->ok = false;
                 done();
               });
         }
       });
     }},
    {"restart",
     [](console_impl* self, args_t a, line_done d) {
       const auto name = a[0];
       ask_actor<bool>(
         self, self->state.node.root, d,
         "restart: ", [name](bool) { return "restarting " + name + "\n"; },
         restart_atom::value, name);
     }},
    {"fault",
     [](console_impl* self, args_t a, line_done d) {
       const auto name = a[0];
       ask_actor<bool>(
         self, self->state.node.root, d, "fault: ",
         [name](bool) { return "fault injected into " + name + "\n"; },
         fault_atom::value, name);
     }},
  });
}

// The cell's words: the PMP, memory, the cell's services, teaching.
void add_cell_words(std::map<std::string, handler>& table) {
  using args_t = const std::vector<std::string>&;
  table.insert({
    {"reach", reach},
    {"plan", plan_for},
    {"memory",
     [](console_impl* self, args_t, line_done d) {
       ask<svc::memory, memory_stats>(self, d, memory_text, stats_atom::value);
     }},
    {"scene",
     [](console_impl* self, args_t, line_done d) {
       ask<svc::opc, scene>(self, d, scene_text, scene_atom::value);
     }},
    {"grasp",
     [](console_impl* self, args_t a, line_done d) {
       ask<svc::grasp, gripper_state>(self, d, gripper_text, grasp_atom::value,
                                      a[0]);
     }},
    {"insert",
     [](console_impl* self, args_t a, line_done d) {
       ask<svc::align, align_report>(self, d, align_text, align_atom::value,
                                     a[0], a[1]);
     }},
    {"release",
     [](console_impl* self, args_t, line_done d) {
       ask<svc::grasp, gripper_state>(self, d, gripper_text,
                                      release_atom::value);
     }},
    {"arm",
     [](console_impl* self, args_t, line_done d) {
       ask<svc::robot_io, joint_state>(self, d, joints_text, state_atom::value);
     }},
    {"stop",
     [](console_impl* self, args_t, line_done d) {
       ask<svc::observer, std::string>(
         self, d, [](const std::string& s) { return s + "\n"; },
         stop_atom::value);
     }},
    {"world", world_fault},
    {"newasm",
     [](console_impl* self, args_t, line_done d) { start_teaching(self, d); }},
    {"quit", [](console_impl*, args_t, line_done d) { d.finish(true, true); }},
  });
}

} // namespace

const std::map<std::string, handler>& console_words() {
  static const std::map<std::string, handler> table = [] {
    std::map<std::string, handler> t;
    add_node_words(t);
    add_service_words(t);
    add_cell_words(t);
    return t;
  }();
  return table;
}

} // namespace darwin::cli::console_detail
