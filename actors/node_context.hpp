#pragma once
/// @file
/// What every actor of a node shares: its name, the configured timeouts and
/// restart limits, and the trace sink (null when tracing is off).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <caf/actor.hpp>
#include <caf/actor_addr.hpp>
#include <caf/timespan.hpp>

#include "io/trace/trace_sink.hpp"
#include "neural/memory/defaults.hpp"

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

/// Node-wide settings: every darwin.* option, validated once at start-up.
/// Each option is a field here with its default, and one line of the
/// option table in actors/node_config.cpp (its key, help and range).
struct node_context {
  std::string node = "local";
  std::vector<std::string> actors; ///< the services this node hosts
  /// Services that run on a thread of their own (their blocking work then
  /// leaves the node's shared scheduler threads to the others).
  std::vector<std::string> detached;
  std::string on_escalation = "report"; ///< or "shutdown"
  std::string trace; ///< JSON-lines file of every message ("": off)
  /// Each traced message's content too (the costly part of a record).
  bool trace_content = true;
  caf::timespan request_timeout = std::chrono::seconds(5);
  uint32_t max_restarts = 5; ///< within the window
  caf::timespan restart_window = std::chrono::seconds(10);
  bool shutdown_on_escalation = false;
  std::shared_ptr<io::trace_sink> sink; ///< null: no tracing
  /// This node's directory, set by start_node once it runs: how a service
  /// finds the others by name. A weak address: the directory holds this
  /// context, so a strong handle here would keep both alive forever.
  std::shared_ptr<caf::actor_addr> directory =
    std::make_shared<caf::actor_addr>();
  // Group darwin.net: this node among the nodes of a deployment.
  std::string net_host = "127.0.0.1"; ///< where peers reach this node
  uint16_t net_port = 0;              ///< 0: peers cannot reach it
  /// CAF's heartbeats between nodes, and how long a silent peer may stay
  /// silent before it counts as lost (the same on every node).
  caf::timespan net_heartbeat = std::chrono::milliseconds(500);
  caf::timespan net_connection_timeout = std::chrono::seconds(2);
  /// The deployment's certificates (`darwin certs`): DIR/ca.pem, and
  /// DIR/NODE.pem and DIR/NODE.key of this node. "": links are plain TCP.
  std::string net_tls_dir;
  /// Links use TLS: net_tls_dir is set.
  bool tls() const { return !net_tls_dir.empty(); }
  /// Listening or dialing beyond loopback without TLS.
  bool net_allow_plain_remote = false;
  /// How long `darwin run` waits for its peers before its console input.
  caf::timespan net_peer_wait = std::chrono::seconds(15);
  /// The deployment's other nodes (from the file's [node.NAME] sections;
  /// not an option of its own).
  std::vector<peer_spec> peers;
  // Service options (group darwin.pmp).
  std::string pmp_robot = "icub"; ///< name or robot.json path
  std::string pmp_model;          ///< "": the robot's shipped model
  std::string pmp_rpc_host = "127.0.0.1";
  uint16_t pmp_rpc_port = 0; ///< 0: no text RPC
  /// The token the RPC asks before it executes on the robot (AUTH); empty:
  /// the RPC only simulates.
  std::string pmp_rpc_token_file;
  // Group darwin.console: the remote console (`darwin console --connect`).
  std::string console_host = "127.0.0.1";
  uint16_t console_port = 0; ///< 0: no remote console
  /// The token a remote console sends first (AUTH); needed for a host
  /// other than loopback.
  std::string console_token_file;
  // Group darwin.hubs.
  std::string hubs_vocabulary; ///< "": config/hubs/vocabulary.json
  // Group darwin.memory.
  std::string memory_dir = "darwin-memory";  ///< the versioned directory
  std::string memory_initial = "reach_only"; ///< config/memory/NAME seed
  uint32_t memory_recall_steps =
    neural::memory::default_recall_steps; ///< K of the recall dynamics
  uint32_t memory_context_units =
    neural::memory::default_context_units; ///< 0: the sheet alone
  uint32_t memory_context_per_episode =
    neural::memory::default_context_per_episode; ///< context code size
  /// The recall's inner loops: "auto" (the fastest this CPU has), or
  /// "avx512", "avx2", "portable" (checked at start-up).
  std::string memory_recall_kernels = "auto";
  /// Threads of a plan request's recalls (0: one per core).
  uint32_t memory_recall_threads = 0;
  // Groups darwin.world and darwin.vision.
  std::string world_scene = "fuse_box"; ///< config/scenes/NAME or a path
  uint32_t world_seed = 0;              ///< perturbation seed (0: none)
  /// Faults of the simulated cell (io::world::faults): objects taken out
  /// when the cell opens, the share of grasps that slip, their seed.
  std::vector<std::string> world_missing;
  std::vector<std::string> world_out_of_reach;
  uint32_t world_grasp_slip_percent = 0;
  uint32_t world_fault_seed = 1;
  std::string vision_camera = "carmine"; ///< config/cameras/NAME or a path
  /// "world" (frames from the world service) or a directory of recorded
  /// frames (BOP-like), read in turn.
  std::string vision_source = "world";
  // Group darwin.robot: "world" or tcp://HOST:PORT of a controller.
  std::string robot_controller = "world";
  /// The controller's token (motion control); empty: io::default_token_path.
  std::string robot_token_file;
  // Group darwin.observer.
  /// How long one user goal may take, from its words to done or failed.
  caf::timespan observer_goal_timeout = std::chrono::seconds(300);
  /// Steps run again after a lost (crashed, restarted, timed-out) service,
  /// per goal.
  uint32_t observer_max_resumes = 2;
  /// "help" (ask the user when memory has no plan after a failure),
  /// "quit", "propose" (the body->action map's actions, then help) or
  /// "random" (a seeded choice among quit, help and the proposals).
  std::string observer_explore = "help";
  /// "random" exploration: the seed of its choices.
  uint32_t observer_explore_seed = 1;
  caf::timespan observer_answer_timeout = std::chrono::seconds(120);
  /// A goal done after exploring becomes an episode (Mergence).
  bool observer_learn = true;
  /// A failed goal's trace becomes one too.
  bool observer_store_failures = false;
  /// Before storing what a goal learnt, the user is asked for its reward.
  bool observer_ask_reward = false;
  /// darwin.debug.faults: the console's `fault NAME` is accepted.
  bool debug_faults = false;
  /// darwin.debug.kill-after-store: the process kills itself (SIGKILL)
  /// once memory has persisted a new episode, before it acknowledges it.
  bool debug_kill_after_store = false;
};

using node_context_ptr = std::shared_ptr<const node_context>;

} // namespace darwin
