// A program that uses darwin's TLS links links darwin::tls_error_queue:
// OpenSSL's four TLS I/O calls are then this executable's own (they empty
// the error queue first, actors/tls_error_queue.cpp), before libssl's.
//   tls_consumer   (prints "SSL_read: this executable's")
#include <cstdio>
#include <dlfcn.h>

#include <openssl/ssl.h>

int main() {
  // As a node does: libssl is in use (loaded, initialised).
  OPENSSL_init_ssl(0, nullptr);
  void* first = dlsym(RTLD_DEFAULT, "SSL_read");
  void* mine = reinterpret_cast<void*>(&SSL_read);
  void* libssl = dlsym(RTLD_NEXT, "SSL_read");
  const bool interposed = first == mine && libssl != nullptr && libssl != mine;
  std::printf("SSL_read: %s\n",
              interposed ? "this executable's" : "libssl's (not interposed)");
  return interposed ? 0 : 1;
}
