/// @file
/// Request/response latency between darwin nodes, side by side in one run:
/// in-process, across processes over loopback, and across processes over
/// TLS (CAF's OpenSSL module, certificates from io::make_certificates),
/// each with CAF's scheduler defaults and with darwin's (tune_for_latency);
/// beside them the floors a request cannot beat on this machine: a TCP
/// round trip between two processes, and the same with a hand-over to a
/// second thread on each side (what one thread hop costs). Then the time
/// from kill -9 of a node to its peer's notice, and an RGB-D frame grabbed
/// across the link.
///
/// The responder is a node's directory (its `ping`, answered with a
/// service_info); the requester an event-based actor sending one request at
/// a time. Every server and every client is a child process forked from
/// this one, which starts no thread; the rounds alternate the profiles.
///
///   build/tests/bench/bench_nodes [round trips, default 20000]

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <mutex>
#include <signal.h>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <caf/actor_system.hpp>
#include <caf/defaults.hpp>
#include <caf/event_based_actor.hpp>
#include <caf/io/middleman.hpp>
#include <caf/openssl/all.hpp>
#include <caf/scoped_actor.hpp>

#include "actors/deployment.hpp"
#include "actors/node.hpp"
#include "io/net/tls.hpp"
#include "io/vision/frame_pack.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace {

using namespace darwin;
using clock_type = std::chrono::steady_clock;

// CAF's own defaults, or darwin's (a node_config starts from those).
enum class profile { caf, darwin };

struct bench_config : node_config {
  bench_config(const std::string& tls_dir, const std::string& node, profile p) {
    load<caf::io::middleman>();
    set("scheduler.max-threads", 2);
    set("middleman.heartbeat-interval",
        caf::timespan{std::chrono::milliseconds(500)});
    set("middleman.connection-timeout", caf::timespan{std::chrono::seconds(2)});
    if (p == profile::caf) {
      set("work-stealing.moderate-poll-attempts",
          caf::defaults::work_stealing::moderate_poll_attempts);
      set("middleman.workers", caf::defaults::middleman::workers);
    }
    if (!tls_dir.empty()) {
      auto f = io::tls_files_in(tls_dir, node);
      openssl_cafile = f.ca;
      openssl_certificate = f.cert;
      openssl_key = f.key;
      load<caf::openssl::manager>();
    }
  }
};

void append(std::vector<double>& to, const std::vector<double>& xs) {
  to.insert(to.end(), xs.begin(), xs.end());
}

double median_of(std::vector<double> xs) {
  if (xs.empty())
    return 0;
  std::sort(xs.begin(), xs.end());
  return xs[xs.size() / 2];
}

node_context_ptr context(const std::string& node) {
  auto c = std::make_shared<node_context>();
  c->node = node;
  return c;
}

// No frame codec: RGB-D frames cross the link raw.
constexpr int raw_frames = -1;

// A child process serving a directory on `port` until it is killed; its
// RGB-D frames leave packed with colour quality `codec` (raw_frames: raw).
pid_t serve(uint16_t port, const std::string& tls_dir, profile p,
            int codec = raw_frames) {
  const pid_t pid = fork();
  if (pid != 0)
    return pid;
  if (codec != raw_frames)
    install_frame_codec(codec);
  bench_config cfg{tls_dir, "server", p};
  caf::actor_system sys{cfg};
  // The directory of a node with the simulated cell: its world renders the
  // RGB-D frames the client grabs across the link.
  auto ctx = std::make_shared<node_context>();
  ctx->node = "server";
  ctx->actors = {"world"};
  auto dir = start_node(sys, ctx, {"world"}).directory;
  auto ok = tls_dir.empty()
              ? sys.middleman().publish(dir, port, "127.0.0.1", true)
              : caf::openssl::publish(dir, port, "127.0.0.1", true);
  if (!ok) {
    std::fprintf(stderr, "server: cannot publish on %u: %s\n", port,
                 caf::to_string(ok.error()).c_str());
    _exit(1);
  }
  for (;;)
    pause();
}

// -- floors: the same round trip without CAF ---------------------------------

// Hands a token to a second thread and waits for it to come back: two
// wake-ups through a condition variable, as an enqueue to a sleeping
// worker and its answer cost.
class hand_over {
public:
  hand_over()
    : thread_([this] {
      std::unique_lock<std::mutex> g{m_};
      for (;;) {
        cv_.wait(g, [&] { return state_ != 0; });
        if (state_ < 0)
          return;
        state_ = 0;
        cv_.notify_all();
      }
    }) {}
  void once() {
    std::unique_lock<std::mutex> g{m_};
    state_ = 1;
    cv_.notify_all();
    cv_.wait(g, [&] { return state_ == 0; });
  }
  ~hand_over() {
    {
      std::lock_guard<std::mutex> g{m_};
      state_ = -1;
    }
    cv_.notify_all();
    thread_.join();
  }

private:
  std::mutex m_;
  std::condition_variable cv_;
  int state_ = 0;
  std::thread thread_;
};

// A 64-byte request and its 64-byte answer over TCP on loopback (Nagle
// off, blocking sockets) between this process's child and a grandchild
// echoing it; with `hops`, each side hands every message over to a second
// thread first. Returns the round trips in us.
std::vector<double> tcp_floor(uint16_t port, int hops, int n) {
  const int one = 1;
  const int ls = socket(AF_INET, SOCK_STREAM, 0);
  setsockopt(ls, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(ls, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0
      || listen(ls, 1) != 0) {
    std::fprintf(stderr, "floor: cannot listen on %u\n", port);
    std::exit(1);
  }
  char buf[64] = {};
  const pid_t echo = fork();
  if (echo == 0) {
    const int c = accept(ls, nullptr, nullptr);
    setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    hand_over h;
    while (recv(c, buf, sizeof buf, MSG_WAITALL) == sizeof buf) {
      for (int k = 0; k < hops; ++k)
        h.once();
      send(c, buf, sizeof buf, 0);
    }
    _exit(0);
  }
  close(ls);
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  setsockopt(s, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  std::vector<double> us;
  {
    hand_over h;
    for (int i = 0; i < n; ++i) {
      const auto t0 = clock_type::now();
      for (int k = 0; k < hops; ++k)
        h.once();
      send(s, buf, sizeof buf, 0);
      if (recv(s, buf, sizeof buf, MSG_WAITALL) != sizeof buf)
        break;
      us.push_back(
        std::chrono::duration<double, std::micro>(clock_type::now() - t0)
          .count());
    }
  }
  close(s);
  waitpid(echo, nullptr, 0);
  return us;
}

// -- CAF ---------------------------------------------------------------------

struct pinger_state {
  int left = 0;
  clock_type::time_point sent;
  std::vector<double> us;
  std::promise<std::vector<double>> done;
};

void next(caf::stateful_actor<pinger_state>* self, directory_actor to) {
  auto& st = self->state;
  if (st.left-- == 0) {
    st.done.set_value(std::move(st.us));
    self->quit();
    return;
  }
  st.sent = clock_type::now();
  self->request(to, std::chrono::seconds(10), ping_atom::value)
    .then(
      [self, to](service_info&) {
        auto& s = self->state;
        s.us.push_back(
          std::chrono::duration<double, std::micro>(clock_type::now() - s.sent)
            .count());
        next(self, to);
      },
      [self](caf::error& e) {
        std::fprintf(stderr, "ping failed: %s\n", describe(e).c_str());
        self->state.done.set_value({});
        self->quit();
      });
}

std::vector<double> ping_many(caf::actor_system& sys, directory_actor to,
                              int n) {
  std::promise<std::vector<double>> p;
  auto f = p.get_future();
  sys.spawn([&p, to, n](caf::stateful_actor<pinger_state>* self) {
    self->state.left = n;
    self->state.us.reserve(static_cast<std::size_t>(n));
    self->state.done = std::move(p);
    next(self, to);
    return caf::behavior{[](int) {}};
  });
  return f.get();
}

struct row {
  const char* what;
  double median = 0, p95 = 0, mean = 0;
};

row summary(const char* what, std::vector<double> xs) {
  row r{what};
  if (xs.empty())
    return r;
  std::sort(xs.begin(), xs.end());
  r.median = xs[xs.size() / 2];
  r.p95 = xs[xs.size() * 95 / 100];
  double sum = 0;
  for (double x : xs)
    sum += x;
  r.mean = sum / static_cast<double>(xs.size());
  return r;
}

template <class Connect>
directory_actor connect_retrying(Connect connect) {
  for (int k = 0; k < 200; ++k) {
    if (auto d = connect())
      return *d;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  std::fprintf(stderr, "cannot connect to the server\n");
  std::exit(1);
}

using series = std::vector<std::vector<double>>;

// Runs `measure` in a child process and returns what it measured, sent
// back through a pipe (this process starts no thread: every actor system
// and every floor lives in a child).
template <class Measure>
series in_child(Measure measure) {
  int fds[2];
  if (pipe(fds) != 0) {
    std::perror("pipe");
    std::exit(1);
  }
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    for (const auto& xs : measure()) {
      const uint64_t n = xs.size();
      if (write(fds[1], &n, sizeof n) != sizeof n
          || write(fds[1], xs.data(), n * sizeof(double))
               != static_cast<ssize_t>(n * sizeof(double)))
        _exit(1);
    }
    _exit(0);
  }
  close(fds[1]);
  auto read_all = [&](void* to, std::size_t bytes) {
    auto* p = static_cast<char*>(to);
    while (bytes > 0) {
      const ssize_t k = read(fds[0], p, bytes);
      if (k <= 0)
        return false;
      p += k;
      bytes -= static_cast<std::size_t>(k);
    }
    return true;
  };
  series out;
  uint64_t n = 0;
  while (read_all(&n, sizeof n)) {
    std::vector<double> xs(n);
    if (!read_all(xs.data(), n * sizeof(double)))
      break;
    out.push_back(std::move(xs));
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "a measuring child failed\n");
    std::exit(1);
  }
  return out;
}

struct ports {
  uint16_t plain, tls;
};

// One client process: `n` pings each to a directory in this process, to
// the plain server and to the TLS server, after 1000 of each to warm up.
series ping_round(const std::string& tls_dir, profile p, ports to, int n) {
  bench_config cfg{tls_dir, "client", p};
  caf::actor_system sys{cfg};
  auto local = spawn_directory(sys, context("client"));
  auto remote = connect_retrying([&] {
    return sys.middleman().remote_actor<directory_actor>("127.0.0.1", to.plain);
  });
  auto secure = connect_retrying([&] {
    return caf::openssl::remote_actor<directory_actor>(sys, "127.0.0.1",
                                                       to.tls);
  });
  for (const auto& d : {local, remote, secure})
    ping_many(sys, d, 1000);
  series out;
  for (const auto& d : {local, remote, secure})
    out.push_back(ping_many(sys, d, n));
  caf::anon_send_exit(local, caf::exit_reason::user_shutdown);
  return out;
}

// An RGB-D frame (640x480 colour + depth, rendered by the world) grabbed
// from a world in this process and from the servers', across the link
// (raw, packed with JPEG colour at 90, packed lossless), in turn; then
// kill -9 of the first server and the time until its down message here.
// Returns {in-process ms, raw ms, JPEG ms, lossless ms, {bytes raw, JPEG,
// lossless}, {notice ms}, {pack ms, unpack ms of JPEG 90, of lossless}}.
series frames_and_notice(const std::string& tls_dir,
                         const std::vector<uint16_t>& to, pid_t server) {
  install_frame_codec(90); // to unpack what the packing servers send
  bench_config cfg{tls_dir, "client", profile::darwin};
  caf::actor_system sys{cfg};
  std::vector<directory_actor> remotes;
  for (uint16_t port : to)
    remotes.push_back(connect_retrying([&] {
      return sys.middleman().remote_actor<directory_actor>("127.0.0.1", port);
    }));
  auto wctx = std::make_shared<node_context>();
  wctx->node = "client-cell";
  wctx->actors = {"world"};
  auto cell = start_node(sys, wctx, {"world"});
  auto world_of = [&](const directory_actor& d) {
    world_actor w;
    for (int k = 0; k < 200 && !w; ++k) {
      caf::scoped_actor s{sys};
      s->request(d, std::chrono::seconds(10), lookup_atom::value,
                 std::string{"world"})
        .receive([&](caf::actor& a) { w = caf::actor_cast<world_actor>(a); },
                 [](caf::error&) {});
      if (!w)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return w;
  };
  rgbd_image last;
  auto grab_ms = [&](const world_actor& w, int frames) {
    caf::scoped_actor s{sys};
    std::vector<double> ms;
    for (int k = 0; k < frames; ++k) {
      const auto t0 = clock_type::now();
      s->request(w, std::chrono::seconds(30), grab_atom::value)
        .receive([&](rgbd_image& img) { last = std::move(img); },
                 [](caf::error& e) {
                   std::fprintf(stderr, "grab: %s\n", describe(e).c_str());
                 });
      ms.push_back(
        std::chrono::duration<double, std::milli>(clock_type::now() - t0)
          .count());
    }
    return ms;
  };
  std::vector<world_actor> worlds{world_of(cell.directory)};
  for (const auto& r : remotes)
    worlds.push_back(world_of(r));
  series out(worlds.size());
  for (const auto& w : worlds)
    grab_ms(w, 3);
  for (int round = 0; round < 10; ++round) // 30 grabs each, in turn
    for (std::size_t k = 0; k < worlds.size(); ++k)
      append(out[k], grab_ms(worlds[k], 3));
  // What each form puts on the wire, and the codec's own time.
  std::vector<double> bytes{
    static_cast<double>(last.colour_bgr.size() + 2 * last.depth.size())};
  std::vector<double> codec_ms; // pack, unpack: JPEG 90, then lossless
  for (int quality : {90, 0}) {
    std::vector<double> pack_ms, unpack_ms;
    io::frame_pack_options o;
    o.colour_quality = quality;
    std::vector<uint8_t> blob;
    for (int k = 0; k < 10; ++k) {
      blob.clear();
      const auto t0 = clock_type::now();
      io::pack_frame(last.info.width_px, last.info.height_px, last.colour_bgr,
                     last.depth, o, blob);
      const auto t1 = clock_type::now();
      std::vector<uint8_t> bgr;
      std::vector<uint16_t> depth;
      io::unpack_frame(blob.data(), blob.size(), last.info.width_px,
                       last.info.height_px, bgr, depth);
      const auto t2 = clock_type::now();
      pack_ms.push_back(
        std::chrono::duration<double, std::milli>(t1 - t0).count());
      unpack_ms.push_back(
        std::chrono::duration<double, std::milli>(t2 - t1).count());
    }
    codec_ms.push_back(median_of(pack_ms));
    codec_ms.push_back(median_of(unpack_ms));
    bytes.push_back(static_cast<double>(blob.size()));
  }
  out.push_back(bytes);
  caf::anon_send_exit(cell.root, caf::exit_reason::user_shutdown);
  caf::scoped_actor self{sys};
  self->monitor(remotes.front());
  const auto t0 = clock_type::now();
  kill(server, SIGKILL);
  double notice_ms = -1;
  self->receive([&](caf::down_msg&) {
    notice_ms =
      std::chrono::duration<double, std::milli>(clock_type::now() - t0).count();
  });
  out.push_back({notice_ms});
  out.push_back(codec_ms);
  return out;
}

} // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
  const auto tls_dir = (std::filesystem::temp_directory_path()
                        / ("darwin_bench_nodes_" + std::to_string(getpid())))
                         .string();
  io::make_certificates(tls_dir,
                        {{"server", "127.0.0.1"}, {"client", "127.0.0.1"}});
  const auto base = static_cast<uint16_t>(21000 + getpid() % 1000);
  const ports caf_ports{base, static_cast<uint16_t>(base + 1000)};
  const ports darwin_ports{static_cast<uint16_t>(base + 1),
                           static_cast<uint16_t>(base + 1001)};
  const std::vector<pid_t> servers{
    serve(caf_ports.plain, "", profile::caf),
    serve(caf_ports.tls, tls_dir, profile::caf),
    serve(darwin_ports.plain, "", profile::darwin),
    serve(darwin_ports.tls, tls_dir, profile::darwin),
    serve(static_cast<uint16_t>(base + 2000), "", profile::darwin, 90),
    serve(static_cast<uint16_t>(base + 2001), "", profile::darwin, 0)};
  // Two rounds, the profiles and the floors in turn.
  series caf(3), darwin(3), floor(2);
  for (int round = 0; round < 2; ++round) {
    auto a = in_child(
      [&] { return ping_round(tls_dir, profile::caf, caf_ports, n / 2); });
    auto b = in_child([&] {
      return ping_round(tls_dir, profile::darwin, darwin_ports, n / 2);
    });
    for (std::size_t k = 0; k < 3; ++k) {
      append(caf[k], a.at(k));
      append(darwin[k], b.at(k));
    }
    for (int hops = 0; hops < 2; ++hops) {
      const auto port = static_cast<uint16_t>(base + 2 + round * 2 + hops);
      append(
        floor[static_cast<std::size_t>(hops)],
        in_child([&] { return series{tcp_floor(port, hops, n / 2)}; }).at(0));
    }
  }
  auto extra = in_child([&] {
    return frames_and_notice(tls_dir,
                             {darwin_ports.plain,
                              static_cast<uint16_t>(base + 2000),
                              static_cast<uint16_t>(base + 2001)},
                             servers[2]);
  });
  for (pid_t pid : servers) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  std::filesystem::remove_all(tls_dir);
  std::printf("request/response (ping -> service_info), %d round trips "
              "each, one at a time, two rounds in turn:\n",
              n);
  std::printf("  %-36s %10s %10s %10s\n", "", "median us", "p95 us", "mean us");
  auto line = [](const char* what, const std::vector<double>& xs) {
    auto r = summary(what, xs);
    std::printf("  %-36s %10.1f %10.1f %10.1f\n", r.what, r.median, r.p95,
                r.mean);
    return r.median;
  };
  const double wire = line("TCP, two processes (the floor)", floor[0]);
  const double hop = line("TCP + a thread hand-over each side", floor[1]);
  const char* names[] = {"in-process", "cross-process, loopback",
                         "cross-process, loopback, TLS"};
  std::vector<double> m_caf, m_darwin;
  for (std::size_t k = 0; k < 3; ++k) {
    m_caf.push_back(
      line((std::string{names[k]} + ", CAF defaults").c_str(), caf[k]));
    m_darwin.push_back(
      line((std::string{names[k]} + ", darwin").c_str(), darwin[k]));
  }
  std::printf("  a hand-over each side adds %.1f us to the floor; darwin's "
              "cross-process request is %.1f hand-over pairs above it\n",
              hop - wire, (m_darwin[1] - wire) / (hop - wire));
  std::printf("  darwin / CAF defaults (median): plain %.2f, TLS %.2f\n",
              m_darwin[1] / m_caf[1], m_darwin[2] / m_caf[2]);
  std::printf("  TLS / plain (median): CAF defaults %.2f, darwin %.2f\n",
              m_caf[2] / m_caf[1], m_darwin[2] / m_darwin[1]);
  std::printf("kill -9 of the peer -> down message here: %.2f ms\n",
              extra.at(5).at(0));
  const auto& bytes = extra.at(4);
  std::printf("an RGB-D frame (640x480, rendered by the world service), 30 "
              "grabs each, in turn:\n");
  const char* forms[] = {"in-process", "cross-process, raw",
                         "cross-process, JPEG 90 + depth",
                         "cross-process, lossless (default)"};
  const double on_wire[] = {0, bytes.at(0), bytes.at(1), bytes.at(2)};
  for (std::size_t k = 0; k < 4; ++k) {
    auto r = summary(forms[k], extra.at(k));
    std::printf("  %-32s %8.2f ms median %8.2f ms p95", r.what, r.median,
                r.p95);
    if (k > 0)
      std::printf("  %.3f MB on the wire, +%.2f ms", on_wire[k] / 1e6,
                  r.median - summary("", extra.at(0)).median);
    std::printf("\n");
  }
  std::printf("  the codec alone, median of 10: JPEG 90 pack %.2f ms, "
              "unpack %.2f ms; lossless pack %.2f ms, unpack %.2f ms\n",
              extra.at(6).at(0), extra.at(6).at(1), extra.at(6).at(2),
              extra.at(6).at(3));
  return 0;
}
