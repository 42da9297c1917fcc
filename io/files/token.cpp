#include "io/files/token.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

#include <sys/random.h>
#include <sys/stat.h>

#include "io/files/atomic_file.hpp"

namespace darwin::io {

namespace fs = std::filesystem;

std::string default_token_path() {
  if (const char* p = std::getenv("DARWIN_TOKEN_FILE"); p && *p)
    return p;
  fs::path base;
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x)
    base = x;
  else if (const char* h = std::getenv("HOME"); h && *h)
    base = fs::path{h} / ".config";
  else
    base = ".";
  return (base / "darwin" / "controller.token").string();
}

std::string read_token(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw std::runtime_error("token file '" + path
                             + "': " + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    throw std::runtime_error("token file '" + path + "' is not a regular file");
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", st.st_mode & 07777);
    throw std::runtime_error("token file '" + path
                             + "' may be read by others (mode " + mode
                             + "): 'chmod 600 " + path + "'");
  }
  auto text = read_file(path);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos)
    throw std::runtime_error("token file '" + path + "' is empty");
  const auto end = text.find_first_of(" \t\r\n", first);
  auto token = text.substr(first, end - first);
  if (end != std::string::npos
      && text.find_first_not_of(" \t\r\n", end) != std::string::npos)
    throw std::runtime_error("token file '" + path
                             + "' holds more than one word");
  if (token.size() < min_token_length)
    throw std::runtime_error(
      "token file '" + path + "' holds a token of "
      + std::to_string(token.size()) + " characters, which can be guessed: "
      + "use at least " + std::to_string(min_token_length)
      + " (remove the file and darwin writes one of 32 random hex digits, "
        "or 'head -c 16 /dev/urandom | od -An -tx1 | tr -d \" \\n\"')");
  return token;
}

std::string ensure_token(const std::string& path) {
  if (fs::exists(path))
    return read_token(path);
  const auto dir = fs::path(path).parent_path();
  if (!dir.empty() && !fs::exists(dir)) {
    fs::create_directories(dir);
    fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace);
  }
  unsigned char raw[16];
  if (::getrandom(raw, sizeof raw, 0) != static_cast<ssize_t>(sizeof raw))
    throw std::runtime_error("no random bytes for a token: "
                             + std::string(std::strerror(errno)));
  static const char* hex = "0123456789abcdef";
  std::string token;
  for (unsigned char b : raw) {
    token += hex[b >> 4];
    token += hex[b & 15];
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0)
    throw std::runtime_error("cannot create token file '" + path
                             + "': " + std::strerror(errno));
  const std::string line = token + "\n";
  const bool ok =
    ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size())
    && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok)
    throw std::runtime_error("cannot write token file '" + path + "'");
  return token;
}

bool same_token(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i)
    diff |= static_cast<unsigned char>((i < a.size() ? a[i] : 0)
                                       ^ (i < b.size() ? b[i] : 0));
  return diff == 0 && !a.empty();
}

} // namespace darwin::io
