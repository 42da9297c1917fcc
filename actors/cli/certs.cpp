/// @file
/// `darwin certs`: a CA and one certificate per node of a deployment, for
/// the TLS links between nodes (io/net/tls.hpp, docs/distribution.md).

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "actors/deployment.hpp"
#include "io/net/tls.hpp"

namespace darwin::cli {

namespace {

struct certs_options {
  std::string deployment;
  std::vector<std::string> nodes; ///< NAME or NAME@HOST
  std::string out;
  int days = 825;
};

int make_certs(const certs_options& o) {
  std::vector<io::tls_node> nodes;
  if (!o.deployment.empty())
    for (const auto& n : read_deployment_nodes(o.deployment))
      nodes.push_back({n.name, n.host});
  for (const auto& n : o.nodes) {
    const auto at = n.find('@');
    nodes.push_back({n.substr(0, at),
                     at == std::string::npos ? "127.0.0.1" : n.substr(at + 1)});
  }
  if (nodes.empty())
    throw usage_error(o.deployment.empty()
                        ? "give --deployment FILE or --node NAME[@HOST]"
                        : "deployment file '" + o.deployment
                            + "' describes one node: TLS links are between "
                              "nodes ([node.NAME] sections)");
  const auto made = io::make_certificates(o.out, nodes, o.days);
  std::cout << (made.new_ca ? "a new CA" : "the CA already in " + o.out)
            << " signed " << nodes.size() << " node certificate(s):\n";
  for (const auto& f : made.written)
    std::cout << "  " << f << "\n";
  std::cout << "each node needs ca.pem and its own NODE.pem and NODE.key (keep "
               "ca.key off the nodes); then\n  darwin launch --deployment "
            << (o.deployment.empty() ? "FILE" : o.deployment)
            << " --darwin.net.tls-dir=" << o.out << "\n";
  return 0;
}

} // namespace

void add_certs(CLI::App& app, action& act) {
  auto o = std::make_shared<certs_options>();
  auto* cmd = app.add_subcommand(
    "certs", "Make a CA and a certificate per node for the TLS links between "
             "the nodes of a deployment (with OpenSSL's library).");
  cmd->add_option("-d,--deployment", o->deployment,
                  "certify every node of this deployment file (names and "
                  "hosts from its [node.NAME] sections)");
  cmd
    ->add_option("--node", o->nodes,
                 "certify node NAME (at HOST, default 127.0.0.1); repeatable")
    ->type_name("NAME[@HOST]");
  cmd
    ->add_option("-o,--out", o->out,
                 "the directory of the files: ca.pem, ca.key (an existing CA "
                 "is reused), NODE.pem, NODE.key (keys mode 600)")
    ->required();
  cmd->add_option("--days", o->days, "validity of the certificates")
    ->check(CLI::Range(1, 36500))
    ->capture_default_str();
  cmd->callback([o, &act] { act = [o] { return make_certs(*o); }; });
}

} // namespace darwin::cli
