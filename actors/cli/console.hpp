#pragma once
/// @file
/// The console of a running node: an actor that takes one line of the
/// proto-language at a time and writes its replies as they come, so a
/// goal's story and the observer's prompts reach the user while the goal
/// runs. Lines come from an input thread outside CAF (`darwin run`'s
/// stdin or script, a remote console's socket, a test); the words are
/// listed by `help` (actors/cli/console_commands.hpp) and in
/// docs/console.md.

#include <condition_variable>
#include <deque>
#include <functional>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <caf/actor.hpp>
#include <caf/fwd.hpp>

#include "actors/node.hpp"
#include "io/rpc/pmp_text.hpp"

namespace darwin::cli {

/// How a line's command ended.
struct line_result {
  bool ok = true;    ///< false: it failed (said in its reply)
  bool quit = false; ///< `quit`: the console ends
};

/// Where a console writes. Both are called on the console actor's thread,
/// in order: every `write` of a line's command, then its `done` (exactly
/// once per line, also when the console stops before the command ended).
struct console_output {
  std::function<void(const std::string& text)> write;
  std::function<void(line_result)> done;
};

/// Spawns a console of `node`, linked to its root supervisor (it ends with
/// the node).
caf::actor spawn_console(caf::actor_system& sys, const node_handles& node,
                         node_context_ptr ctx, console_output out);

/// Hands one line to a console (any thread; does not wait).
void send_line(const caf::actor& console, std::string line);

/// A console driven from a thread outside CAF, one line at a time: what
/// `darwin run` and the remote console run.
class console_session {
public:
  console_session(caf::actor_system& sys, const node_handles& node,
                  node_context_ptr ctx, std::ostream& out);
  /// Stops the console actor.
  ~console_session();
  console_session(const console_session&) = delete;
  console_session& operator=(const console_session&) = delete;

  /// Runs one line and waits until its command ended (a goal: until it is
  /// done, failed, or asks the user). While it waits, `urgent` is asked
  /// every 50 ms for lines to run beside it at once (`stop` typed at a
  /// terminal while a goal runs), on a second console of the node, each
  /// waited for. Never call it on a CAF thread.
  line_result
  run(const std::string& line,
      const std::function<std::optional<std::string>()>& urgent = {});

private:
  struct waiting {
    std::mutex m;
    std::condition_variable cv;
    std::deque<line_result> results;
  };
  static line_result wait_for(waiting& w);
  std::shared_ptr<waiting> wait_, side_wait_;
  caf::actor actor_, side_;
};

/// One PMP request through the node's directory, from a thread outside CAF
/// (the PMP text RPC's sessions); throws std::runtime_error with a clear
/// message.
io::pmp_answer blocking_pmp(caf::actor_system& sys, const node_handles& node,
                            const node_context_ptr& ctx,
                            const io::pmp_command& c);

} // namespace darwin::cli
