#pragma once
/// @file
/// The console actor's insides, shared by its files: console.cpp (the
/// command table, the line dispatch, the session glue), console_goal.cpp
/// (following a goal's story, answers), console_teach.cpp (NewAsm).
/// Internal to actors/cli.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <caf/event_based_actor.hpp>

#include "actors/cli/console.hpp"
#include "actors/hubs.hpp"
#include "actors/lookup.hpp"
#include "actors/traced.hpp"
#include "io/observer/teaching.hpp"
#include "io/text/words.hpp"
#include "messages/interfaces.hpp"
#include "messages/registry.hpp"

namespace darwin::cli::console_detail {

using line_atom = caf::atom_constant<caf::atom("line")>;
using follow_atom = caf::atom_constant<caf::atom("follow")>;
using ping_actor = caf::typed_actor<ping_iface>;

/// The end of one line's command: fires `done` exactly once, inverted for
/// a line expected to fail; a line whose command was dropped without an
/// end (the console stopped) ends as failed.
class line_done {
public:
  line_done() = default;
  line_done(std::shared_ptr<console_output> out, bool expect_failure)
    : s_(std::make_shared<shared>()) {
    s_->out = std::move(out);
    s_->expect_failure = expect_failure;
  }

  void write(const std::string& text) const {
    if (s_ && s_->out->write)
      s_->out->write(text);
  }
  void fail(const std::string& why) const {
    write("error: " + why + "\n");
    finish(false);
  }
  void finish(bool ok, bool quit = false) const {
    if (s_)
      s_->finish(ok, quit);
  }
  explicit operator bool() const { return s_ != nullptr; }

private:
  struct shared {
    std::shared_ptr<console_output> out;
    bool expect_failure = false;
    bool fired = false;
    void finish(bool ok, bool quit) {
      if (fired)
        return;
      fired = true;
      if (expect_failure) {
        if (ok && out->write)
          out->write("error: this line was expected to fail (it starts "
                     "with '!') but did not\n");
        ok = !ok;
      }
      if (out->done)
        out->done({ok, quit});
    }
    ~shared() {
      if (!fired && out->write)
        out->write("error: the console stopped before this command ended\n");
      finish(false, false);
    }
  };
  std::shared_ptr<shared> s_;
};

struct console_state {
  node_handles node;
  node_context_ptr ctx;
  std::shared_ptr<console_output> out;
  std::vector<std::string> verbs;
  std::string vocab_error;
  std::string pending_verb; ///< a verb typed alone, waiting for its noun
  /// NewAsm in progress: lines go to the dialog (console_teach.cpp).
  std::unique_ptr<io::observer::teaching_dialog> teaching;
  uint32_t taught = 0;     ///< plans taught here: their stores' keys
  int64_t incarnation = 0; ///< this console's start, ns since the epoch
  // The goal being followed (0: none): its line ends when it is done,
  // failed or asks the user.
  uint32_t goal = 0;
  bool asking = false;
  /// The last answer sent was none the prompt takes (the observer asks
  /// again): the line that sent it fails.
  bool unclear = false;
  prompt_kind prompt = prompt_kind::none; ///< what the goal asks, if asking
  uint32_t epoch = 0; ///< the follow timer's; bumped when it is re-armed
  uint32_t observer_generation = 0;
  /// When that observer started: a restarted node's observer is generation
  /// 0 again, but started later.
  int64_t observer_started_ns = 0;
  line_done goal_line;
};

using console_impl = traced_actor<console_state, caf::event_based_actor>;

/// Asks `to` (typed handle) and writes text(reply); errors after `what`.
template <class T, class Handle, class Text, class... Ts>
void ask_actor(console_impl* self, const Handle& to, line_done d,
               std::string what, Text text, Ts... xs) {
  self->request(to, self->state.ctx->request_timeout, xs...)
    .then(
      [d, text](T& x) mutable {
        d.write(text(x));
        d.finish(true);
      },
      [d, what](caf::error& e) { d.fail(what + describe(e)); });
}

/// Finds service S, then hands its typed handle to f; a lookup error ends
/// the line.
template <class S, class F>
void with_service(console_impl* self, line_done d, F f) {
  lookup<S>(self, std::move(f), [d](caf::error& e) { d.fail(describe(e)); });
}

/// Finds the service a user named (`ping NAME`), then hands it to f.
template <class F>
void with_named_service(console_impl* self, const std::string& name,
                        line_done d, F f) {
  self
    ->request(self->state.node.directory, self->state.ctx->request_timeout,
              lookup_atom::value, name)
    .then([f](caf::actor& a) mutable { f(std::move(a)); },
          [d](caf::error& e) { d.fail(describe(e)); });
}

/// Asks service S and writes text(reply).
template <class S, class T, class Text, class... Ts>
void ask(console_impl* self, line_done d, Text text, Ts... xs) {
  with_service<S>(self, d, [=](typename S::handle a) {
    ask_actor<T>(self, a, d, "", text, xs...);
  });
}

inline bool is_verb(const console_state& st, const std::string& w) {
  for (const auto& v : st.verbs)
    if (io::same_word(v, w))
      return true;
  return false;
}

// ---- the words (console_words.cpp) ----

/// What a console word does with its arguments; it ends `d`.
using handler = void (*)(console_impl*, const std::vector<std::string>&,
                         line_done);

/// Every console word's handler, by word.
const std::map<std::string, handler>& console_words();

// ---- the goal and its story (console_goal.cpp) ----

/// Sends goal VERB NOUNS to the observer and follows it: the line ends when
/// the goal is done, failed or asks.
void run_goal(console_impl* self, const std::string& verb,
              std::vector<std::string> nouns, line_done d);
/// A progress message of the goal followed: printed; done, failed and a
/// prompt end its line.
void on_progress(console_impl* self, goal_progress& p);
/// The follow timer fired.
void on_follow(console_impl* self, uint32_t goal, uint32_t epoch);
/// `plan VERB NOUN [in NOUN...]`: every word through the hubs, then
/// memory's plan for them, written as the console writes plans.
void plan_for(console_impl* self, const std::vector<std::string>& args,
              line_done d);
/// The user's answer to the observer's question.
void answer(console_impl* self, const std::string& text, line_done d);

// ---- NewAsm (console_teach.cpp) ----

/// `newasm`: the dialog starts; its first prompt is written.
void start_teaching(console_impl* self, line_done d);
/// A line while the dialog runs.
void teach_line(console_impl* self, const std::string& text, line_done d);

} // namespace darwin::cli::console_detail
