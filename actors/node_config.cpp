/// @file
/// The node's configuration: the darwin.* options (their CAF option groups,
/// the types a deployment file must give them, the range checks) and the
/// node context built from them. See docs/running.md for the table.

#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <caf/actor_system.hpp>
#include <caf/config_value.hpp>
#include <caf/pec.hpp>
#include <caf/settings.hpp>

#include "actors/node.hpp"
#include "messages/registry.hpp"
#include "neural/memory/episodic_memory.hpp"

namespace darwin {

// -- configuration ------------------------------------------------------------

node_config::node_config() {
  darwin::add_message_types(*this);
  opt_group{custom_options_, "darwin"}
    .add(node, "node", "name of this node in traces and reports")
    .add(actors, "actors", "services this node hosts, e.g. [\"hubs\"]")
    .add(request_timeout, "request-timeout",
         "time limit of every request between actors")
    .add(max_restarts, "max-restarts",
         "restarts of one service allowed within restart-window")
    .add(restart_window, "restart-window",
         "window of the restart-intensity limit")
    .add(on_escalation, "on-escalation",
         "\"report\" (keep the node up) or \"shutdown\" (stop the node)")
    .add(trace, "trace", "record every message into this JSON-lines file");
  opt_group{custom_options_, "darwin.pmp"}
    .add(pmp_robot, "robot",
         "robot of the PMP: a name in config/robots or "
         "the path of a robot.json")
    .add(pmp_model, "model",
         "body-schema model file (default: the robot's "
         "shipped one)")
    .add(pmp_rpc_host, "rpc-host", "address of the PMP text RPC")
    .add(pmp_rpc_port, "rpc-port", "port of the PMP text RPC (0: off)")
    .add(pmp_rpc_token_file, "rpc-token-file",
         "token file (mode 600) a client must match with AUTH before the "
         "RPC executes on the robot (empty: the RPC only simulates; needed "
         "for an rpc-host other than loopback)");
  opt_group{custom_options_, "darwin.hubs"}.add(
    hubs_vocabulary, "vocabulary",
    "the hubs' vocabulary file (default: config/hubs/vocabulary.json)");
  opt_group{custom_options_, "darwin.memory"}
    .add(memory_dir, "dir",
         "the versioned memory directory (seeded when it holds no version)")
    .add(memory_initial, "initial",
         "the shipped memory (config/memory/NAME) that seeds an empty dir")
    .add(memory_recall_steps, "recall-steps",
         "Euler steps of every recall (the original: 500)")
    .add(memory_context_units, "context-units",
         "hidden context units beside the sheet (0: the original's sheet "
         "alone)")
    .add(memory_context_per_episode, "context-per-episode",
         "context units each stored episode recruits")
    .add(memory_recall_kernels, "recall-kernels",
         "the recall's inner loops: auto (the fastest this CPU has), "
         "avx512, avx2 or portable (the same recalls, at other speeds)");
  opt_group{custom_options_, "darwin.world"}
    .add(world_scene, "scene", "the simulated cell's scene (config/scenes)")
    .add(world_seed, "seed", "perturbation seed of the scene (0: none)");
  opt_group{custom_options_, "darwin.vision"}
    .add(vision_camera, "camera", "the camera file (config/cameras)")
    .add(vision_source, "source",
         "\"world\", a directory of recorded frames, "
         "tcp://HOST:PORT (a darwin controller-sim's camera), or "
         "openni[:URI or FILE.oni] (a real sensor through OpenNI2)");
  opt_group{custom_options_, "darwin.robot"}
    .add(robot_controller, "controller",
         "\"world\" (the world service) or tcp://HOST:PORT of a controller "
         "speaking the darwin-controller line protocol")
    .add(robot_token_file, "token-file",
         "the controller's token for motion control (default: "
         "$DARWIN_TOKEN_FILE or ~/.config/darwin/controller.token)");
  opt_group{custom_options_, "darwin.debug"}.add(
    debug_faults, "faults",
    "accept the console's 'fault NAME' (a service fails as if it threw): "
    "for exercising restarts and escalation, off in production");
}

namespace {

// What each darwin option must hold in an INI file.
enum class want { string, integer, boolean, timespan, string_list, group };

const std::map<std::string, want>& option_types() {
  static const std::map<std::string, want> types = {
    {"node", want::string},
    {"actors", want::string_list},
    {"request-timeout", want::timespan},
    {"max-restarts", want::integer},
    {"restart-window", want::timespan},
    {"on-escalation", want::string},
    {"trace", want::string},
    {"pmp", want::group},
    {"pmp.robot", want::string},
    {"pmp.model", want::string},
    {"pmp.rpc-host", want::string},
    {"pmp.rpc-port", want::integer},
    {"pmp.rpc-token-file", want::string},
    {"hubs", want::group},
    {"hubs.vocabulary", want::string},
    {"memory", want::group},
    {"memory.dir", want::string},
    {"memory.initial", want::string},
    {"memory.recall-steps", want::integer},
    {"memory.context-units", want::integer},
    {"memory.context-per-episode", want::integer},
    {"memory.recall-kernels", want::string},
    {"world", want::group},
    {"world.scene", want::string},
    {"world.seed", want::integer},
    {"vision", want::group},
    {"vision.camera", want::string},
    {"vision.source", want::string},
    {"robot", want::group},
    {"robot.controller", want::string},
    {"robot.token-file", want::string},
    {"debug", want::group},
    {"debug.faults", want::boolean},
  };
  return types;
}

bool holds(const caf::config_value& v, want w) {
  switch (w) {
  case want::string:
    return caf::holds_alternative<std::string>(v);
  case want::boolean:
    return caf::holds_alternative<bool>(v);
  case want::integer: // every darwin count, port, seed is >= 0
    return caf::holds_alternative<int64_t>(v) && caf::get<int64_t>(v) >= 0;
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

const char* describe(want w) {
  switch (w) {
  case want::string:
    return "a quoted string";
  case want::integer:
    return "a whole number >= 0";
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
      auto i = option_types().find(key);
      if (i == option_types().end()) {
        msg = "deployment file '" + path + "': unknown option darwin." + key;
        return;
      }
      if (!holds(kv.second, i->second)) {
        msg = "deployment file '" + path + "': darwin." + key + " = "
              + caf::to_string(kv.second) + " is not " + describe(i->second);
        return;
      }
      if (i->second == want::group)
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
  auto i = key.rfind("darwin.", 0) == 0 ? option_types().find(key.substr(7))
                                        : option_types().end();
  return "node option " + name + ": '" + value + "' is not "
         + (i != option_types().end() ? describe(i->second) : "a valid value")
         + " (" + caf::to_string(code) + ")";
}

} // namespace

std::string load_config(node_config& cfg, std::vector<std::string> args,
                        const std::string& deployment) {
  if (!deployment.empty()) {
    std::ifstream probe{deployment};
    if (!probe)
      return "cannot open deployment file '" + deployment + "'";
    if (auto msg = check_file_types(deployment); !msg.empty())
      return msg;
  }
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
    args.insert(args.begin(), from_file.begin(), from_file.end());
  }
  // CAF takes a boolean option as a bare flag: accept NAME=true/false too.
  for (auto it = args.begin(); it != args.end();) {
    const auto eq = it->find('=');
    const auto key = it->substr(0, eq);
    auto t = key.rfind("--darwin.", 0) == 0 ? option_types().find(key.substr(9))
                                            : option_types().end();
    if (t != option_types().end() && t->second == want::boolean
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
  if (cfg.node.empty())
    return "darwin.node must not be empty";
  if (cfg.request_timeout <= caf::timespan{0})
    return "darwin.request-timeout must be positive";
  if (cfg.max_restarts == 0)
    return "darwin.max-restarts must be at least 1";
  if (cfg.restart_window <= caf::timespan{0})
    return "darwin.restart-window must be positive";
  if (cfg.pmp_rpc_port > 65535)
    return "darwin.pmp.rpc-port must be a TCP port (0-65535)";
  if (cfg.memory_recall_steps < 1 || cfg.memory_recall_steps > 100000)
    return "darwin.memory.recall-steps must be 1-100000";
  if (cfg.memory_context_units > 20000)
    return "darwin.memory.context-units must be 0-20000";
  if (cfg.memory_context_per_episode > cfg.memory_context_units
      || (cfg.memory_context_units > 0 && cfg.memory_context_per_episode == 0))
    return "darwin.memory.context-per-episode must be 1 to "
           "darwin.memory.context-units (0 when there are none)";
  if (cfg.memory_dir.empty())
    return "darwin.memory.dir must not be empty";
  if (cfg.memory_recall_kernels != "auto") {
    try {
      if (!neural::memory::has_recall_kernels(
            neural::memory::recall_kernels_named(cfg.memory_recall_kernels)))
        return "darwin.memory.recall-kernels " + cfg.memory_recall_kernels
               + " are not available in this build on this CPU (best: "
               + neural::memory::to_string(
                 neural::memory::best_recall_kernels())
               + ")";
    } catch (const std::invalid_argument& e) {
      return std::string("darwin.memory.recall-kernels: ") + e.what();
    }
  }
  if (cfg.on_escalation != "report" && cfg.on_escalation != "shutdown")
    return "darwin.on-escalation must be \"report\" or \"shutdown\", not \""
           + cfg.on_escalation + "\"";
  if (cfg.actors.empty())
    return "darwin.actors names no service: the node would run nothing "
           "(e.g. actors=[\"hubs\", \"memory\"])";
  for (std::size_t i = 0; i < cfg.actors.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (cfg.actors[i] == cfg.actors[k])
        return "darwin.actors names service '" + cfg.actors[i]
               + "' twice: each service runs once per node";
  for (auto& name : cfg.actors)
    if (builtin_services().count(name) == 0) {
      std::string known;
      for (auto& kv : builtin_services())
        known += (known.empty() ? "" : ", ") + kv.first;
      return "darwin.actors names unknown service '" + name
             + "' (this build offers: " + known + ")";
    }
  return {};
}

node_context_ptr make_context(const node_config& cfg) {
  auto ctx = std::make_shared<node_context>();
  ctx->node = cfg.node;
  ctx->request_timeout = cfg.request_timeout;
  ctx->max_restarts = static_cast<uint32_t>(cfg.max_restarts);
  ctx->restart_window = cfg.restart_window;
  ctx->shutdown_on_escalation = cfg.on_escalation == "shutdown";
  ctx->pmp_robot = cfg.pmp_robot;
  ctx->pmp_model = cfg.pmp_model;
  ctx->pmp_rpc_host = cfg.pmp_rpc_host;
  ctx->pmp_rpc_port = static_cast<uint16_t>(cfg.pmp_rpc_port);
  ctx->hubs_vocabulary = cfg.hubs_vocabulary;
  ctx->world_scene = cfg.world_scene;
  ctx->world_seed = static_cast<uint32_t>(cfg.world_seed);
  ctx->vision_camera = cfg.vision_camera;
  ctx->vision_source = cfg.vision_source;
  ctx->robot_controller = cfg.robot_controller;
  ctx->robot_token_file = cfg.robot_token_file;
  ctx->debug_faults = cfg.debug_faults;
  ctx->pmp_rpc_token_file = cfg.pmp_rpc_token_file;
  ctx->memory_dir = cfg.memory_dir;
  ctx->memory_initial = cfg.memory_initial;
  ctx->memory_recall_steps = static_cast<uint32_t>(cfg.memory_recall_steps);
  ctx->memory_context_units = static_cast<uint32_t>(cfg.memory_context_units);
  ctx->memory_context_per_episode =
    static_cast<uint32_t>(cfg.memory_context_per_episode);
  ctx->memory_recall_kernels = cfg.memory_recall_kernels;
  if (!cfg.trace.empty())
    ctx->sink = std::make_shared<io::trace_sink>(cfg.trace, cfg.node);
  return ctx;
}

} // namespace darwin
