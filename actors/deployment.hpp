#pragma once
/// @file
/// A deployment of several nodes: its file's [node.NAME] sections (where
/// each node listens, which services it hosts, its own options) and what
/// they make of one node's configuration. docs/distribution.md describes
/// the file.

#include <string>
#include <vector>

#include "actors/node_context.hpp"

namespace darwin {

/// One [node.NAME] section.
struct deployment_node {
  std::string name;
  std::string host = "127.0.0.1";
  uint16_t port = 0;
  std::vector<std::string> actors;
  /// Options of this node only, "KEY=VALUE" with KEY a darwin option after
  /// "darwin." ("memory.dir=cognition-memory").
  std::vector<std::string> options;
};

/// The nodes of the deployment file `path`, sorted by name; empty for a file
/// of one node (no [node.NAME] section). Throws std::runtime_error naming
/// the file, the node and what is wrong: a missing or malformed host, port
/// or actors, an unknown key or option, a service placed on two nodes, two
/// nodes on one address.
std::vector<deployment_node> read_deployment_nodes(const std::string& path);

/// The node `name` of `nodes`, or std::runtime_error listing the nodes.
const deployment_node& find_node(const std::vector<deployment_node>& nodes,
                                 const std::string& name,
                                 const std::string& path);

/// Node `name`'s options as command-line arguments (--darwin.node,
/// --darwin.actors, --darwin.net.host/port and its own options), to be put
/// after the file's [darwin] options and before the user's.
std::vector<std::string>
node_arguments(const std::vector<deployment_node>& nodes,
               const std::string& name);

/// The other nodes as `name`'s peers; `name` dials those whose names sort
/// before its own, so that each pair of nodes has one connection.
std::vector<peer_spec> node_peers(const std::vector<deployment_node>& nodes,
                                  const std::string& name);

class node_config;

/// Installs this process's frame codec (messages/frame_codec.hpp; defined
/// in actors/cell_messages.cpp): RGB-D frames leave for other nodes packed
/// by io/vision/frame_pack.hpp, depth lossless and colour as JPEG of
/// `colour_quality` (1-100) or lossless (0). configure_links calls it for
/// every node with links (darwin.net.colour-quality); the last call's
/// quality holds for the process.
void install_frame_codec(int colour_quality);

/// The links of a node to its peers, after its options are parsed: checks
/// the heartbeat settings, refuses addresses beyond loopback without TLS
/// (unless darwin.net.allow-plain-remote), checks the node's certificate
/// files (darwin.net.tls-dir) and loads CAF's middleman (and OpenSSL
/// module) with the same heartbeats as every node. Returns why the node
/// cannot start, or "".
std::string configure_links(node_config& cfg);

} // namespace darwin
