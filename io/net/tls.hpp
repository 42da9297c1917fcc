#pragma once
/// @file
/// The certificates of a deployment's TLS links (docs/distribution.md,
/// "Authenticated links"): one CA per deployment, one certificate per node
/// (its name as common name), made and checked with OpenSSL's library.

#include <string>
#include <vector>

namespace darwin::io {

/// A node to certify: its name and the host its peers reach it at.
struct tls_node {
  std::string name;
  std::string host;
};

/// The files of node `node` in a directory made by make_certificates.
struct tls_files {
  std::string ca;   ///< DIR/ca.pem
  std::string cert; ///< DIR/NODE.pem
  std::string key;  ///< DIR/NODE.key (mode 0600)
};

tls_files tls_files_in(const std::string& dir, const std::string& node);

/// What make_certificates did: the files it wrote, whether the CA was new.
struct certificates_made {
  bool new_ca = false;
  std::vector<std::string> written;
};

/// Writes DIR/ca.pem and DIR/ca.key (a new CA, unless both exist: then it
/// is reused, so that a node can be added) and, per node, DIR/NODE.pem and
/// DIR/NODE.key: EC P-256 keys, X.509 v3, the node's name as common name
/// and its host as subject alternative name, valid for `days`. Keys are
/// written mode 0600. Throws std::runtime_error naming the file or the
/// OpenSSL error.
certificates_made make_certificates(const std::string& dir,
                                    const std::vector<tls_node>& nodes,
                                    int days = 825);

/// Why node `node` cannot use `f` ("" if it can): a missing or unreadable
/// file, a certificate not signed by the CA (or expired, or not yet
/// valid), a key that is not the certificate's, a certificate made for
/// another node.
std::string check_tls_files(const tls_files& f, const std::string& node);

} // namespace darwin::io
