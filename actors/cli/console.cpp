#include "actors/cli/console.hpp"

#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <caf/actor_system.hpp>
#include <caf/scoped_actor.hpp>

#include "actors/cli/console_text.hpp"
#include "io/hubs/vocabulary_file.hpp"
#include "io/text/numbers.hpp"
#include "io/text/words.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace darwin::cli {

namespace {

using ping_actor = caf::typed_actor<ping_iface>;

} // namespace

class console::impl {
public:
  impl(caf::actor_system& sys, node_handles node, node_context_ptr ctx)
    : self_(sys)
    , node_(std::move(node))
    , ctx_(std::move(ctx)) {
    if (ctx_->sink)
      ctx_->sink->name_actor(self_->id(), "console");
    try {
      vocab_ = io::load_vocabulary(ctx_->hubs_vocabulary.empty()
                                     ? io::default_vocabulary_path()
                                     : ctx_->hubs_vocabulary);
    } catch (const std::exception& e) {
      vocab_error_ = e.what(); // said when a goal is typed
    }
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
    if (!pending_verb_.empty()) { // the manual's two-line form: verb, noun
      const std::string verb = std::exchange(pending_verb_, {});
      if (args.empty() && !is_verb(cmd)) {
        run_goal(verb, {cmd});
        return true;
      }
    }
    if (cmd != "help" && is_verb(cmd)) { // `help` alone is the console's
      if (args.empty()) {
        pending_verb_ = cmd;
        std::cout << "which object? (a noun, e.g. comf)\n";
      } else {
        run_goal(cmd, args);
      }
      return true;
    }
    if (!dispatch(cmd, args))
      std::cout << "error: unknown command or wrong arguments: "
                << io::quoted(line) << " (try 'help')\n";
    return true;
  }

  void status() {
    ask<supervisor_actor>(
      node_.root,
      "status: ", [](node_report& r) { std::cout << report_text(r); },
      report_atom::value);
  }

  /// One PMP request through the directory; throws with a clear message.
  io::pmp_answer run_pmp(const io::pmp_command& c) {
    auto a = lookup("pmp");
    if (!a)
      throw std::runtime_error("no pmp service on this node");
    io::pmp_answer out;
    std::string failure;
    self_
      ->request(caf::actor_cast<pmp_actor>(a), ctx_->request_timeout,
                pmp_request_of(c))
      .receive([&](pmp_reply& r) { out = pmp_answer_of(r); },
               [&](caf::error& e) { failure = describe(e); });
    if (!failure.empty())
      throw std::runtime_error(failure);
    return out;
  }

private:
  // The word's handler, if the word and the number of arguments are known.
  bool dispatch(const std::string& cmd, const std::vector<std::string>& args) {
    const std::size_t n = args.size();
    if (cmd == "help")
      std::cout << console_help;
    else if (cmd == "status")
      status();
    else if (cmd == "names")
      ask<directory_actor>(
        node_.directory, "names: ",
        [](std::vector<std::string>& xs) {
          for (auto& x : xs)
            std::cout << "  " << x << "\n";
        },
        lookup_atom::value);
    else if (cmd == "ping" && n == 1)
      ask<ping_actor>(
        args[0], "ping " + args[0] + ": ",
        [](service_info& i) {
          std::cout << i.name << "@" << i.node << " generation " << i.generation
                    << "\n";
        },
        ping_atom::value);
    else if (cmd == "encode" && n > 0)
      for (auto& w : args)
        ask<hubs_actor>(
          "hubs", "", [](word_code& c) { std::cout << code_text(c); },
          encode_atom::value, w);
    else if (cmd == "restart" && n == 1)
      ask<supervisor_actor>(
        node_.root, "restart: ",
        [&](bool) { std::cout << "restarting " << args[0] << "\n"; },
        restart_atom::value, args[0]);
    else if (cmd == "fault" && n == 1)
      ask<supervisor_actor>(
        node_.root, "fault: ",
        [&](bool) { std::cout << "fault injected into " << args[0] << "\n"; },
        fault_atom::value, args[0]);
    else if (cmd == "answer" && n == 1)
      answer(args[0]);
    else if (cmd == "reach" && n == 3)
      reach(args);
    else if (cmd == "plan" && n >= 2)
      plan_for(args);
    else if (cmd == "memory" && n == 0)
      ask<memory_actor>(
        "memory", "", [](memory_stats& s) { std::cout << memory_text(s); },
        stats_atom::value);
    else if (cmd == "scene" && n == 0)
      ask<opc_actor>(
        "opc", "", [](scene& s) { std::cout << scene_text(s); },
        scene_atom::value);
    else if (cmd == "grasp" && n == 1)
      ask<grasp_actor>(
        "grasp", "", [](gripper_state& g) { std::cout << gripper_text(g); },
        grasp_atom::value, args[0]);
    else if (cmd == "release" && n == 0)
      ask<grasp_actor>(
        "grasp", "", [](gripper_state& g) { std::cout << gripper_text(g); },
        release_atom::value);
    else if (cmd == "insert" && n == 2)
      ask<align_actor>(
        "align", "", [](align_report& r) { std::cout << align_text(r); },
        align_atom::value, args[0], args[1]);
    else if (cmd == "arm" && n == 0)
      ask<robot_io_actor>(
        "robot_io", "", [](joint_state& s) { std::cout << joints_text(s); },
        state_atom::value);
    else
      return false;
    return true;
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

  /// Asks `to` (an actor, or a service named in the directory) with xs and
  /// waits: the reply goes to on_reply, an error is printed after `what`.
  template <class Handle, class To, class F, class... Ts>
  void ask(const To& to, const std::string& what, F on_reply, Ts&&... xs) {
    Handle h;
    if constexpr (std::is_convertible_v<const To&, std::string>) {
      auto a = lookup(to);
      if (!a)
        return;
      h = caf::actor_cast<Handle>(a);
    } else {
      h = to;
    }
    self_->request(h, ctx_->request_timeout, std::forward<Ts>(xs)...)
      .receive(std::move(on_reply), [&](caf::error& e) {
        std::cout << "error: " << what << describe(e) << "\n";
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
      c.has_target = true;
      std::cout << io::format_answer(run_pmp(c)) << "\n";
    } catch (const std::exception& e) {
      std::cout << "error: " << e.what() << "\n";
    }
  }

  /// A word through the hubs; prints the error and returns nothing when
  /// the hubs do not know it.
  caf::optional<hub_code> hub(bool verb, const std::string& word) {
    caf::optional<hub_code> out;
    auto ok = [&](hub_code& c) { out = std::move(c); };
    if (verb)
      ask<hubs_actor>("hubs", "", ok, verb_atom::value, word);
    else
      ask<hubs_actor>("hubs", "", ok, noun_atom::value, word);
    return out;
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
    ask<memory_actor>(
      "memory", "", [&](plan& p) { std::cout << plan_text(p, names); }, req);
  }

  bool is_verb(const std::string& w) const {
    for (const auto& v : vocab_.verbs)
      if (io::same_word(v.word, w))
        return true;
    return false;
  }

  /// A user goal to the observer, then its story until it ends or asks.
  void run_goal(const std::string& verb,
                const std::vector<std::string>& nouns) {
    if (!vocab_error_.empty()) {
      std::cout << "error: " << vocab_error_ << "\n";
      return;
    }
    ask<observer_actor>(
      "observer", "",
      [&](goal_accepted& a) {
        goal_ = a.goal;
        follow_goal();
      },
      user_goal{verb, nouns}, caf::actor_cast<caf::actor>(self_));
  }

  /// Prints the goal's progress until it is done, failed or asks the user
  /// (then `answer 1` or `answer 0` goes on).
  void follow_goal() {
    bool more = true;
    while (more) {
      self_->receive(
        [&](goal_progress& p) {
          if (p.goal != goal_)
            return;
          std::cout << progress_text(p);
          more = p.kind != "done" && p.kind != "failed" && p.kind != "prompt";
          if (p.kind != "prompt" && !more)
            goal_ = 0;
        },
        caf::after(ctx_->observer_goal_timeout + ctx_->request_timeout) >>
          [&] {
            std::cout << "error: the observer said nothing for longer than a "
                         "goal may take\n";
            more = false;
          });
    }
  }

  void answer(const std::string& text) {
    if (goal_ == 0) {
      std::cout << "error: no goal is waiting for an answer\n";
      return;
    }
    auto a = lookup("observer");
    if (!a)
      return;
    caf::anon_send(caf::actor_cast<observer_actor>(a),
                   user_answer{goal_, text});
    follow_goal();
  }

  caf::scoped_actor self_;
  node_handles node_;
  node_context_ptr ctx_;
  neural::vocabulary vocab_;
  std::string vocab_error_;
  std::string pending_verb_; // a verb typed alone, waiting for its noun
  uint32_t goal_ = 0;        // the goal being followed (0: none)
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
