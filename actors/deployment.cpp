/// @file
/// Reading a deployment file's [node.NAME] sections (actors/deployment.hpp).

#include "actors/deployment.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

#include <caf/actor_system_config.hpp>
#include <caf/config_value.hpp>
#include <caf/io/middleman.hpp>
#include <caf/openssl/manager.hpp>
#include <caf/settings.hpp>

#include "actors/node.hpp"
#include "io/net/tls.hpp"
#include "io/rpc/line_server.hpp"

namespace darwin {

namespace {

std::string joined(const std::vector<std::string>& xs) {
  std::string out;
  for (const auto& x : xs)
    out += (out.empty() ? "" : ", ") + x;
  return out;
}

std::vector<std::string> strings_of(const caf::config_value& v,
                                    const std::string& where) {
  if (!caf::holds_alternative<caf::config_value::list>(v))
    throw std::runtime_error(where + " is not a list of quoted names");
  std::vector<std::string> out;
  for (const auto& x : caf::get<caf::config_value::list>(v)) {
    if (!caf::holds_alternative<std::string>(x))
      throw std::runtime_error(where + " holds " + caf::to_string(x)
                               + ", not a quoted string");
    out.push_back(caf::get<std::string>(x));
  }
  return out;
}

// The options a node section may not set through options=[...]: they are
// the section's own keys.
bool own_key(const std::string& key) {
  return key == "node" || key == "actors" || key == "net.host"
         || key == "net.port";
}

deployment_node read_node(const std::string& path, const std::string& name,
                          const caf::config_value& v) {
  const auto where = "deployment file '" + path + "': [node." + name + "]";
  if (!caf::holds_alternative<caf::settings>(v))
    throw std::runtime_error("deployment file '" + path + "': node." + name
                             + " is not a section such as [node." + name + "]");
  deployment_node n;
  n.name = name;
  bool has_port = false;
  for (const auto& [key, x] : caf::get<caf::settings>(v)) {
    if (key == "host") {
      if (!caf::holds_alternative<std::string>(x)
          || caf::get<std::string>(x).empty())
        throw std::runtime_error(where + " host = " + caf::to_string(x)
                                 + " is not a quoted address");
      n.host = caf::get<std::string>(x);
    } else if (key == "port") {
      if (!caf::holds_alternative<int64_t>(x) || caf::get<int64_t>(x) < 1
          || caf::get<int64_t>(x) > 65535)
        throw std::runtime_error(where + " port = " + caf::to_string(x)
                                 + " is not a whole number from 1 to 65535");
      n.port = static_cast<uint16_t>(caf::get<int64_t>(x));
      has_port = true;
    } else if (key == "actors") {
      n.actors = strings_of(x, where + " actors");
    } else if (key == "options") {
      n.options = strings_of(x, where + " options");
    } else if (caf::holds_alternative<caf::settings>(x)) {
      // CAF's parser also drops the section's earlier keys when a
      // [node.NAME.GROUP] follows: say so rather than lose them.
      throw std::runtime_error(
        where + "." + key
        + ": a node's own options go into its options list, "
          "e.g. options=[\""
        + key + ".KEY=VALUE\"], not into a section");
    } else {
      throw std::runtime_error(where + ": unknown key '" + key
                               + "' (a node has host, port, actors, options)");
    }
  }
  if (!has_port)
    throw std::runtime_error(where
                             + " has no port: each node listens for "
                               "its peers on one");
  if (n.actors.empty())
    throw std::runtime_error(where
                             + " has no actors: the node would run "
                               "nothing (e.g. actors=[\"hubs\"])");
  const auto keys = node_option_keys();
  for (const auto& o : n.options) {
    const auto eq = o.find('=');
    const auto key = o.substr(0, eq);
    if (eq == std::string::npos || eq == 0)
      throw std::runtime_error(where + " option '" + o
                               + "' is not KEY=VALUE (e.g. \"world.seed=3\")");
    if (own_key(key))
      throw std::runtime_error(where + " option '" + o + "': " + key
                               + " is the section's own key, not an option");
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      throw std::runtime_error(where + " option '" + o
                               + "': unknown option darwin." + key
                               + " ('darwin run --long-help' lists them)");
  }
  return n;
}

} // namespace

std::vector<deployment_node> read_deployment_nodes(const std::string& path) {
  auto raw = caf::actor_system_config::parse_config_file(path.c_str());
  if (!raw)
    throw std::runtime_error("cannot parse deployment file '" + path
                             + "': " + caf::to_string(raw.error()));
  auto section = raw->find("node");
  if (section == raw->end())
    return {};
  if (!caf::holds_alternative<caf::settings>(section->second))
    throw std::runtime_error("deployment file '" + path
                             + "': 'node' is not a section such as "
                               "[node.cognition]");
  std::vector<deployment_node> nodes;
  for (const auto& [name, v] : caf::get<caf::settings>(section->second))
    nodes.push_back(read_node(path, name, v));
  if (auto d = raw->find("darwin");
      d != raw->end() && caf::holds_alternative<caf::settings>(d->second))
    for (const char* key : {"node", "actors"})
      if (caf::get<caf::settings>(d->second).count(key) > 0)
        throw std::runtime_error(
          "deployment file '" + path + "': darwin." + key
          + " is set in [darwin], but in a deployment of several nodes each "
            "[node.NAME] section says it");
  std::map<std::string, std::string> where_service;
  std::map<std::string, std::string> where_address;
  for (const auto& n : nodes) {
    for (const auto& s : n.actors) {
      auto [at, fresh] = where_service.emplace(s, n.name);
      if (!fresh)
        throw std::runtime_error("deployment file '" + path + "': service '" + s
                                 + "' is placed on node " + at->second
                                 + " and on node " + n.name
                                 + ": each service runs on one node");
    }
    const auto address = n.host + ":" + std::to_string(n.port);
    auto [at, fresh] = where_address.emplace(address, n.name);
    if (!fresh)
      throw std::runtime_error("deployment file '" + path + "': nodes "
                               + at->second + " and " + n.name
                               + " both listen on " + address);
  }
  return nodes; // a settings map is sorted by name
}

const deployment_node& find_node(const std::vector<deployment_node>& nodes,
                                 const std::string& name,
                                 const std::string& path) {
  std::vector<std::string> names;
  for (const auto& n : nodes) {
    if (n.name == name)
      return n;
    names.push_back(n.name);
  }
  throw std::runtime_error("deployment file '" + path + "' has no node '" + name
                           + "' (its nodes: " + joined(names) + ")");
}

std::vector<std::string>
node_arguments(const std::vector<deployment_node>& nodes,
               const std::string& name) {
  for (const auto& n : nodes) {
    if (n.name != name)
      continue;
    std::string actors;
    for (const auto& a : n.actors)
      actors += (actors.empty() ? "\"" : ", \"") + a + "\"";
    std::vector<std::string> args{
      "--darwin.node=" + n.name, "--darwin.actors=[" + actors + "]",
      "--darwin.net.host=" + n.host,
      "--darwin.net.port=" + std::to_string(n.port)};
    for (const auto& o : n.options)
      args.push_back("--darwin." + o);
    return args;
  }
  return {};
}

std::vector<peer_spec> node_peers(const std::vector<deployment_node>& nodes,
                                  const std::string& name) {
  std::vector<peer_spec> peers;
  for (const auto& n : nodes) {
    if (n.name == name)
      continue;
    peer_spec p;
    p.name = n.name;
    p.host = n.host;
    p.port = n.port;
    p.services = n.actors;
    p.dial = n.name < name;
    peers.push_back(std::move(p));
  }
  return peers;
}

std::string configure_links(node_config& cfg) {
  auto& v = cfg.values;
  if (v.net_connection_timeout <= v.net_heartbeat)
    return "darwin.net.connection-timeout must be longer than "
           "darwin.net.heartbeat (a few heartbeats)";
  if (!v.net_allow_plain_remote && v.net_tls_dir.empty()) {
    if (v.net_port != 0 && !io::is_loopback(v.net_host))
      return "darwin.net.host " + v.net_host
             + " is not a loopback address: a node listens beyond loopback "
               "only over TLS (darwin.net.tls-dir, made by 'darwin certs'), "
               "or with darwin.net.allow-plain-remote=true";
    for (const auto& p : v.peers)
      if (!io::is_loopback(p.host))
        return "peer '" + p.name + "' is at " + p.host
               + ", not a loopback address: links beyond loopback use TLS "
                 "(darwin.net.tls-dir, made by 'darwin certs'), or "
                 "darwin.net.allow-plain-remote=true";
  }
  if (!v.net_tls_dir.empty()) {
    const auto files = io::tls_files_in(v.net_tls_dir, v.node);
    if (auto why = io::check_tls_files(files, v.node); !why.empty())
      return "darwin.net.tls-dir " + v.net_tls_dir + ": " + why;
    cfg.openssl_cafile = files.ca;
    cfg.openssl_certificate = files.cert;
    cfg.openssl_key = files.key;
  }
  if (v.net_port != 0 || !v.peers.empty()) {
    install_frame_codec(static_cast<int>(v.net_colour_quality));
    // Nodes talk through CAF's middleman (BASP over TCP). Heartbeats go
    // both ways: a peer that stops (SIGSTOP, a hung machine) is lost after
    // the connection timeout; every node of a deployment gets the same.
    cfg.load<caf::io::middleman>();
    cfg.set("middleman.heartbeat-interval", v.net_heartbeat);
    cfg.set("middleman.connection-timeout", v.net_connection_timeout);
    if (v.tls())
      cfg.load<caf::openssl::manager>();
  }
  return {};
}

void tune_for_latency(caf::actor_system_config& cfg) {
  // A worker with nothing to do spins 100 times, then (CAF's default) polls
  // 500 more times with a 50 us sleep between polls, then waits on its
  // condition variable. A message arriving during those sleeps waits for
  // the sleep to end (50 us plus the kernel's 50 us timer slack): a request
  // between two nodes meets such a worker on each side. Without the
  // sleeping polls a worker goes from spinning to its condition variable,
  // which the enqueue signals at once (docs/distribution.md: 246 -> 95 us).
  cfg.set("work-stealing.moderate-poll-attempts", std::size_t{0});
  // A message from another node is deserialized by the multiplexer thread
  // that read it, not handed to a scheduler worker first (one thread hop
  // fewer).
  cfg.set("middleman.workers", std::size_t{0});
}

} // namespace darwin
