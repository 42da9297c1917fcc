/// @file
/// The node's configuration: the darwin.* options (their CAF option groups,
/// the types a deployment file must give them, the range checks) and the
/// node context built from them. See docs/running.md for the table.

#include <algorithm>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <caf/actor_system.hpp>
#include <caf/config_value.hpp>
#include <caf/pec.hpp>
#include <caf/settings.hpp>

#include "actors/deployment.hpp"
#include "actors/node.hpp"
#include "io/log/log.hpp"
#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"
#include "io/world/world.hpp"
#include "messages/registry.hpp"
#include "neural/memory/episodic_memory.hpp"

namespace darwin {

namespace {

// What each darwin option must hold in an INI file.
enum class want { string, integer, boolean, timespan, string_list, group };

template <class T>
constexpr want kind_of_type() {
  if constexpr (std::is_same_v<T, bool>)
    return want::boolean;
  else if constexpr (std::is_integral_v<T>)
    return want::integer;
  else if constexpr (std::is_same_v<T, caf::timespan>)
    return want::timespan;
  else if constexpr (std::is_same_v<T, std::vector<std::string>>)
    return want::string_list;
  else
    return want::string;
}

/// An integer option's range (every darwin count, port and seed is >= 0).
struct range {
  int64_t min = 0, max = std::numeric_limits<int64_t>::max();
};

/// One option as the table knows it.
struct option_entry {
  want kind = want::string;
  range limits;
};

// Visits every option once: `f(field, "group.name" or "name", help[, range])`.
// This is the one list of the node's options; a new option is a field of
// node_context and a line here (and a row in docs/running.md, which a test
// checks).
template <class F>
void each_option(node_context& c, F&& f) {
  f(c.node, "node", "name of this node in traces and reports");
  f(c.actors, "actors", "services this node hosts, e.g. [\"hubs\"]");
  f(c.detached, "detached",
    "services that run on a thread of their own: their blocking work "
    "(solves, file syncs, sockets) leaves the shared scheduler threads to "
    "the others, e.g. [\"pmp\", \"memory\"]");
  f(c.request_timeout, "request-timeout",
    "time limit of every request between actors");
  f(c.max_restarts, "max-restarts",
    "restarts of one service allowed within restart-window", range{1});
  f(c.restart_window, "restart-window",
    "window of the restart-intensity limit");
  f(c.on_escalation, "on-escalation",
    "\"report\" (keep the node up) or \"shutdown\" (stop the node)");
  f(c.trace, "trace", "record every message into this JSON-lines file");
  f(c.trace_content, "trace-content",
    "record each message's content (cut to 164 characters) too; false "
    "records type, ids and times only, the cheaper record");
  f(c.net_host, "net.host",
    "address where this node listens for its peers (a deployment's "
    "[node.NAME] host)");
  f(c.net_port, "net.port",
    "port where this node listens for its peers (0: none)", range{0, 65535});
  f(c.net_heartbeat, "net.heartbeat",
    "interval of the heartbeats between nodes (the same on every node)");
  f(c.net_connection_timeout, "net.connection-timeout",
    "a peer silent this long is lost (a few heartbeats)");
  f(c.net_tls_dir, "net.tls-dir",
    "the deployment's certificates ('darwin certs'): ca.pem and NODE.pem, "
    "NODE.key of this node; links to peers use TLS, both sides "
    "authenticated (\"\": plain TCP, loopback only)");
  f(c.net_allow_plain_remote, "net.allow-plain-remote",
    "listen or dial beyond loopback without TLS (anyone on the network "
    "could join)");
  f(c.net_peer_wait, "net.peer-wait",
    "how long 'darwin run' waits for its peers before its console input");
  f(c.pmp_robot, "pmp.robot",
    "robot of the PMP: a name in config/robots or the path of a robot.json");
  f(c.pmp_model, "pmp.model",
    "body-schema model file (default: the robot's shipped one)");
  f(c.pmp_rpc_host, "pmp.rpc-host", "address of the PMP text RPC");
  f(c.pmp_rpc_port, "pmp.rpc-port", "port of the PMP text RPC (0: off)",
    range{0, 65535});
  f(c.pmp_rpc_token_file, "pmp.rpc-token-file",
    "token file (mode 600) a client must match with AUTH before the RPC "
    "executes on the robot (empty: the RPC only simulates; needed for an "
    "rpc-host other than loopback)");
  f(c.console_host, "console.host", "address of the remote console");
  f(c.console_port, "console.port",
    "port of the remote console, 'darwin console --connect' (0: off)",
    range{0, 65535});
  f(c.console_token_file, "console.token-file",
    "token file (mode 600) a remote console must send with AUTH first "
    "(needed for a console.host other than loopback)");
  f(c.hubs_vocabulary, "hubs.vocabulary",
    "the hubs' vocabulary file (default: config/hubs/vocabulary.json)");
  f(c.memory_dir, "memory.dir",
    "the versioned memory directory (seeded when it holds no version)");
  f(c.memory_initial, "memory.initial",
    "the shipped memory (config/memory/NAME) that seeds an empty dir");
  f(c.memory_recall_steps, "memory.recall-steps",
    "Euler steps of every recall (the original: 500)", range{1, 100000});
  f(c.memory_context_units, "memory.context-units",
    "hidden context units beside the sheet (0: the original's sheet alone)",
    range{0, 20000});
  f(c.memory_context_per_episode, "memory.context-per-episode",
    "context units each stored episode recruits", range{0, 20000});
  f(c.memory_recall_kernels, "memory.recall-kernels",
    "the recall's inner loops: auto (the fastest this CPU has), avx512, "
    "avx2 or portable (the same recalls, at other speeds)");
  f(c.memory_recall_threads, "memory.recall-threads",
    "threads of a plan request's recalls (0: one per core)", range{0, 256});
  f(c.world_scene, "world.scene", "the simulated cell's scene (config/scenes)");
  f(c.world_seed, "world.seed", "perturbation seed of the scene (0: none)",
    range{0, std::numeric_limits<uint32_t>::max()});
  f(c.world_missing, "world.missing",
    "objects of the scene taken out when the cell opens (a fault)");
  f(c.world_out_of_reach, "world.out-of-reach",
    "objects of the scene moved just beyond the task workspace when the "
    "cell opens (a fault a push mends), seeded");
  f(c.world_grasp_slip_percent, "world.grasp-slip-percent",
    "the share of grasps that slip out of the fingers (a fault), seeded",
    range{0, 100});
  f(c.world_fault_seed, "world.fault-seed", "the seed of the cell's faults",
    range{0, std::numeric_limits<uint32_t>::max()});
  f(c.vision_camera, "vision.camera", "the camera file (config/cameras)");
  f(c.vision_source, "vision.source",
    "\"world\", a directory of recorded frames, tcp://HOST:PORT (a darwin "
    "controller-sim's camera), or openni[:URI or FILE.oni] (a real sensor "
    "through OpenNI2)");
  f(c.robot_controller, "robot.controller",
    "\"world\" (the world service) or tcp://HOST:PORT of a controller "
    "speaking the darwin-controller line protocol");
  f(c.robot_token_file, "robot.token-file",
    "the controller's token for motion control (default: "
    "$DARWIN_TOKEN_FILE or ~/.config/darwin/controller.token)");
  f(c.observer_goal_timeout, "observer.goal-timeout",
    "how long one user goal may take before it fails");
  f(c.observer_max_resumes, "observer.max-resumes",
    "steps run again after a lost service, per goal", range{0, 100});
  f(c.observer_explore, "observer.explore",
    "when memory has no plan after a failed step: \"help\" (ask the user: "
    "1 the scene is fixed, 0 give up), \"quit\" (fail the goal), "
    "\"propose\" (try the body->action map's actions, then help) or "
    "\"random\" (a seeded choice among quit, help and the proposals)");
  f(c.observer_explore_seed, "observer.explore-seed",
    "the seed of the \"random\" exploration's choices");
  f(c.observer_answer_timeout, "observer.answer-timeout",
    "how long the observer waits for the user's answer before it gives up");
  f(c.observer_learn, "observer.learn",
    "a goal done after exploring is stored in memory as a new episode");
  f(c.observer_store_failures, "observer.store-failures",
    "a failed goal's trace is stored too (with the highest energy)");
  f(c.observer_ask_reward, "observer.ask-reward",
    "before storing what a goal learnt, ask the user for its reward (0-41, "
    "- keeps the self-reward)");
  f(c.debug_faults, "debug.faults",
    "accept the console's 'fault NAME' (a service fails as if it threw): "
    "for exercising restarts and escalation, off in production");
  f(c.debug_kill_after_store, "debug.kill-after-store",
    "the process kills itself (SIGKILL) once memory has persisted a new "
    "episode and before it acknowledges it: the worst moment to lose a "
    "memory node, for the tests of retried stores; off in production");
}

/// Every option's kind and range by key ("pmp.rpc-port"), and the groups.
const std::map<std::string, option_entry>& option_table() {
  static const std::map<std::string, option_entry> table = [] {
    std::map<std::string, option_entry> t;
    node_context probe;
    each_option(probe,
                [&](auto& field, const char* key, const char*, range r = {}) {
                  using T = std::decay_t<decltype(field)>;
                  option_entry e;
                  e.kind = kind_of_type<T>();
                  e.limits = r;
                  std::string k = key;
                  if (auto dot = k.find('.'); dot != std::string::npos)
                    t[k.substr(0, dot)].kind = want::group;
                  t[k] = std::move(e);
                });
    return t;
  }();
  return table;
}

} // namespace

node_config::node_config() {
  darwin::add_message_types(*this);
  each_option(
    values, [this](auto& field, const char* key, const char* help, range = {}) {
      std::string k = key;
      auto dot = k.rfind('.');
      auto group = dot == std::string::npos ? std::string{"darwin"}
                                            : "darwin." + k.substr(0, dot);
      auto name = dot == std::string::npos ? k : k.substr(dot + 1);
      opt_group{custom_options_, group}.add(field, name, help);
    });
}

namespace {

bool holds(const caf::config_value& v, const option_entry& o) {
  switch (o.kind) {
  case want::string:
    return caf::holds_alternative<std::string>(v);
  case want::boolean:
    return caf::holds_alternative<bool>(v);
  case want::integer:
    return caf::holds_alternative<int64_t>(v)
           && caf::get<int64_t>(v) >= o.limits.min
           && caf::get<int64_t>(v) <= o.limits.max;
  case want::timespan:
    return caf::holds_alternative<caf::timespan>(v);
  case want::group:
    return caf::holds_alternative<caf::settings>(v);
  case want::string_list: {
    if (!caf::holds_alternative<caf::config_value::list>(v))
      return false;
    for (auto& x : caf::get<caf::config_value::list>(v))
      if (!caf::holds_alternative<std::string>(x))
        return false;
    return true;
  }
  }
  return false;
}

std::string describe(const option_entry& o) {
  switch (o.kind) {
  case want::string:
    return "a quoted string";
  case want::integer:
    if (o.limits.max == std::numeric_limits<int64_t>::max())
      return "a whole number >= " + std::to_string(o.limits.min);
    return "a whole number from " + std::to_string(o.limits.min) + " to "
           + std::to_string(o.limits.max);
  case want::boolean:
    return "true or false";
  case want::timespan:
    return "a duration such as 5s or 250ms";
  case want::string_list:
    return "a list of quoted names, e.g. [\"hubs\"]";
  case want::group:
    return "a section such as [darwin.pmp]";
  }
  return "?";
}

// CAF drops a value of the wrong type without a word: read the file raw and
// check each darwin option ourselves.
std::string check_file_types(const std::string& path) {
  auto raw = caf::actor_system_config::parse_config_file(path.c_str());
  if (!raw)
    return "cannot parse deployment file '" + path
           + "': " + caf::to_string(raw.error());
  auto group = raw->find("darwin");
  if (group == raw->end())
    return "deployment file '" + path + "' has no [darwin] section";
  if (!caf::holds_alternative<caf::settings>(group->second))
    return "deployment file '" + path + "': 'darwin' is not a section";
  std::string msg;
  std::function<void(const caf::settings&, const std::string&)> check;
  check = [&](const caf::settings& xs, const std::string& prefix) {
    for (auto& kv : xs) {
      if (!msg.empty())
        return;
      auto key = prefix + kv.first;
      auto i = option_table().find(key);
      if (i == option_table().end()) {
        msg = "deployment file '" + path + "': unknown option darwin." + key;
        return;
      }
      if (!holds(kv.second, i->second)) {
        msg = "deployment file '" + path + "': darwin." + key + " = "
              + caf::to_string(kv.second) + " is not " + describe(i->second);
        return;
      }
      if (i->second.kind == want::group)
        check(caf::get<caf::settings>(kv.second), key + ".");
    }
  };
  check(caf::get<caf::settings>(group->second), "");
  return msg;
}

/// CAF's parser errors ("parser_error(not_an_option, ...)") as a user
/// would say them, naming the option and what is wrong with its value.
std::string describe_parse_error(const caf::error& err) {
  const auto text = caf::to_string(err);
  if (err.category() != caf::atom("parser"))
    return "invalid configuration: " + darwin::describe(err);
  std::string arg;
  const std::string tag = "\"argument\" = \"";
  if (auto at = text.find(tag); at != std::string::npos) {
    auto from = at + tag.size();
    arg = text.substr(from, text.find('"', from) - from);
  }
  const auto eq = arg.find('=');
  const auto name = arg.substr(0, eq);
  const auto value = eq == std::string::npos ? "" : arg.substr(eq + 1);
  const auto code = static_cast<caf::pec>(err.code());
  if (code == caf::pec::not_an_option)
    return "unknown node option '" + name
           + "' ('darwin run --long-help' lists them)";
  if (arg.empty())
    return "invalid configuration: " + caf::to_string(code);
  auto key = name.rfind("--", 0) == 0 ? name.substr(2) : name;
  auto i = key.rfind("darwin.", 0) == 0 ? option_table().find(key.substr(7))
                                        : option_table().end();
  return "node option " + name + ": '" + value + "' is not "
         + (i != option_table().end() ? describe(i->second) : "a valid value")
         + " (" + caf::to_string(code) + ")";
}

} // namespace

namespace {

// A node whose cell services would drive another robot than its PMP's
// uses the PMP robot's own cell (robot.json "cell"): `--darwin.pmp.robot=
// icub` alone runs the iCub at its table. Returns why it cannot.
std::string choose_cell(node_context& v) {
  static const char* cell_services[] = {"world", "vision", "robot_io",
                                        "grasp", "align",  "observer"};
  bool cell = false;
  for (auto* s : cell_services)
    cell =
      cell || std::find(v.actors.begin(), v.actors.end(), s) != v.actors.end();
  if (!cell
      || std::find(v.actors.begin(), v.actors.end(), "pmp") == v.actors.end())
    return {};
  try {
    const auto robot = io::load_robot(v.pmp_robot);
    const auto scene_robot = io::scene_robot(v.world_scene);
    if (scene_robot == robot.name) {
      // The same name must be the same arm: robot_io drives the cell's
      // robot with the joints the PMP plans for.
      const auto cell = io::load_robot(scene_robot);
      return io::arm_difference(robot, v.pmp_robot, cell);
    }
    if (robot.cell_scene.empty())
      return "the scene " + v.world_scene + " has the " + scene_robot
             + " but the PMP drives the " + robot.name + ", whose robot.json "
             + "names no cell: choose a scene for it (--darwin.world.scene)";
    if (io::scene_robot(robot.cell_scene) != robot.name)
      return robot.name + "'s robot.json names the cell " + robot.cell_scene
             + ", whose robot is not the " + robot.name;
    log::info(
      "the PMP drives the " + robot.name + ": the cell is its own, "
      + robot.cell_scene
      + (robot.cell_camera.empty() ? "" : " (camera " + robot.cell_camera + ")")
      + ", not " + v.world_scene);
    v.world_scene = robot.cell_scene;
    if (!robot.cell_camera.empty())
      v.vision_camera = robot.cell_camera;
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

} // namespace

std::string load_config(node_config& cfg, std::vector<std::string> args,
                        const std::string& deployment,
                        const std::string& node_name) {
  std::vector<deployment_node> nodes;
  if (!deployment.empty()) {
    std::ifstream probe{deployment};
    if (!probe)
      return "cannot open deployment file '" + deployment + "'";
    if (auto msg = check_file_types(deployment); !msg.empty())
      return msg;
    try {
      nodes = read_deployment_nodes(deployment);
      if (!nodes.empty() && node_name.empty()) {
        std::string names;
        for (const auto& n : nodes)
          names += (names.empty() ? "" : ", ") + n.name;
        return "deployment file '" + deployment + "' describes "
               + std::to_string(nodes.size()) + " nodes (" + names
               + "): run one with --node NAME, or all with 'darwin launch "
                 "--deployment "
               + deployment + "'";
      }
      if (!nodes.empty())
        find_node(nodes, node_name, deployment);
    } catch (const std::exception& e) {
      return e.what();
    }
  }
  if (nodes.empty() && !node_name.empty())
    return deployment.empty()
             ? "--node " + node_name + " needs --deployment FILE"
             : "deployment file '" + deployment
                 + "' describes one node: --node is for a file with "
                   "[node.NAME] sections";
  if (!deployment.empty()) {
    // CAF 0.17.6 reads [darwin] from the file but silently skips nested
    // sections such as [darwin.pmp] (measured: the values never arrive).
    // Hand their values to the parser as command-line options placed before
    // the user's own, so that the command line still wins.
    auto raw = caf::actor_system_config::parse_config_file(deployment.c_str());
    std::vector<std::string> from_file;
    if (raw)
      if (auto d = raw->find("darwin");
          d != raw->end() && caf::holds_alternative<caf::settings>(d->second))
        for (auto& [group, xs] : caf::get<caf::settings>(d->second))
          if (caf::holds_alternative<caf::settings>(xs))
            for (auto& [key, v] : caf::get<caf::settings>(xs)) {
              auto text = caf::holds_alternative<std::string>(v)
                            ? caf::get<std::string>(v)
                            : caf::to_string(v);
              from_file.push_back("--darwin." + group + "." + key + "=" + text);
            }
    const auto own = node_arguments(nodes, node_name);
    from_file.insert(from_file.end(), own.begin(), own.end());
    args.insert(args.begin(), from_file.begin(), from_file.end());
  }
  // CAF takes a boolean option as a bare flag: accept NAME=true/false too.
  for (auto it = args.begin(); it != args.end();) {
    const auto eq = it->find('=');
    const auto key = it->substr(0, eq);
    auto t = key.rfind("--darwin.", 0) == 0 ? option_table().find(key.substr(9))
                                            : option_table().end();
    if (t != option_table().end() && t->second.kind == want::boolean
        && eq != std::string::npos) {
      const auto value = it->substr(eq + 1);
      if (value == "true") {
        *it = key;
      } else if (value == "false") {
        it = args.erase(it);
        continue;
      }
    }
    ++it;
  }
  auto err = deployment.empty()
               ? cfg.parse(std::move(args))
               : cfg.parse(std::move(args), deployment.c_str());
  if (err)
    return describe_parse_error(err);
  if (cfg.cli_helptext_printed)
    return "help";
  if (!cfg.remainder.empty())
    return "unexpected argument '" + cfg.remainder.front() + "'";
  // Every integer within its range, every duration positive (the table).
  std::string bad;
  each_option(cfg.values, [&bad](auto& field, const char* key, const char*,
                                 range r = {}) {
    using T = std::decay_t<decltype(field)>;
    if (!bad.empty())
      return;
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      const auto v = static_cast<int64_t>(field);
      if (v < r.min || v > r.max)
        bad = std::string("darwin.") + key + " must be "
              + (r.max == std::numeric_limits<int64_t>::max()
                   ? "at least " + std::to_string(r.min)
                   : std::to_string(r.min) + "-" + std::to_string(r.max))
              + ", not " + std::to_string(v);
    } else if constexpr (std::is_same_v<T, caf::timespan>) {
      if (field <= caf::timespan{0})
        bad = std::string("darwin.") + key + " must be positive";
    }
  });
  if (!bad.empty())
    return bad;
  auto& v = cfg.values;
  if (v.node.empty())
    return "darwin.node must not be empty";
  if (!nodes.empty()) {
    if (v.node != node_name)
      return "--darwin.node=" + v.node + " contradicts --node " + node_name
             + ": a node of a deployment has its section's name";
    v.peers = node_peers(nodes, node_name);
  }
  if (auto msg = configure_links(cfg); !msg.empty())
    return msg;
  if (v.memory_context_per_episode > v.memory_context_units
      || (v.memory_context_units > 0 && v.memory_context_per_episode == 0))
    return "darwin.memory.context-per-episode must be 1 to "
           "darwin.memory.context-units (0 when there are none)";
  if (v.memory_dir.empty())
    return "darwin.memory.dir must not be empty";
  if (v.memory_recall_kernels != "auto") {
    try {
      if (!neural::memory::has_recall_kernels(
            neural::memory::recall_kernels_named(v.memory_recall_kernels)))
        return "darwin.memory.recall-kernels " + v.memory_recall_kernels
               + " are not available in this build on this CPU (best: "
               + neural::memory::to_string(
                 neural::memory::best_recall_kernels())
               + ")";
    } catch (const std::invalid_argument& e) {
      return std::string("darwin.memory.recall-kernels: ") + e.what();
    }
  }
  if (v.observer_explore != "help" && v.observer_explore != "quit"
      && v.observer_explore != "propose" && v.observer_explore != "random")
    return "darwin.observer.explore must be \"help\", \"quit\", "
           "\"propose\" or \"random\", not \""
           + v.observer_explore + "\"";
  if (v.on_escalation != "report" && v.on_escalation != "shutdown")
    return "darwin.on-escalation must be \"report\" or \"shutdown\", not \""
           + v.on_escalation + "\"";
  if (v.actors.empty())
    return "darwin.actors names no service: the node would run nothing "
           "(e.g. actors=[\"hubs\", \"memory\"])";
  for (std::size_t i = 0; i < v.actors.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (v.actors[i] == v.actors[k])
        return "darwin.actors names service '" + v.actors[i]
               + "' twice: each service runs once per node";
  for (auto& name : v.detached)
    if (builtin_services().count(name) == 0)
      return "darwin.detached names unknown service '" + name + "'";
  for (auto& name : v.actors)
    if (builtin_services().count(name) == 0) {
      std::string known;
      for (auto& kv : builtin_services())
        known += (known.empty() ? "" : ", ") + kv.first;
      return "darwin.actors names unknown service '" + name
             + "' (this build offers: " + known + ")";
    }
  return choose_cell(v);
}

std::vector<std::string> node_option_keys() {
  std::vector<std::string> keys;
  node_context probe;
  each_option(probe, [&keys](auto&, const char* key, const char*, range = {}) {
    keys.emplace_back(key);
  });
  return keys;
}

node_context_ptr make_context(const node_config& cfg) {
  auto ctx = std::make_shared<node_context>(cfg.values);
  ctx->shutdown_on_escalation = ctx->on_escalation == "shutdown";
  ctx->directory = std::make_shared<caf::actor_addr>(); // this node's own
  if (!ctx->trace.empty())
    ctx->sink = std::make_shared<io::trace_sink>(ctx->trace, ctx->node);
  return ctx;
}

} // namespace darwin
