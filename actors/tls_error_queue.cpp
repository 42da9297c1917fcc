/// @file
/// OpenSSL requires the calling thread's error queue to be empty before
/// each TLS I/O call (SSL_get_error(3): "The current thread's error queue
/// must be empty before the TLS/SSL I/O operation is attempted, or
/// SSL_get_error() will not work reliably"). CAF 0.17's TLS sessions
/// (libcaf_openssl) never empty it: after one failed handshake on the
/// middleman's thread (a peer with a certificate of another CA), the next
/// read of any healthy session on that thread finds the stale error,
/// SSL_get_error says SSL_ERROR_SSL and CAF drops the link.
///
/// So this executable defines the four TLS I/O calls CAF makes: each
/// empties the queue and calls OpenSSL's own (found with dlsym(RTLD_NEXT)).
/// Definitions in the executable come before libssl's for every shared
/// library that calls them, libcaf_openssl included. docs/distribution.md,
/// Authenticated links, says what this mends; tests/processes/tls_test.sh
/// checks that a good link stays up beside a refused peer.

#include <dlfcn.h>

#include <openssl/err.h>
#include <openssl/ssl.h>

namespace {

template <class F>
F real(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

} // namespace

extern "C" {

int SSL_read(SSL* ssl, void* buf, int num) {
  static const auto next = real<int (*)(SSL*, void*, int)>("SSL_read");
  ERR_clear_error();
  return next(ssl, buf, num);
}

int SSL_write(SSL* ssl, const void* buf, int num) {
  static const auto next = real<int (*)(SSL*, const void*, int)>("SSL_write");
  ERR_clear_error();
  return next(ssl, buf, num);
}

int SSL_connect(SSL* ssl) {
  static const auto next = real<int (*)(SSL*)>("SSL_connect");
  ERR_clear_error();
  return next(ssl);
}

int SSL_accept(SSL* ssl) {
  static const auto next = real<int (*)(SSL*)>("SSL_accept");
  ERR_clear_error();
  return next(ssl);
}

} // extern "C"
