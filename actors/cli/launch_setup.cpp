/// @file
/// What `darwin launch` is asked for: its command line, every node's
/// configuration checked before any process starts, and (`--systemd DIR`)
/// a systemd unit per node, for deployments over several machines.

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "actors/cli/launch_internal.hpp"
#include "io/process/child_process.hpp"

namespace darwin::cli::launch_detail {

namespace fs = std::filesystem;

namespace {

std::string unit_name(const std::string& node) {
  return "darwin-" + node + ".service";
}

} // namespace

int write_systemd(const launch_options& o,
                  const std::vector<deployment_node>& nodes,
                  const std::vector<node_config>& configs) {
  fs::create_directories(o.systemd);
  const auto exe = io::self_executable();
  const auto file = fs::absolute(o.deployment).string();
  const auto cwd = fs::current_path().string();
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const auto& v = configs[k].values;
    const auto window =
      std::chrono::duration_cast<std::chrono::seconds>(v.restart_window)
        .count();
    const auto path = (fs::path{o.systemd} / unit_name(nodes[k].name)).string();
    std::ofstream out{path};
    if (!out)
      throw std::runtime_error("cannot write " + path);
    out << "# darwin node '" << nodes[k].name << "' of " << file
        << "\n# written by 'darwin launch --systemd'; on the machine at "
        << nodes[k].host << ":\n#   cp " << unit_name(nodes[k].name)
        << " /etc/systemd/system/ && systemctl daemon-reload && systemctl "
           "enable --now "
        << unit_name(nodes[k].name) << "\n"
        << "[Unit]\nDescription=darwin node " << nodes[k].name << " ("
        << nodes[k].host << ":" << nodes[k].port << ")\n"
        << "After=network-online.target\nWants=network-online.target\n"
        << "StartLimitIntervalSec=" << std::max<long long>(1, window) << "\n"
        << "StartLimitBurst=" << v.max_restarts << "\n\n"
        << "[Service]\nType=simple\nWorkingDirectory=" << cwd << "\n"
        << "ExecStart=" << exe << " run --deployment " << file << " --node "
        << nodes[k].name << " --wait\n"
        << "Restart=on-failure\nRestartSec=1\nKillSignal=SIGTERM\n"
        << "TimeoutStopSec=15\n\n[Install]\nWantedBy=multi-user.target\n";
    if (!out.flush())
      throw std::runtime_error("cannot write " + path);
    std::cout << "wrote " << path << "\n";
  }
  std::cout << "copy each unit to its node's machine (the same darwin build, "
               "the deployment file at "
            << file << ", this working directory), then 'systemctl enable "
            << "--now darwin-NODE.service' there\n";
  return 0;
}

std::vector<node_config>
checked_configs(const launch_options& o, const std::vector<std::string>& extra,
                const std::vector<deployment_node>& nodes,
                std::string& console) {
  std::vector<node_config> configs(nodes.size());
  console = o.console;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    auto msg = load_config(configs[k], extra, o.deployment, nodes[k].name);
    if (msg.rfind(unknown_node_option, 0) == 0)
      throw usage_error(msg);
    if (!msg.empty())
      throw std::runtime_error("node '" + nodes[k].name + "': " + msg);
    for (const auto& a : nodes[k].actors)
      if (a == "observer" && o.console.empty())
        console = nodes[k].name;
  }
  if (!o.console.empty())
    find_node(nodes, o.console, o.deployment);
  if (o.no_console)
    console.clear();
  if (!o.script.empty() && console.empty())
    throw usage_error("--script needs a console node (--console NODE)");
  return configs;
}

} // namespace darwin::cli::launch_detail

namespace darwin::cli {

void add_launch(CLI::App& app, action& act) {
  using launch_detail::launch_options;
  auto o = std::make_shared<launch_options>();
  auto* cmd = app.add_subcommand(
    "launch", "Start every node of a deployment file on this machine as "
              "child processes, restart one that dies, stop them all on "
              "Ctrl-C; or write systemd units for several machines.");
  cmd
    ->add_option("-d,--deployment", o->deployment,
                 "a deployment file with [node.NAME] sections, e.g. "
                 "config/deployments/three_nodes.ini")
    ->required();
  cmd->add_option("--console", o->console,
                  "the node whose console reads this terminal (default: the "
                  "observer's)");
  cmd->add_flag("--no-console", o->no_console,
                "no console here: every node waits for Ctrl-C (attach with "
                "'darwin console --connect')");
  cmd->add_option("--script", o->script,
                  "the console reads FILE instead of the terminal; the launch "
                  "ends with it (exit code: the console's)");
  cmd->add_option("--systemd", o->systemd,
                  "write one systemd unit per node into DIR "
                  "(Restart=on-failure) and exit");
  cmd->add_option("--logs", o->logs,
                  "append each node's output to DIR/NODE.log instead of "
                  "showing it as 'NODE | line'");
  cmd->add_option("--traces", o->traces,
                  "each node records every message into DIR/NODE.jsonl "
                  "('darwin trace merge' makes one timeline of them)");
  cmd->footer("Node options (--darwin.NAME=VALUE) go to every node. "
              "docs/distribution.md explains deployments of several nodes.");
  cmd->allow_extras();
  cmd->callback([o, cmd, &act] {
    act = [o, cmd] { return launch_detail::launch(*o, cmd->remaining()); };
  });
}

} // namespace darwin::cli
