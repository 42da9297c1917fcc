#pragma once
/// @file
/// The console of a running node (`darwin run`): one line of the
/// proto-language in, a plain-text reply out. Replies go to stdout; the
/// words are listed by `help` at the prompt and in docs/console.md.

#include <memory>
#include <string>

#include <caf/fwd.hpp>

#include "actors/node.hpp"
#include "io/rpc/pmp_text.hpp"

namespace darwin::cli {

class console {
public:
  console(caf::actor_system& sys, node_handles node, node_context_ptr ctx);
  ~console();
  console(const console&) = delete;
  console& operator=(const console&) = delete;

  /// Handles one line; returns false on quit.
  bool handle(const std::string& line);

  /// Prints every service's health.
  void status();

  /// One PMP request through the directory; throws with a clear message.
  io::pmp_answer run_pmp(const io::pmp_command& c);

private:
  class impl;
  std::unique_ptr<impl> impl_;
};

} // namespace darwin::cli
