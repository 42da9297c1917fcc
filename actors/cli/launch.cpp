/// @file
/// `darwin launch`: every node of a deployment on this machine as child
/// processes (`darwin run --node N`), restarted when one dies within the
/// restart-intensity limit, all stopped on Ctrl-C; or, for several
/// machines, one systemd unit per node (`--systemd DIR`).

#include <chrono>
#include <csignal>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <poll.h>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <sys/wait.h>

#include "actors/cli/cli.hpp"
#include "actors/deployment.hpp"
#include "actors/node.hpp"
#include "io/log/log.hpp"
#include "io/process/child_process.hpp"

namespace darwin::cli {

namespace {

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

struct launch_options {
  std::string deployment;
  std::string console; ///< the node whose console takes stdin
  bool no_console = false;
  std::string script;
  std::string systemd;
  std::string logs;   ///< a directory: each node's output to NODE.log
  std::string traces; ///< a directory: each node's trace to NODE.jsonl
};

volatile std::sig_atomic_t stop_signal = 0;

extern "C" void on_stop_signal(int sig) {
  stop_signal = sig;
}

struct node_process {
  std::string name;
  io::child_process process;
  std::ofstream log;
  bool console = false; ///< this start has the console (shares the terminal)
  bool gave_up = false;
  std::deque<clock_type::time_point> restarts;
  uint32_t max_restarts = 5;
  clock_type::duration window = std::chrono::seconds(10);
};

std::vector<std::string> node_command(const std::string& exe,
                                      const std::string& deployment,
                                      const node_process& n,
                                      const launch_options& o,
                                      const std::vector<std::string>& extra) {
  std::vector<std::string> args{exe,        "run",    "--deployment",
                                deployment, "--node", n.name};
  if (n.console) {
    if (!o.script.empty())
      args.insert(args.end(), {"--script", o.script});
  } else {
    args.push_back("--wait");
  }
  if (!o.traces.empty())
    args.push_back("--darwin.trace="
                   + (fs::path{o.traces} / (n.name + ".jsonl")).string());
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

void start(node_process& n, const std::vector<std::string>& args) {
  n.process.start(args, n.console);
  log::info("node '" + n.name + "' started (pid "
            + std::to_string(n.process.pid())
            + (n.console ? ", the console" : "") + ")");
}

// One line of a node's output, on ours and into its log.
void emit(node_process& n, const std::string& line) {
  if (n.log.is_open())
    n.log << line << '\n' << std::flush;
  else
    std::cerr << n.name << " | " << line << '\n';
}

void drain(node_process& n) {
  n.process.drain([&n](const std::string& line) { emit(n, line); });
}

/// The restart-intensity rule of the actors' supervisors, per node: at
/// most max-restarts restarts within restart-window, then give up.
bool may_restart(node_process& n) {
  const auto now = clock_type::now();
  while (!n.restarts.empty() && now - n.restarts.front() > n.window)
    n.restarts.pop_front();
  if (n.restarts.size() >= n.max_restarts)
    return false;
  n.restarts.push_back(now);
  return true;
}

void stop_all(std::vector<node_process>& nodes) {
  std::vector<io::child_process*> children;
  for (auto& n : nodes)
    children.push_back(&n.process);
  io::stop_children(
    children, std::chrono::seconds(10),
    [&](std::size_t k, const std::string& line) { emit(nodes[k], line); },
    [&](std::size_t k) {
      log::warn("node '" + nodes[k].name
                + "' did not stop within 10 s: killed");
    });
}

std::string unit_name(const std::string& node) {
  return "darwin-" + node + ".service";
}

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

int launch(const launch_options& o, std::vector<std::string> extra) {
  for (const auto& a : extra)
    if (a.rfind("--darwin.", 0) != 0)
      throw usage_error("unexpected argument '" + a
                        + "' (every node takes --darwin.NAME=VALUE)");
  const auto nodes = read_deployment_nodes(o.deployment);
  if (nodes.empty())
    throw std::runtime_error(
      "deployment file '" + o.deployment
      + "' describes one node: run it with 'darwin run --deployment "
      + o.deployment + "'");
  // Every node's configuration is checked before any process starts.
  std::vector<node_config> configs(nodes.size());
  std::string console = o.console;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    auto msg = load_config(configs[k], extra, o.deployment, nodes[k].name);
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
  if (!o.systemd.empty())
    return write_systemd(o, nodes, configs);
  if (!o.logs.empty())
    fs::create_directories(o.logs);
  if (!o.traces.empty())
    fs::create_directories(o.traces);

  // The launcher takes Ctrl-C and SIGTERM; children get them from it.
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  const auto exe = io::self_executable();
  std::vector<node_process> procs(nodes.size());
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    auto& n = procs[k];
    n.name = nodes[k].name;
    n.console = n.name == console;
    n.max_restarts = configs[k].values.max_restarts;
    n.window = configs[k].values.restart_window;
    if (!o.logs.empty()) {
      n.log.open((fs::path{o.logs} / (n.name + ".log")).string(),
                 std::ios::app);
      if (!n.log)
        throw std::runtime_error("cannot write " + o.logs + "/" + n.name
                                 + ".log");
    }
  }
  // The nodes without the console first: the console's waits for them.
  for (auto& n : procs)
    if (!n.console)
      start(n, node_command(exe, o.deployment, n, o, extra));
  for (auto& n : procs)
    if (n.console)
      start(n, node_command(exe, o.deployment, n, o, extra));
  log::info("launched " + std::to_string(procs.size()) + " node(s) of "
            + o.deployment + (console.empty() ? "" : "; console on " + console)
            + "; Ctrl-C stops them all");

  int rc = 0;
  bool done = false;
  while (!done) {
    if (stop_signal != 0) {
      log::info("stopping every node (signal " + std::to_string(stop_signal)
                + ")");
      rc = 128 + stop_signal;
      break;
    }
    std::vector<pollfd> fds;
    for (auto& n : procs)
      if (n.process.output() >= 0)
        fds.push_back({n.process.output(), POLLIN, 0});
    poll(fds.data(), fds.size(), 100);
    for (auto& n : procs)
      for (auto& f : fds)
        if (f.fd == n.process.output() && (f.revents & (POLLIN | POLLHUP)) != 0)
          drain(n);
    for (auto& n : procs) {
      int status = 0;
      if (!n.process.reap(status))
        continue;
      drain(n);
      const auto how = io::exit_text(status);
      if (n.console && WIFEXITED(status)) {
        // The console's input ended (quit, end of script): the run is over.
        rc = WEXITSTATUS(status);
        log::info("the console's node '" + n.name + "' " + how
                  + ": stopping the others");
        done = true;
        break;
      }
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        log::info("node '" + n.name + "' " + how);
        continue;
      }
      if (!may_restart(n)) {
        n.gave_up = true;
        log::error("node '" + n.name + "' " + how + ": gave up after "
                   + std::to_string(n.max_restarts)
                   + " restart(s) within the restart window");
        if (configs[0].values.on_escalation == escalation_policy::shutdown) {
          rc = 1;
          done = true;
          break;
        }
        continue;
      }
      log::warn("node '" + n.name + "' " + how + ": restarting it");
      // A restarted console node has lost its input: it comes back as a
      // plain node (attach with 'darwin console --connect').
      n.console = false;
      start(n, node_command(exe, o.deployment, n, o, extra));
    }
    bool any = false;
    for (auto& n : procs)
      any = any || n.process.running();
    if (!any && !done) {
      log::info("every node has ended");
      break;
    }
  }
  stop_all(procs);
  return rc;
}

} // namespace

void add_launch(CLI::App& app, action& act) {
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
    act = [o, cmd] { return launch(*o, cmd->remaining()); };
  });
}

} // namespace darwin::cli
