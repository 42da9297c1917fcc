/// @file
/// The node's configuration: the darwin.* options of every option block
/// (actors/services.cpp lists them; each is declared in its service's
/// header), registered as CAF option groups, checked (types in deployment
/// files, ranges, choices, each block's own rules) and handed to the node
/// context. docs/running.md's table is written from the same blocks.

#include <algorithm>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <caf/actor_system.hpp>
#include <caf/config_value.hpp>
#include <caf/defaults.hpp>
#include <caf/pec.hpp>
#include <caf/settings.hpp>

#include "actors/config_file_internal.hpp"
#include "actors/deployment.hpp"
#include "actors/node.hpp"
#include "actors/option_table.hpp"
#include "actors/pmp.hpp"
#include "actors/world.hpp"
#include "io/log/log.hpp"
#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"
#include "io/world/world.hpp"
#include "messages/registry.hpp"

namespace darwin {

using namespace config_detail;

namespace {

/// "pmp.rpc-port" -> ("darwin.pmp", "rpc-port").
std::pair<std::string, std::string> group_and_name(const std::string& key) {
  auto dot = key.rfind('.');
  if (dot == std::string::npos)
    return {"darwin", key};
  return {"darwin." + key.substr(0, dot), key.substr(dot + 1)};
}

} // namespace

/// Registers every option of a block with CAF.
class option_registrar : public option_visitor {
public:
  option_registrar(node_config& cfg, caf::config_option_set& set)
    : cfg_(cfg)
    , set_(set) {}
  void visit(std::string& x, const option_meta& m) override { add(x, m); }
  void visit(bool& x, const option_meta& m) override { add(x, m); }
  void visit(uint16_t& x, const option_meta& m) override { add(x, m); }
  void visit(uint32_t& x, const option_meta& m) override { add(x, m); }
  void visit(option_duration& x, const option_meta& m) override { add(x, m); }
  void visit(std::vector<std::string>& x, const option_meta& m) override {
    add(x, m);
  }
  void visit(option_choice& x, const option_meta& m) override {
    node_config::choice_binding b;
    b.key = m.key;
    b.text = std::make_shared<std::string>(x.names.at(x.current));
    b.names = x.names;
    b.set = x.set;
    std::string help = m.help + " (";
    for (std::size_t k = 0; k < x.names.size(); ++k)
      help += (k ? ", " : "") + x.names[k];
    add(*b.text, option_meta{m.key, help + ")"});
    cfg_.choices_.push_back(std::move(b));
  }

private:
  template <class T>
  void add(T& field, const option_meta& m) {
    auto [group, name] = group_and_name(m.key);
    caf::actor_system_config::opt_group{set_, group.c_str()}.add(
      field, name.c_str(), m.help.c_str());
  }
  node_config& cfg_;
  caf::config_option_set& set_;
};

node_config::node_config() {
  darwin::add_message_types(*this);
  tune_for_latency(*this);
  option_registrar reg{*this, custom_options_};
  for (const auto& b : node_option_blocks())
    b.visit(storage_of(values, b), reg);
}

std::string node_config::apply_choices() {
  for (auto& b : choices_) {
    auto i = std::find(b.names.begin(), b.names.end(), *b.text);
    if (i == b.names.end()) {
      std::string names;
      for (const auto& n : b.names)
        names += (names.empty() ? "" : ", ") + n;
      return "darwin." + b.key + " must be one of " + names + ", not \""
             + *b.text + "\"";
    }
    b.set(static_cast<std::size_t>(i - b.names.begin()));
  }
  return {};
}

namespace {

// A node whose cell services would drive another robot than its PMP's
// uses the PMP robot's own cell (robot.json "cell"): `--darwin.pmp.robot=
// icub` alone runs the iCub at its table. Returns why it cannot.
std::string choose_cell(node_context& v) {
  bool cell = false;
  for (const auto& name : v.actors)
    if (const auto* d = find_service(name))
      cell = cell || d->cell;
  if (!cell
      || std::find(v.actors.begin(), v.actors.end(), "pmp") == v.actors.end())
    return {};
  const auto& pmp = v.options<pmp_options>();
  auto& world = v.options<world_options>();
  auto& vision = v.options<vision_options>();
  try {
    const auto robot = io::load_robot(pmp.robot);
    const auto scene_robot = io::scene_robot(world.scene);
    if (scene_robot == robot.name) {
      // The same name must be the same arm: robot_io drives the cell's
      // robot with the joints the PMP plans for.
      const auto cell = io::load_robot(scene_robot);
      return io::arm_difference(robot, pmp.robot, cell);
    }
    if (robot.cell_scene.empty())
      return "the scene " + world.scene + " has the " + scene_robot
             + " but the PMP drives the " + robot.name + ", whose robot.json "
             + "names no cell: choose a scene for it (--darwin.world.scene)";
    if (io::scene_robot(robot.cell_scene) != robot.name)
      return robot.name + "'s robot.json names the cell " + robot.cell_scene
             + ", whose robot is not the " + robot.name;
    // Its camera too, unless another than the default was chosen.
    if (!robot.cell_camera.empty() && vision.camera == vision_options{}.camera)
      vision.camera = robot.cell_camera;
    log::info("the PMP drives the " + robot.name + ": the cell is its own, "
              + robot.cell_scene + " (camera " + vision.camera + "), not "
              + world.scene);
    world.scene = robot.cell_scene;
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

} // namespace

namespace {

/// The nodes of `deployment` (none for a file of one node) and why they
/// cannot be run as `node_name`, or "".
std::string read_nodes(const std::string& deployment,
                       const std::string& node_name,
                       std::vector<deployment_node>& nodes) {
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
  return {};
}

/// What the parsed options do not say alone: the node's name, its peers,
/// its links, its services (each known, none twice), its cell.
std::string check_node(node_config& cfg,
                       const std::vector<deployment_node>& nodes,
                       const std::string& node_name);

} // namespace

std::string load_config(node_config& cfg, std::vector<std::string> args,
                        const std::string& deployment,
                        const std::string& node_name) {
  std::vector<deployment_node> nodes;
  if (auto msg = read_nodes(deployment, node_name, nodes); !msg.empty())
    return msg;
  if (!deployment.empty()) {
    // CAF 0.17.6 reads [darwin] from the file but silently skips nested
    // sections such as [darwin.pmp] (measured: the values never arrive).
    // Hand their values to the parser as command-line options placed before
    // the user's own, so that the command line still wins.
    auto from_file = nested_sections_as_args(deployment);
    const auto own = node_arguments(nodes, node_name);
    from_file.insert(from_file.end(), own.begin(), own.end());
    args.insert(args.begin(), from_file.begin(), from_file.end());
  }
  // CAF takes a boolean option as a bare flag: accept NAME=true/false too.
  bools_as_flags(args);
  auto err = deployment.empty()
               ? cfg.parse(std::move(args))
               : cfg.parse(std::move(args), deployment.c_str());
  if (err)
    return describe_parse_error(err);
  if (cfg.cli_helptext_printed)
    return "help";
  if (!cfg.remainder.empty())
    return "unexpected argument '" + cfg.remainder.front() + "'";
  if (auto msg = check_values(cfg); !msg.empty())
    return msg;
  // More than a cell's machines have cores; CAF divides by the count (0:
  // SIGFPE) and starts them at once (100000: SIGABRT).
  constexpr std::size_t most_threads = 256;
  const auto threads = caf::get_or(cfg, "scheduler.max-threads",
                                   caf::defaults::scheduler::max_threads);
  if (threads < 1 || threads > most_threads)
    return "scheduler.max-threads = " + std::to_string(threads)
           + " is not a thread count from 1 to " + std::to_string(most_threads);
  return check_node(cfg, nodes, node_name);
}

namespace {

std::string check_node(node_config& cfg,
                       const std::vector<deployment_node>& nodes,
                       const std::string& node_name) {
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
  if (v.actors.empty())
    return "darwin.actors names no service: the node would run nothing "
           "(e.g. actors=[\"hubs\", \"memory\"])";
  for (std::size_t i = 0; i < v.actors.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (v.actors[i] == v.actors[k])
        return "darwin.actors names service '" + v.actors[i]
               + "' twice: each service runs once per node";
  for (auto& name : v.detached)
    if (!find_service(name))
      return "darwin.detached names unknown service '" + name + "'";
  for (auto& name : v.actors)
    if (!find_service(name)) {
      std::string known;
      for (auto& d : service_descriptors())
        known += (known.empty() ? "" : ", ") + d.name;
      return "darwin.actors names unknown service '" + name
             + "' (this build offers: " + known + ")";
    }
  return choose_cell(v);
}

} // namespace

std::vector<std::string> node_option_keys() {
  std::vector<std::string> keys;
  for (const auto& r : option_rows(node_option_blocks()))
    keys.push_back(r.key);
  return keys;
}

node_context_ptr make_context(const node_config& cfg) {
  auto ctx = std::make_shared<node_context>(cfg.values);
  if (!ctx->trace.empty())
    ctx->sink = std::make_shared<io::trace_sink>(ctx->trace, ctx->node);
  return ctx;
}

} // namespace darwin
