#include "actors/cli/console.hpp"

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

namespace darwin::cli {

namespace {

using namespace console_detail;

// ---- the commands ----

using handler = void (*)(console_impl*, const std::vector<std::string>&,
                         line_done);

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

// `plan VERB NOUN [in NOUN...]`: every word through the hubs, then memory.
void plan_for(console_impl* self, const std::vector<std::string>& args,
              line_done d) {
  if (args.size() > 2 && !io::same_word(args[2], "in"))
    return d.fail("plan VERB NOUN [in NOUN...]: the third word must be 'in', "
                  "not "
                  + io::quoted(args[2]));
  if (args.size() == 3)
    return d.fail("plan VERB NOUN in NOUN...: name the scene's nouns after "
                  "'in'");
  struct acc {
    plan_request req;
    std::map<std::vector<uint16_t>, std::string> names;
    std::size_t left = 0;
    bool failed = false;
  };
  auto a = std::make_shared<acc>();
  a->left = args.size() == 2 ? 2 : args.size() - 1;
  with_service<svc::hubs>(self, d, [self, args, a, d](svc::hubs::handle h) {
    auto hubs = caf::actor_cast<hubs_actor>(h);
    auto next = [self, a, d] {
      if (--a->left > 0 || a->failed)
        return;
      auto names = a->names;
      ask<svc::memory, plan>(
        self, d, [names](plan& p) { return plan_text(p, names); }, a->req);
    };
    auto fail = [a, d](caf::error& e) {
      if (!std::exchange(a->failed, true))
        d.fail(describe(e));
    };
    self
      ->request(hubs, self->state.ctx->request_timeout, verb_atom::value,
                args[0])
      .then(
        [a, next](hub_code& c) {
          a->req.goal_action = static_cast<uint8_t>(c.units.at(0));
          next();
        },
        fail);
    self
      ->request(hubs, self->state.ctx->request_timeout, noun_atom::value,
                args[1])
      .then(
        [a, next](hub_code& c) {
          a->req.goal_object = c.units;
          a->names[c.units] = c.word;
          next();
        },
        fail);
    for (std::size_t i = 3; i < args.size(); ++i)
      self
        ->request(hubs, self->state.ctx->request_timeout, noun_atom::value,
                  args[i])
        .then(
          [a, next](hub_code& c) {
            a->names[c.units] = c.word;
            a->req.scene.push_back(c.units);
            next();
          },
          fail);
  });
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
  ask<svc::world, std::string>(
    self, d, [](std::string& id) { return "put " + id + " on the table\n"; },
    put_atom::value, a[1], x, y, yaw);
}

const std::map<std::string, handler>& handlers() {
  using args_t = const std::vector<std::string>&;
  static const std::map<std::string, handler> table = {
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
    {"world", world_fault},
    {"newasm",
     [](console_impl* self, args_t, line_done d) { start_teaching(self, d); }},
    {"quit", [](console_impl*, args_t, line_done d) { d.finish(true, true); }},
  };
  return table;
}

void on_line(console_impl* self, const std::string& text) {
  auto& st = self->state;
  const auto line = split_line(text);
  line_done d{st.out, line.expect_failure};
  if (line.comment)
    return d.finish(true);
  if (st.teaching) { // NewAsm: every line is the dialog's
    std::string words;
    for (const auto& w : line.words)
      words += (words.empty() ? "" : " ") + w;
    return teach_line(self, words, d);
  }
  const auto& w = line.words;
  if (w.empty()) {
    if (!st.pending_verb.empty())
      return d.fail("empty line: type the object of '" + st.pending_verb
                    + "' (a noun, e.g. comf)");
    return d.fail("empty line: type a command ('help' lists them) or a goal "
                  "VERB NOUN");
  }
  const std::vector<std::string> args(w.begin() + 1, w.end());
  const auto* cmd = find_command(w[0]);
  const bool verb =
    is_verb(st, w[0]) && (cmd == nullptr || cmd->word != "help");
  // The manual's two-line form: the verb, then its noun on the next line.
  if (!st.pending_verb.empty()) {
    const std::string pending = std::exchange(st.pending_verb, {});
    if (cmd == nullptr && !verb)
      return run_goal(self, pending, w, d);
  }
  // While the user is asked, a bare word is the answer.
  if (st.asking && cmd == nullptr && !verb && w.size() == 1)
    return answer(self, w[0], d);
  if (verb) {
    if (args.empty()) {
      st.pending_verb = w[0];
      d.write("which object? (a noun, e.g. comf)\n");
      return d.finish(true);
    }
    return run_goal(self, w[0], args, d);
  }
  if (cmd == nullptr)
    return d.fail(unknown_word(w[0], st.verbs));
  if (auto why = argument_error(*cmd, args.size()))
    return d.fail(*why);
  handlers().at(cmd->word)(self, args, d);
}

caf::behavior console_behavior(console_impl* self) {
  self->monitor(self->state.node.root);
  self->set_down_handler([self](caf::down_msg& m) {
    if (m.source == self->state.node.root.address())
      self->quit();
  });
  return {
    [self](line_atom, std::string& text) { on_line(self, text); },
    [self](goal_progress& p) { on_progress(self, p); },
    [self](follow_atom, uint32_t goal, uint32_t epoch) {
      on_follow(self, goal, epoch);
    },
    [self](stop_atom) { self->quit(); },
  };
}

} // namespace

caf::actor spawn_console(caf::actor_system& sys, const node_handles& node,
                         node_context_ptr ctx, console_output out) {
  std::vector<std::string> verbs;
  std::string vocab_error;
  try {
    auto v =
      io::load_vocabulary(ctx->options<hubs_options>().vocabulary_path());
    for (const auto& x : v.verbs)
      verbs.push_back(x.word);
  } catch (const std::exception& e) {
    vocab_error = e.what(); // said when a goal is typed
  }
  // The console finds services in the node it was given.
  auto own = std::make_shared<node_context>(*ctx);
  own->directory = node.directory.address();
  ctx = own;
  auto shared_out = std::make_shared<console_output>(std::move(out));
  console_impl::init_fn init = [=](console_impl* self) {
    auto& st = self->state;
    st.node = node;
    st.ctx = ctx;
    st.out = shared_out;
    st.verbs = verbs;
    st.vocab_error = vocab_error;
    st.incarnation = std::chrono::duration_cast<std::chrono::nanoseconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count();
    return console_behavior(self);
  };
  return sys.spawn<console_impl>(ctx, std::string{"console"}, std::move(init));
}

void send_line(const caf::actor& console, std::string line) {
  caf::anon_send(console, line_atom::value, std::move(line));
}

console_session::console_session(caf::actor_system& sys,
                                 const node_handles& node, node_context_ptr ctx,
                                 std::ostream& out)
  : wait_(std::make_shared<waiting>()) {
  auto w = wait_;
  auto lock = std::make_shared<std::mutex>();
  console_output o;
  o.write = [&out, lock](const std::string& text) {
    std::lock_guard<std::mutex> g{*lock};
    out << text << std::flush;
  };
  o.done = [w](line_result r) {
    std::lock_guard<std::mutex> g{w->m};
    w->results.push_back(r);
    w->cv.notify_all();
  };
  actor_ = spawn_console(sys, node, std::move(ctx), std::move(o));
}

console_session::~console_session() {
  caf::anon_send(actor_, stop_atom::value);
}

line_result console_session::run(const std::string& line) {
  send_line(actor_, line);
  std::unique_lock<std::mutex> g{wait_->m};
  wait_->cv.wait(g, [&] { return !wait_->results.empty(); });
  auto r = wait_->results.front();
  wait_->results.pop_front();
  return r;
}

io::pmp_answer blocking_pmp(caf::actor_system& sys, const node_handles& node,
                            const node_context_ptr& ctx,
                            const io::pmp_command& c) {
  caf::scoped_actor self{sys};
  caf::actor pmp;
  std::string failure;
  self
    ->request(node.directory, ctx->request_timeout, lookup_atom::value,
              std::string{svc::pmp::name})
    .receive([&](caf::actor& a) { pmp = std::move(a); },
             [&](caf::error& e) { failure = describe(e); });
  if (!pmp)
    throw std::runtime_error(failure.empty() ? "no pmp service on this node"
                                             : failure);
  io::pmp_answer out;
  self
    ->request(caf::actor_cast<svc::pmp::handle>(pmp), ctx->request_timeout,
              pmp_request_of(c))
    .receive([&](pmp_reply& r) { out = pmp_answer_of(r); },
             [&](caf::error& e) { failure = describe(e); });
  if (!failure.empty())
    throw std::runtime_error(failure);
  return out;
}

} // namespace darwin::cli
