#pragma once
/// @file
/// What every actor of a node shares: the node's own options (its name,
/// timeouts, restart limits, tracing, links to its peers), its runtime
/// (the trace sink, its directory, its peers) and each service's options
/// (`options<T>()`, declared in the service's own header: a change to one
/// recompiles that service, not every CAF unit).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <caf/actor_addr.hpp>

#include "actors/options.hpp"
#include "io/trace/trace_sink.hpp"

namespace darwin {

/// Another node of this node's deployment (its [node.NAME] section).
struct peer_spec {
  std::string name;
  std::string host;
  uint16_t port = 0;
  std::vector<std::string> services;
  /// This node connects to it (it comes earlier in the deployment file);
  /// otherwise it connects to this node.
  bool dial = false;
};

/// What a node does when a service escalates.
enum class escalation_policy { report, shutdown };

inline const std::vector<std::pair<escalation_policy, const char*>>&
choices(escalation_policy) {
  static const std::vector<std::pair<escalation_policy, const char*>> c = {
    {escalation_policy::report, "report"},
    {escalation_policy::shutdown, "shutdown"}};
  return c;
}

/// The node's own options (group darwin and darwin.net, and debug.faults).
struct node_options {
  std::string node = "local";
  std::vector<std::string> actors; ///< the services this node hosts
  /// Services that run on a thread of their own (their blocking work then
  /// leaves the node's shared scheduler threads to the others).
  std::vector<std::string> detached;
  option_duration request_timeout = std::chrono::seconds(5);
  uint32_t max_restarts = 5; ///< within the window
  option_duration restart_window = std::chrono::seconds(10);
  escalation_policy on_escalation = escalation_policy::report;
  std::string trace; ///< JSON-lines file of every message ("": off)
  /// Each traced message's content too (the costly part of a record).
  bool trace_content = true;
  // Group darwin.net: this node among the nodes of a deployment.
  std::string net_host = "127.0.0.1"; ///< where peers reach this node
  uint16_t net_port = 0;              ///< 0: peers cannot reach it
  /// CAF's heartbeats between nodes, and how long a silent peer may stay
  /// silent before it counts as lost (the same on every node).
  option_duration net_heartbeat = std::chrono::milliseconds(500);
  option_duration net_connection_timeout = std::chrono::seconds(2);
  /// The deployment's certificates (`darwin certs`): DIR/ca.pem, and
  /// DIR/NODE.pem and DIR/NODE.key of this node. "": links are plain TCP.
  std::string net_tls_dir;
  /// Listening or dialing beyond loopback without TLS.
  bool net_allow_plain_remote = false;
  /// The colour of RGB-D frames sent to peers: 0 lossless, else JPEG's
  /// quality.
  uint32_t net_colour_quality = 0;
  /// How long `darwin run` waits for its peers before its console input.
  option_duration net_peer_wait = std::chrono::seconds(15);
  /// darwin.debug.faults: the console's `fault NAME` is accepted.
  bool debug_faults = false;

  /// Links use TLS: net_tls_dir is set.
  bool tls() const { return !net_tls_dir.empty(); }

  template <class F>
  void each(F&& f) {
    f(node, {"node", "the node's name in traces and reports"});
    f(actors, {"actors", "services this node hosts, e.g. [\"hubs\"] ('darwin "
                         "options' lists the services of this build)"});
    f(detached,
      {"detached",
       "services that run on a thread of their own (the shipped deployments: "
       "pmp, memory, robot_io, vision, world): their blocking work (PMP "
       "solves, memory fsyncs and recalls, TCP clients, rendering) then "
       "leaves the node's shared scheduler threads to the other services and "
       "to the directory"});
    f(request_timeout,
      {"request-timeout", "time limit of every request between actors"});
    f(max_restarts,
      option_meta{"max-restarts", "restarts of one service allowed within "
                                  "restart-window"}
        .at_least(1));
    f(restart_window,
      {"restart-window", "window of the restart-intensity limit"});
    f(on_escalation, {"on-escalation", "report keeps the node up when a "
                                       "service escalates, shutdown stops it"});
    f(trace, {"trace", "record every message into this JSON-lines file (also "
                       "--trace)"});
    f(trace_content,
      {"trace-content", "record each message's content (cut to 164 "
                        "characters) too; false keeps type, ids and times, "
                        "the cheaper record (docs/running.md, Tracing)"});
    f(net_host, {"net.host", "address where this node listens for its peers "
                             "(a deployment's [node.NAME] host, "
                             "docs/distribution.md)"});
    f(net_port,
      option_meta{"net.port", "port where this node listens for its peers "
                              "(0: no peer reaches it)"}
        .in(0, 65535));
    f(net_heartbeat, {"net.heartbeat", "interval of CAF's heartbeats between "
                                       "nodes (the same on every node)"});
    f(net_connection_timeout,
      {"net.connection-timeout", "a peer silent this long is lost (a few "
                                 "heartbeats; a hung peer is noticed after "
                                 "it)"});
    f(net_tls_dir,
      {"net.tls-dir",
       "the deployment's certificates, made by 'darwin certs': ca.pem and "
       "this node's NODE.pem, NODE.key (mode 600, checked at start); links "
       "to peers then use TLS with both sides authenticated (\"\": plain "
       "TCP, loopback only)"});
    f(net_allow_plain_remote,
      {"net.allow-plain-remote", "listen on or dial a non-loopback address "
                                 "without TLS (refused otherwise: anyone on "
                                 "that network could join)"});
    f(net_colour_quality,
      option_meta{"net.colour-quality",
                  "the colour of RGB-D frames sent to other nodes: 0 "
                  "lossless, 1-100 JPEG of that quality (3.3x smaller "
                  "frames, but JPEG halves the colour's resolution and "
                  "vision's colour segmentation then loses the fuse in its "
                  "stand); depth is always lossless (docs/distribution.md, "
                  "Frames)"}
        .in(0, 100));
    f(net_peer_wait, {"net.peer-wait", "how long 'darwin run' waits for its "
                                       "peers before it reads its console "
                                       "input"});
    f(debug_faults,
      {"debug.faults", "accept the console's 'fault NAME' (a service fails "
                       "as if it threw), to exercise restarts and "
                       "escalation; off in production"});
  }
};

/// A node's settings and runtime, shared (const) by all its actors.
struct node_context : node_options {
  /// Each service's options, by type: `options<pmp_options>()`.
  option_set services;
  /// The deployment's other nodes (from the file's [node.NAME] sections;
  /// not an option of its own).
  std::vector<peer_spec> peers;
  std::shared_ptr<io::trace_sink> sink; ///< null: no tracing
  /// This node's directory: how a service finds the others by name. Set
  /// by start_node before any service starts (the context then stays
  /// constant). A weak address: the directory holds this context.
  caf::actor_addr directory;

  template <class T>
  const T& options() const {
    return services.get<T>();
  }
  template <class T>
  T& options() {
    return services.edit<T>();
  }
};

using node_context_ptr = std::shared_ptr<const node_context>;

} // namespace darwin
