#include "io/process/child_process.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <thread>
#include <unistd.h>
#include <utility>

#include <sys/wait.h>

namespace darwin::io {

child_process::child_process(child_process&& other) noexcept
  : pid_(std::exchange(other.pid_, -1))
  , out_(std::exchange(other.out_, -1))
  , partial_(std::move(other.partial_)) {}

child_process& child_process::operator=(child_process&& other) noexcept {
  if (this != &other) {
    if (out_ >= 0)
      close(out_);
    pid_ = std::exchange(other.pid_, -1);
    out_ = std::exchange(other.out_, -1);
    partial_ = std::move(other.partial_);
  }
  return *this;
}

child_process::~child_process() {
  if (out_ >= 0)
    close(out_);
}

void child_process::start(const std::vector<std::string>& args, bool terminal) {
  if (args.empty())
    throw std::runtime_error("child_process: no program to start");
  if (running())
    throw std::runtime_error("child_process: " + args[0] + " started while pid "
                             + std::to_string(pid_) + " still runs");
  if (out_ >= 0) {
    close(out_);
    out_ = -1;
  }
  partial_.clear();
  int fds[2] = {-1, -1};
  if (!terminal && pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string{"pipe: "} + std::strerror(errno));
  // Built before fork: the child only calls what is safe after it.
  std::vector<char*> argv;
  for (const auto& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    if (!terminal) {
      close(fds[0]);
      close(fds[1]);
    }
    throw std::runtime_error(std::string{"fork: "} + std::strerror(e));
  }
  if (pid == 0) {
    // The child: default signal mask and dispositions.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    std::signal(SIGPIPE, SIG_DFL);
    if (!terminal) {
      dup2(fds[1], 1);
      dup2(fds[1], 2);
      const int null_fd = open("/dev/null", O_RDONLY);
      if (null_fd >= 0)
        dup2(null_fd, 0);
      setpgid(0, 0);
    }
    execv(argv[0], argv.data());
    std::fprintf(stderr, "cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  if (!terminal) {
    close(fds[1]);
    // Non-blocking on this side only: drain reads what is there and
    // returns (the child's writes still block on a full pipe).
    fcntl(fds[0], F_SETFL, fcntl(fds[0], F_GETFL) | O_NONBLOCK);
    out_ = fds[0];
  }
  pid_ = pid;
}

void child_process::drain(const std::function<void(const std::string&)>& line) {
  if (out_ < 0)
    return;
  char buf[4096];
  for (;;) {
    const ssize_t got = read(out_, buf, sizeof buf);
    if (got < 0 && errno == EINTR)
      continue;
    if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
      return;       // nothing more now
    if (got <= 0) { // the end of its output (or a broken pipe)
      if (!partial_.empty())
        line(std::exchange(partial_, {}));
      close(out_);
      out_ = -1;
      return;
    }
    partial_.append(buf, static_cast<std::size_t>(got));
    for (auto nl = partial_.find('\n'); nl != std::string::npos;
         nl = partial_.find('\n')) {
      line(partial_.substr(0, nl));
      partial_.erase(0, nl + 1);
    }
  }
}

bool child_process::reap(int& status) {
  if (pid_ <= 0)
    return false;
  if (waitpid(pid_, &status, WNOHANG) != pid_)
    return false;
  pid_ = -1;
  return true;
}

void child_process::wait(int& status) {
  if (pid_ <= 0)
    return;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
}

void child_process::signal(int sig) const {
  if (pid_ > 0)
    kill(pid_, sig);
}

std::string exit_text(int status) {
  if (WIFEXITED(status))
    return "exited with " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return std::string{"killed by signal "} + std::to_string(WTERMSIG(status))
           + " (" + strsignal(WTERMSIG(status)) + ")";
  return "ended";
}

void stop_children(
  std::vector<child_process*> children, std::chrono::milliseconds grace,
  const std::function<void(std::size_t, const std::string&)>& line,
  const std::function<void(std::size_t)>& killed) {
  for (auto* c : children)
    c->signal(SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  for (;;) {
    bool left = false;
    for (std::size_t k = 0; k < children.size(); ++k) {
      auto* c = children[k];
      if (!c->running())
        continue;
      int status = 0;
      if (c->reap(status))
        c->drain([&](const std::string& l) { line(k, l); });
      else
        left = true;
    }
    if (!left)
      return;
    if (std::chrono::steady_clock::now() > deadline) {
      for (std::size_t k = 0; k < children.size(); ++k) {
        auto* c = children[k];
        if (!c->running())
          continue;
        killed(k);
        c->signal(SIGKILL);
        int status = 0;
        c->wait(status);
        c->drain([&](const std::string& l) { line(k, l); });
      }
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string self_executable() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec)
    throw std::runtime_error("cannot find this program's executable: "
                             + ec.message());
  return p.string();
}

} // namespace darwin::io
