/// @file
/// Request/response latency between darwin nodes, side by side in one run:
/// in-process, across processes over loopback, and across processes over
/// TLS (CAF's OpenSSL module, certificates from io::make_certificates);
/// then the time from kill -9 of a node to its peer's notice.
///
/// The responder is a node's directory (its `ping`, answered with a
/// service_info); the requester an event-based actor sending one request at
/// a time. Each server is a child process forked before any actor system.
///
///   build/tests/bench/bench_nodes [round trips, default 20000]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <signal.h>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <sys/wait.h>

#include <caf/actor_system.hpp>
#include <caf/event_based_actor.hpp>
#include <caf/io/middleman.hpp>
#include <caf/openssl/all.hpp>
#include <caf/scoped_actor.hpp>

#include "actors/node.hpp"
#include "io/net/tls.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

namespace {

using namespace darwin;
using clock_type = std::chrono::steady_clock;

struct bench_config : node_config {
  bench_config(const std::string& tls_dir, const std::string& node) {
    load<caf::io::middleman>();
    set("scheduler.max-threads", 2);
    set("middleman.heartbeat-interval",
        caf::timespan{std::chrono::milliseconds(500)});
    set("middleman.connection-timeout", caf::timespan{std::chrono::seconds(2)});
    if (!tls_dir.empty()) {
      auto f = io::tls_files_in(tls_dir, node);
      openssl_cafile = f.ca;
      openssl_certificate = f.cert;
      openssl_key = f.key;
      load<caf::openssl::manager>();
    }
  }
};

node_context_ptr context(const std::string& node) {
  auto c = std::make_shared<node_context>();
  c->node = node;
  return c;
}

// A child process serving a directory on `port` until it is killed.
pid_t serve(uint16_t port, const std::string& tls_dir) {
  const pid_t pid = fork();
  if (pid != 0)
    return pid;
  bench_config cfg{tls_dir, "server"};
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

} // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
  const auto tls_dir = (std::filesystem::temp_directory_path()
                        / ("darwin_bench_nodes_" + std::to_string(getpid())))
                         .string();
  io::make_certificates(tls_dir,
                        {{"server", "127.0.0.1"}, {"client", "127.0.0.1"}});
  const uint16_t plain_port = static_cast<uint16_t>(21000 + getpid() % 1000);
  const uint16_t tls_port = static_cast<uint16_t>(plain_port + 1000);
  // Fork the servers before this process starts any thread.
  const pid_t plain = serve(plain_port, "");
  const pid_t tls = serve(tls_port, tls_dir);
  std::vector<row> rows;
  std::vector<row> frames;
  std::size_t frame_bytes = 0;
  double notice_ms = -1;
  {
    bench_config cfg{tls_dir, "client"};
    caf::actor_system sys{cfg};
    auto local = spawn_directory(sys, context("client"));
    auto remote = connect_retrying([&] {
      return sys.middleman().remote_actor<directory_actor>("127.0.0.1",
                                                           plain_port);
    });
    auto secure = connect_retrying([&] {
      return caf::openssl::remote_actor<directory_actor>(sys, "127.0.0.1",
                                                         tls_port);
    });
    // Warm up, then measure each side by side, twice, interleaved.
    ping_many(sys, local, 1000);
    ping_many(sys, remote, 1000);
    ping_many(sys, secure, 1000);
    std::vector<double> in, cross, over_tls;
    for (int round = 0; round < 2; ++round) {
      auto a = ping_many(sys, local, n / 2);
      auto b = ping_many(sys, remote, n / 2);
      auto c = ping_many(sys, secure, n / 2);
      in.insert(in.end(), a.begin(), a.end());
      cross.insert(cross.end(), b.begin(), b.end());
      over_tls.insert(over_tls.end(), c.begin(), c.end());
    }
    // An RGB-D frame (640x480 colour + depth, rendered by the world) grabbed
    // from a world in this process and from the server's, across the link.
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
    auto grab_ms = [&](const world_actor& w, int frames, std::size_t& bytes) {
      caf::scoped_actor s{sys};
      std::vector<double> ms;
      for (int k = 0; k < frames; ++k) {
        const auto t0 = clock_type::now();
        s->request(w, std::chrono::seconds(30), grab_atom::value)
          .receive(
            [&](rgbd_image& img) {
              bytes = img.colour_bgr.size() + img.depth.size() * 2;
            },
            [](caf::error& e) {
              std::fprintf(stderr, "grab: %s\n", describe(e).c_str());
            });
        ms.push_back(
          std::chrono::duration<double, std::milli>(clock_type::now() - t0)
            .count());
      }
      return ms;
    };
    std::size_t bytes = 0;
    auto local_world = world_of(cell.directory);
    auto remote_world = world_of(remote);
    grab_ms(local_world, 3, bytes);
    grab_ms(remote_world, 3, bytes);
    auto g_in =
      summary("RGB-D frame, in-process", grab_ms(local_world, 30, bytes));
    auto g_cross =
      summary("RGB-D frame, cross-process", grab_ms(remote_world, 30, bytes));
    caf::anon_send_exit(cell.root, caf::exit_reason::user_shutdown);
    frames = {g_in, g_cross};
    frame_bytes = bytes;
    rows.push_back(summary("in-process", in));
    rows.push_back(summary("cross-process, loopback", cross));
    rows.push_back(summary("cross-process, loopback, TLS", over_tls));
    // kill -9 of the plain server: how long until its peer hears.
    caf::scoped_actor self{sys};
    self->monitor(remote);
    const auto t0 = clock_type::now();
    kill(plain, SIGKILL);
    self->receive([&](caf::down_msg&) {
      notice_ms =
        std::chrono::duration<double, std::milli>(clock_type::now() - t0)
          .count();
    });
    caf::anon_send_exit(local, caf::exit_reason::user_shutdown);
  }
  kill(tls, SIGKILL);
  waitpid(plain, nullptr, 0);
  waitpid(tls, nullptr, 0);
  std::filesystem::remove_all(tls_dir);
  std::printf("request/response (ping -> service_info), %d round trips "
              "each, one at a time:\n",
              n);
  std::printf("  %-30s %10s %10s %10s %8s\n", "", "median us", "p95 us",
              "mean us", "x in-proc");
  for (const auto& r : rows)
    std::printf("  %-30s %10.1f %10.1f %10.1f %8.1f\n", r.what, r.median, r.p95,
                r.mean, r.median / rows[0].median);
  std::printf("  TLS / plain (median): %.2f\n",
              rows[2].median / rows[1].median);
  std::printf("kill -9 of the peer -> down message here: %.2f ms\n", notice_ms);
  std::printf("an RGB-D frame (%.2f MB, rendered by the world service), 30 "
              "grabs each:\n",
              static_cast<double>(frame_bytes) / 1e6);
  for (const auto& r : frames)
    std::printf("  %-30s %8.2f ms median %8.2f ms p95\n", r.what, r.median,
                r.p95);
  std::printf("  the link adds %.2f ms per frame (median)\n",
              frames[1].median - frames[0].median);
  return 0;
}
