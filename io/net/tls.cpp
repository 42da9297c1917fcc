/// @file
/// Certificates with OpenSSL's library (io/net/tls.hpp).

#include "io/net/tls.hpp"

#include <filesystem>
#include <memory>
#include <stdexcept>

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>

#include "io/files/atomic_file.hpp"

namespace darwin::io {

namespace {

namespace fs = std::filesystem;

struct bio_free {
  void operator()(BIO* b) const { BIO_free_all(b); }
};
struct key_free {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct x509_free {
  void operator()(X509* x) const { X509_free(x); }
};
struct store_free {
  void operator()(X509_STORE* s) const { X509_STORE_free(s); }
};
struct store_ctx_free {
  void operator()(X509_STORE_CTX* s) const { X509_STORE_CTX_free(s); }
};
using bio_ptr = std::unique_ptr<BIO, bio_free>;
using key_ptr = std::unique_ptr<EVP_PKEY, key_free>;
using x509_ptr = std::unique_ptr<X509, x509_free>;

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  if (e == 0)
    return "no detail from OpenSSL";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  ERR_clear_error();
  return buf;
}

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error(what + ": " + openssl_error());
}

key_ptr new_key() {
  key_ptr k{EVP_EC_gen("P-256")};
  if (!k)
    fail("cannot make an EC P-256 key");
  return k;
}

void add_ext(X509* x, X509* issuer, int nid, const std::string& value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, x, nullptr, nullptr, 0);
  X509_EXTENSION* ext =
    X509V3_EXT_conf_nid(nullptr, &ctx, nid, const_cast<char*>(value.c_str()));
  if (ext == nullptr)
    fail("cannot make the certificate extension " + value);
  X509_add_ext(x, ext, -1);
  X509_EXTENSION_free(ext);
}

/// A certificate for `cn` with `key`, signed by `issuer_key` (and named
/// after `issuer`; null: self-signed, a CA).
x509_ptr new_certificate(const std::string& cn, EVP_PKEY* key, X509* issuer,
                         EVP_PKEY* issuer_key, int days,
                         const std::string& host) {
  x509_ptr x{X509_new()};
  if (!x)
    fail("cannot make a certificate");
  X509_set_version(x.get(), 2);
  BIGNUM* serial = BN_new();
  BN_rand(serial, 120, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY);
  BN_to_ASN1_INTEGER(serial, X509_get_serialNumber(x.get()));
  BN_free(serial);
  X509_gmtime_adj(X509_getm_notBefore(x.get()), -3600);
  X509_gmtime_adj(X509_getm_notAfter(x.get()), 86400L * days);
  X509_set_pubkey(x.get(), key);
  X509_NAME* name = X509_get_subject_name(x.get());
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>("darwin"),
                             -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>(cn.c_str()),
                             -1, -1, 0);
  X509* signer = issuer != nullptr ? issuer : x.get();
  X509_set_issuer_name(x.get(), X509_get_subject_name(signer));
  add_ext(x.get(), signer, NID_subject_key_identifier, "hash");
  if (issuer == nullptr) {
    add_ext(x.get(), signer, NID_basic_constraints, "critical,CA:TRUE");
    add_ext(x.get(), signer, NID_key_usage, "critical,keyCertSign,cRLSign");
  } else {
    add_ext(x.get(), signer, NID_authority_key_identifier, "keyid");
    add_ext(x.get(), signer, NID_basic_constraints, "critical,CA:FALSE");
    add_ext(x.get(), signer, NID_key_usage,
            "critical,digitalSignature,keyAgreement");
    add_ext(x.get(), signer, NID_ext_key_usage, "serverAuth,clientAuth");
    const bool ip = host.find_first_not_of("0123456789.") == std::string::npos
                    || host.find(':') != std::string::npos;
    add_ext(x.get(), signer, NID_subject_alt_name,
            (ip ? "IP:" : "DNS:") + host);
  }
  if (X509_sign(x.get(), issuer_key, EVP_sha256()) == 0)
    fail("cannot sign the certificate of " + cn);
  return x;
}

std::string pem_of(X509* x) {
  bio_ptr b{BIO_new(BIO_s_mem())};
  if (!PEM_write_bio_X509(b.get(), x))
    fail("cannot write a certificate");
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return {data, static_cast<std::size_t>(n)};
}

std::string pem_of(EVP_PKEY* k) {
  bio_ptr b{BIO_new(BIO_s_mem())};
  if (!PEM_write_bio_PrivateKey(b.get(), k, nullptr, nullptr, 0, nullptr,
                                nullptr))
    fail("cannot write a key");
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return {data, static_cast<std::size_t>(n)};
}

x509_ptr read_certificate(const std::string& path) {
  bio_ptr b{BIO_new_file(path.c_str(), "r")};
  if (!b)
    throw std::runtime_error("cannot read " + path);
  x509_ptr x{PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr)};
  if (!x)
    throw std::runtime_error(path + " holds no PEM certificate ("
                             + openssl_error() + ")");
  return x;
}

key_ptr read_key(const std::string& path) {
  bio_ptr b{BIO_new_file(path.c_str(), "r")};
  if (!b)
    throw std::runtime_error("cannot read " + path);
  key_ptr k{PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr)};
  if (!k)
    throw std::runtime_error(path + " holds no PEM private key ("
                             + openssl_error() + ")");
  return k;
}

std::string common_name(X509* x) {
  char buf[256] = {0};
  X509_NAME_get_text_by_NID(X509_get_subject_name(x), NID_commonName, buf,
                            sizeof buf);
  return buf;
}

} // namespace

tls_files tls_files_in(const std::string& dir, const std::string& node) {
  const fs::path d{dir};
  return {(d / "ca.pem").string(), (d / (node + ".pem")).string(),
          (d / (node + ".key")).string()};
}

certificates_made make_certificates(const std::string& dir,
                                    const std::vector<tls_node>& nodes,
                                    int days) {
  if (days < 1)
    throw std::runtime_error("a certificate must be valid for at least a day");
  fs::create_directories(dir);
  certificates_made out;
  const auto ca_pem = (fs::path{dir} / "ca.pem").string();
  const auto ca_key = (fs::path{dir} / "ca.key").string();
  x509_ptr ca;
  key_ptr ca_k;
  if (fs::exists(ca_pem) && fs::exists(ca_key)) {
    ca = read_certificate(ca_pem);
    ca_k = read_key(ca_key);
    if (X509_check_private_key(ca.get(), ca_k.get()) != 1)
      throw std::runtime_error(ca_key + " is not the key of " + ca_pem);
  } else {
    ca_k = new_key();
    ca = new_certificate("darwin deployment CA", ca_k.get(), nullptr,
                         ca_k.get(), days, {});
    write_file_atomically(ca_key, pem_of(ca_k.get()), 0600);
    write_file_atomically(ca_pem, pem_of(ca.get()));
    out.new_ca = true;
    out.written = {ca_pem, ca_key};
  }
  for (const auto& n : nodes) {
    if (n.name.empty() || n.name == "ca")
      throw std::runtime_error("a node's certificate needs a name other than "
                               "'ca'");
    auto k = new_key();
    auto x = new_certificate(n.name, k.get(), ca.get(), ca_k.get(), days,
                             n.host.empty() ? "127.0.0.1" : n.host);
    const auto f = tls_files_in(dir, n.name);
    write_file_atomically(f.key, pem_of(k.get()), 0600);
    write_file_atomically(f.cert, pem_of(x.get()));
    out.written.push_back(f.cert);
    out.written.push_back(f.key);
  }
  return out;
}

std::string check_tls_files(const tls_files& f, const std::string& node) {
  try {
    for (const auto* p : {&f.ca, &f.cert, &f.key})
      if (!fs::exists(*p))
        return *p + " does not exist (make the files with 'darwin certs')";
    struct stat st {};
    if (::stat(f.key.c_str(), &st) == 0 && (st.st_mode & 077) != 0)
      return f.key + " is readable by others: chmod 600 " + f.key;
    auto ca = read_certificate(f.ca);
    auto cert = read_certificate(f.cert);
    auto key = read_key(f.key);
    if (X509_check_private_key(cert.get(), key.get()) != 1)
      return f.key + " is not the key of " + f.cert;
    if (const auto cn = common_name(cert.get()); cn != node)
      return f.cert + " is the certificate of node '" + cn + "', not '" + node
             + "'";
    std::unique_ptr<X509_STORE, store_free> store{X509_STORE_new()};
    X509_STORE_add_cert(store.get(), ca.get());
    std::unique_ptr<X509_STORE_CTX, store_ctx_free> ctx{X509_STORE_CTX_new()};
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1)
      return f.cert + " does not verify against the CA " + f.ca + ": "
             + X509_verify_cert_error_string(
               X509_STORE_CTX_get_error(ctx.get()));
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

} // namespace darwin::io
