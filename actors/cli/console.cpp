#include "actors/cli/console.hpp"

#include <chrono>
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
  console_words().at(cmd->word)(self, args, d);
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
  // Whatever a reply carries (a word typed, a name from a file or a peer),
  // no control character reaches the terminal raw.
  if (out.write)
    out.write = [w = std::move(out.write)](const std::string& text) {
      w(io::visible(text, true));
    };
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
  : wait_(std::make_shared<waiting>())
  , side_wait_(std::make_shared<waiting>()) {
  auto lock = std::make_shared<std::mutex>();
  auto output = [&out, lock](const std::shared_ptr<waiting>& w) {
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
    return o;
  };
  actor_ = spawn_console(sys, node, ctx, output(wait_));
  side_ = spawn_console(sys, node, std::move(ctx), output(side_wait_));
}

console_session::~console_session() {
  caf::anon_send(actor_, stop_atom::value);
  caf::anon_send(side_, stop_atom::value);
}

line_result console_session::wait_for(waiting& w) {
  std::unique_lock<std::mutex> g{w.m};
  w.cv.wait(g, [&] { return !w.results.empty(); });
  auto r = w.results.front();
  w.results.pop_front();
  return r;
}

line_result console_session::run(
  const std::string& line,
  const std::function<std::optional<std::string>()>& urgent) {
  send_line(actor_, line);
  if (!urgent)
    return wait_for(*wait_);
  for (;;) {
    {
      std::unique_lock<std::mutex> g{wait_->m};
      if (wait_->cv.wait_for(g, std::chrono::milliseconds(50),
                             [&] { return !wait_->results.empty(); })) {
        auto r = wait_->results.front();
        wait_->results.pop_front();
        return r;
      }
    }
    while (auto u = urgent()) {
      send_line(side_, *u);
      wait_for(*side_wait_);
    }
  }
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
