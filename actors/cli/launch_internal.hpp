#pragma once
/// @file
/// What `darwin launch`'s files share (actors/cli/launch.cpp: the child
/// processes; actors/cli/launch_setup.cpp: the command line, the checks,
/// systemd units). Internal to the executable.

#include <string>
#include <vector>

#include "actors/deployment.hpp"
#include "actors/node.hpp"

namespace darwin::cli::launch_detail {

struct launch_options {
  std::string deployment;
  std::string console; ///< the node whose console takes stdin
  bool no_console = false;
  std::string script;
  std::string systemd;
  std::string logs;   ///< a directory: each node's output to NODE.log
  std::string traces; ///< a directory: each node's trace to NODE.jsonl
};

/// One systemd unit per node of the deployment (`--systemd DIR`), with the
/// restart limits of each node's configuration; returns the exit code.
int write_systemd(const launch_options& o,
                  const std::vector<deployment_node>& nodes,
                  const std::vector<node_config>& configs);

/// Every node's configuration, checked before any process starts; the
/// console's node in `console` (the observer's, unless given or none).
std::vector<node_config>
checked_configs(const launch_options& o, const std::vector<std::string>& extra,
                const std::vector<deployment_node>& nodes,
                std::string& console);

/// Runs the deployment's nodes as child processes until the console's node
/// ends (or a signal, or every node ended); returns the exit code.
int launch(const launch_options& o, std::vector<std::string> extra);

} // namespace darwin::cli::launch_detail
