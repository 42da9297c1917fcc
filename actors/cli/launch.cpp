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
#include <functional>
#include <iostream>
#include <memory>
#include <poll.h>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <sys/wait.h>

#include "actors/cli/cli.hpp"
#include "actors/cli/launch_internal.hpp"
#include "actors/deployment.hpp"
#include "actors/node.hpp"
#include "io/log/log.hpp"
#include "io/process/child_process.hpp"

namespace darwin::cli {

using namespace launch_detail;

namespace {

namespace fs = std::filesystem;
using clock_type = std::chrono::steady_clock;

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

/// One child process per node, not started yet, with its log file.
std::vector<node_process> processes(const launch_options& o,
                                    const std::vector<deployment_node>& nodes,
                                    const std::vector<node_config>& configs,
                                    const std::string& console) {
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
  return procs;
}

/// What the launcher does when node `n` ended with `status`: true when the
/// run is over (the console's node ended, or a node given up on under
/// on-escalation="shutdown"), with its exit code in `rc`.
bool on_node_end(node_process& n, int status, bool shutdown_on_escalation,
                 const std::function<void(node_process&)>& restart, int& rc) {
  drain(n);
  const auto how = io::exit_text(status);
  if (n.console && WIFEXITED(status)) {
    // The console's input ended (quit, end of script): the run is over.
    rc = WEXITSTATUS(status);
    log::info("the console's node '" + n.name + "' " + how
              + ": stopping the others");
    return true;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    log::info("node '" + n.name + "' " + how);
    return false;
  }
  if (!may_restart(n)) {
    n.gave_up = true;
    log::error("node '" + n.name + "' " + how + ": gave up after "
               + std::to_string(n.max_restarts)
               + " restart(s) within the restart window");
    if (shutdown_on_escalation) {
      rc = 1;
      return true;
    }
    return false;
  }
  log::warn("node '" + n.name + "' " + how + ": restarting it");
  // A restarted console node has lost its input: it comes back as a plain
  // node (attach with 'darwin console --connect').
  n.console = false;
  restart(n);
  return false;
}

/// Runs until the console's node ends, every node has ended, a signal
/// comes, or (on-escalation="shutdown") a node is given up on; returns the
/// exit code.
int supervise(std::vector<node_process>& procs, bool shutdown_on_escalation,
              const std::function<void(node_process&)>& restart) {
  int rc = 0;
  bool done = false;
  while (!done) {
    if (stop_signal != 0) {
      log::info("stopping every node (signal " + std::to_string(stop_signal)
                + ")");
      return 128 + stop_signal;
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
      if (n.process.reap(status)
          && on_node_end(n, status, shutdown_on_escalation, restart, rc)) {
        done = true;
        break;
      }
    }
    bool any = false;
    for (auto& n : procs)
      any = any || n.process.running();
    if (!any && !done) {
      log::info("every node has ended");
      break;
    }
  }
  return rc;
}

} // namespace

int launch_detail::launch(const launch_options& o,
                          std::vector<std::string> extra) {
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
  std::string console;
  const auto configs = checked_configs(o, extra, nodes, console);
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
  auto procs = processes(o, nodes, configs, console);
  auto run = [&](node_process& n) {
    start(n, node_command(exe, o.deployment, n, o, extra));
  };
  // The nodes without the console first: the console's waits for them.
  for (auto& n : procs)
    if (!n.console)
      run(n);
  for (auto& n : procs)
    if (n.console)
      run(n);
  log::info("launched " + std::to_string(procs.size()) + " node(s) of "
            + o.deployment + (console.empty() ? "" : "; console on " + console)
            + "; Ctrl-C stops them all");
  const int rc = supervise(
    procs, configs[0].values.on_escalation == escalation_policy::shutdown, run);
  stop_all(procs);
  return rc;
}

} // namespace darwin::cli
