#pragma once
// Test helper: a plain blocking TCP client of a loopback port (no Asio), so
// tests see the server exactly as a foreign client would.
#include <string>
#include <unistd.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>

namespace darwin::test {

/// A blocking loopback client with a 20 s receive limit (a listener that
/// stopped accepting shows as an empty reply, not a hang).
struct raw_client {
  int fd = -1;
  explicit raw_client(uint16_t port) {
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0)
      return;
    timeval tv{20, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd);
      fd = -1;
    }
  }
  ~raw_client() {
    if (fd >= 0)
      ::close(fd);
  }
  bool send(const std::string& text) {
    std::size_t done = 0;
    while (done < text.size()) {
      auto n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
      if (n <= 0)
        return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }
  std::string line() {
    std::string out;
    char c = 0;
    while (::read(fd, &c, 1) == 1 && c != '\n')
      out += c;
    return out;
  }
};

} // namespace darwin::test
