#pragma once
/// @file
/// A darwin node: its configuration, its root supervisor, its directory and
/// the supervised services a deployment file asks for.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <caf/actor_system_config.hpp>
#include <caf/fwd.hpp>

#include "actors/node_context.hpp"
#include "messages/interfaces.hpp"
#include "neural/memory/defaults.hpp"

namespace darwin {

/// CAF's scheduler and middleman set for request latency between nodes
/// rather than CAF's defaults (docs/distribution.md has the measurement);
/// a node's configuration starts from it, and its INI file or command line
/// can still set each key (`--work-stealing.moderate-poll-attempts=500`).
void tune_for_latency(caf::actor_system_config& cfg);

/// darwin's options on top of CAF's (group "darwin" in INI files and on the
/// command line as --darwin.NAME=VALUE), parsed into `values`; the option
/// table in actors/node_config.cpp names each one once.
class node_config : public caf::actor_system_config {
public:
  node_config();

  node_context values;

  /// Sets each choice option from its text as parsed: "" or what is wrong
  /// ("darwin.observer.explore must be one of ...").
  std::string apply_choices();

private:
  /// A choice option's text, as CAF parses it (CAF does not know our
  /// enums), and how to set the enum from it.
  struct choice_binding {
    std::string key;
    std::shared_ptr<std::string> text;
    std::vector<std::string> names;
    std::function<void(std::size_t)> set;
  };
  std::vector<choice_binding> choices_;
  friend class option_registrar;
};

/// Parses `args` (CAF options) and, if not empty, the deployment file; then
/// validates what CAF does not: a value of the wrong type in the file
/// (which CAF silently drops), ranges, and unknown actor names. A file of
/// several nodes ([node.NAME] sections, actors/deployment.hpp) needs
/// `node_name`: the node's own section and its peers are read from it.
/// Returns a clear message on failure, or an empty string. A message that
/// starts with unknown_node_option is a usage error (a misspelt option).
inline constexpr const char* unknown_node_option = "unknown node option";
std::string load_config(node_config& cfg, std::vector<std::string> args,
                        const std::string& deployment,
                        const std::string& node_name = {});

/// Every darwin option's key after "darwin." ("node", "pmp.rpc-port", ...),
/// in the order of the option table.
std::vector<std::string> node_option_keys();

/// Builds the shared node context from a parsed configuration; opens the
/// trace sink if `cfg.values.trace` is set (throws std::runtime_error naming
/// the file if it cannot be opened).
node_context_ptr make_context(const node_config& cfg);

/// Spawns one supervised service under the root supervisor `parent` and
/// returns its stable (front) handle.
using service_launcher =
  std::function<caf::actor(caf::local_actor* parent, const supervisor_actor&)>;

/// Prepares a service for a node (loads what it needs, checks its options)
/// and returns its launcher. Runs in start_node, before any actor: it
/// throws std::runtime_error with a clear message instead of leaving a
/// service that crashes on start.
using service_factory =
  std::function<service_launcher(const node_context_ptr&)>;

using service_table = std::map<std::string, service_factory>;

/// A front on this node for `service` on peer node `peer` (at `address`),
/// typed on the service's interface (actors/remote_front.hpp).
using remote_spawner = std::function<caf::actor(
  caf::local_actor*, node_context_ptr, const std::string& service,
  const std::string& peer, const std::string& address)>;

/// Everything a node knows of one service (actors/service.hpp makes one).
struct service_descriptor {
  std::string name;    ///< as a deployment's actors list names it
  std::string summary; ///< what it is for, one line
  /// Its options structs (the node registers and checks them).
  std::vector<option_block> options;
  bool cell = false; ///< it drives the simulated cell's robot
  service_factory factory;
  remote_spawner remote;
};

/// Every service of this build, in the order the docs list them.
const std::vector<service_descriptor>& service_descriptors();

/// The descriptor named `name`, or null.
const service_descriptor* find_service(const std::string& name);

/// The services this build offers, by deployment name (their factories).
const service_table& builtin_services();

/// Every option block of a node: the node's own, the remote console's,
/// each service's.
const std::vector<option_block>& node_option_blocks();

/// The services and options of this build as docs/running.md shows them
/// (`darwin options --markdown` writes it; a test compares).
std::string node_options_markdown();

/// Handles of a running node, and its context (the one given, with the
/// directory set: what its services share).
struct node_handles {
  supervisor_actor root;
  directory_actor directory;
  node_context_ptr context;
};

/// Spawns the directory and the root supervisor, which spawns every service
/// in `services` (each looked up in `table`) and registers it by name.
/// Throws std::invalid_argument for a name missing from `table`.
node_handles start_node(caf::actor_system& sys, node_context_ptr ctx,
                        const std::vector<std::string>& services,
                        const service_table& table = builtin_services());

/// Spawns a directory (normally start_node does).
directory_actor spawn_directory(caf::actor_system& sys, node_context_ptr ctx);

} // namespace darwin
