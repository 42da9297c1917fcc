// The fuzzers' long run: 10^5 seeded hostile lines each through the PMP
// text RPC and the robot controller protocol, with the resident memory
// before and after (a leak or an unbounded buffer shows there). The suite's
// fuzz tests run a few thousand of the same lines.
//
//   bench_fuzz [--lines N] [--seed S]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>

#include "fuzz_lines.hpp"
#include "io/robot/controller_session.hpp"
#include "io/rpc/pmp_text.hpp"

using namespace darwin;

namespace {

double rss_mib() {
  std::ifstream f{"/proc/self/statm"};
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return static_cast<double>(resident) * 4096.0 / (1024.0 * 1024.0);
}

struct tally {
  long lines = 0, good = 0, bad = 0;
  void count(bool ok) { (ok ? good : bad) += 1, ++lines; }
};

} // namespace

int main(int argc, char** argv) {
  long n = 100000;
  uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--lines") == 0)
      n = std::atol(argv[i + 1]);
    else if (std::strcmp(argv[i], "--seed") == 0)
      seed = std::strtoull(argv[i + 1], nullptr, 10);
  }
  std::printf("bench_fuzz: %ld lines per protocol, seed %llu\n", n,
              static_cast<unsigned long long>(seed));
  std::printf("%-22s %9s %9s %9s %10s %10s %8s\n", "protocol", "lines",
              "accepted", "refused", "RSS before", "RSS after", "seconds");
  {
    const double before = rss_mib();
    auto t0 = std::chrono::steady_clock::now();
    io::pmp_text_session s{[](const io::pmp_command& c) {
                             io::pmp_answer a;
                             a.success = true;
                             std::copy(c.target_mm, c.target_mm + 3,
                                       a.position_mm);
                             a.joints_deg = {1, 2, 3};
                             return a;
                           },
                           "t0ken"};
    fuzz::lines gen{seed,
                    {"CACT", "BCHA", "MSIM", "TRAJ", "WRIO", "MICG", "OBST",
                     "REA", "AUTH", "AUTH t0ken"}};
    tally t;
    for (long i = 0; i < n; ++i) {
      auto r = s.handle(gen.next());
      if (r.empty() || r.find('\n') != std::string::npos)
        return std::printf("malformed reply at line %ld\n", i), 1;
      t.count(r.rfind("fail", 0) != 0);
    }
    const double sec =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
        .count();
    std::printf("%-22s %9ld %9ld %9ld %8.1f MiB %7.1f MiB %8.2f\n",
                "PMP text RPC", t.lines, t.good, t.bad, before, rss_mib(), sec);
  }
  {
    auto cell = std::make_shared<io::sim_cell>(
      io::sim_cell{io::load_scene("fuse_box", 0),
                   io::load_camera(io::camera_path("carmine")),
                   {},
                   0,
                   {"t0ken", false, 30}});
    const double before = rss_mib();
    auto t0 = std::chrono::steady_clock::now();
    fuzz::lines gen{seed,
                    {"hello", "hello t0ken", "state", "traj", "pts", "end",
                     "move", "stop", "grip close", "grip open", "grip stop",
                     "load fuse_box", "load", "launch"}};
    auto a = std::make_unique<io::controller_session>(cell);
    io::controller_session b{cell};
    tally t;
    for (long i = 0; i < n; ++i) {
      if (i % 1000 == 999)
        a = std::make_unique<io::controller_session>(cell);
      auto r = (i % 3 == 0 ? b : *a).handle(gen.next());
      if (r.find('\n') != std::string::npos
          || !cell->cell.robot().chain.within_limits(cell->cell.joints()))
        return std::printf("bad reply or arm state at line %ld\n", i), 1;
      t.count(r.rfind("ok", 0) == 0);
    }
    const double sec =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
        .count();
    std::printf("%-22s %9ld %9ld %9ld %8.1f MiB %7.1f MiB %8.2f\n",
                "controller protocol", t.lines, t.good, t.bad, before,
                rss_mib(), sec);
  }
  return 0;
}
