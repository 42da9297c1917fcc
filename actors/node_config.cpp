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
#include <caf/pec.hpp>
#include <caf/settings.hpp>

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

namespace {

/// Where block `b`'s values live in a context: the node's own options are
/// its base, every other block one struct of its option set.
void* storage_of(node_context& c, const option_block& b) {
  if (b.type == typeid(node_options))
    return static_cast<node_options*>(&c);
  return c.services.ensure(b);
}

/// Every option's row by key ("pmp.rpc-port"), and a row of kind "group"
/// (a string_list of no choices) for each group.
struct table_entry {
  option_row row;
  bool group = false;
};

const std::map<std::string, table_entry>& option_table() {
  static const std::map<std::string, table_entry> table = [] {
    std::map<std::string, table_entry> t;
    for (auto& r : option_rows(node_option_blocks())) {
      for (auto dot = r.key.find('.'); dot != std::string::npos;
           dot = r.key.find('.', dot + 1))
        t[r.key.substr(0, dot)].group = true;
      t[r.key].row = r;
    }
    return t;
  }();
  return table;
}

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

bool holds(const caf::config_value& v, const table_entry& o) {
  if (o.group)
    return caf::holds_alternative<caf::settings>(v);
  switch (o.row.kind) {
  case option_kind::string:
    return caf::holds_alternative<std::string>(v);
  case option_kind::choice:
    return caf::holds_alternative<std::string>(v)
           && std::count(o.row.choices.begin(), o.row.choices.end(),
                         caf::get<std::string>(v))
                > 0;
  case option_kind::boolean:
    return caf::holds_alternative<bool>(v);
  case option_kind::integer:
    return caf::holds_alternative<int64_t>(v)
           && caf::get<int64_t>(v) >= o.row.min
           && caf::get<int64_t>(v) <= o.row.max;
  case option_kind::duration:
    return caf::holds_alternative<caf::timespan>(v);
  case option_kind::string_list: {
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

std::string describe(const table_entry& o) {
  return o.group ? "a section such as [darwin.pmp]" : describe_value(o.row);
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
      if (i->second.group)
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
    log::info(
      "the PMP drives the " + robot.name + ": the cell is its own, "
      + robot.cell_scene
      + (robot.cell_camera.empty() ? "" : " (camera " + robot.cell_camera + ")")
      + ", not " + world.scene);
    world.scene = robot.cell_scene;
    if (!robot.cell_camera.empty())
      vision.camera = robot.cell_camera;
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

} // namespace

namespace {

/// Every integer within its range, every duration positive, every choice
/// one of its names, then each block's own rules.
class value_checker : public option_visitor {
public:
  std::string bad;

  void visit(std::string&, const option_meta&) override {}
  void visit(bool&, const option_meta&) override {}
  void visit(uint16_t& x, const option_meta& m) override { in_range(x, m); }
  void visit(uint32_t& x, const option_meta& m) override { in_range(x, m); }
  void visit(option_duration& x, const option_meta& m) override {
    if (bad.empty() && x <= option_duration{0})
      bad = "darwin." + m.key + " must be positive";
  }
  void visit(std::vector<std::string>&, const option_meta&) override {}
  void visit(option_choice&, const option_meta&) override {}

private:
  void in_range(int64_t v, const option_meta& m) {
    if (!bad.empty() || (v >= m.min && v <= m.max))
      return;
    bad = "darwin." + m.key + " must be "
          + (m.max == std::numeric_limits<int64_t>::max()
               ? "at least " + std::to_string(m.min)
               : std::to_string(m.min) + "-" + std::to_string(m.max))
          + ", not " + std::to_string(v);
  }
};

std::string check_values(node_config& cfg) {
  if (auto msg = cfg.apply_choices(); !msg.empty())
    return msg;
  value_checker c;
  for (const auto& b : node_option_blocks()) {
    auto* x = storage_of(cfg.values, b);
    b.visit(x, c);
    if (!c.bad.empty())
      return c.bad;
    if (auto msg = b.check(x); !msg.empty())
      return msg;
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
    if (t != option_table().end() && !t->second.group
        && t->second.row.kind == option_kind::boolean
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
  if (auto msg = check_values(cfg); !msg.empty())
    return msg;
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
