/// @file
/// The insertion benchmark (issue: acting): over N seeded scenes of the
/// fuse-box cell, grasp the fuse and align-and-insert it into the stand
/// through the actors (vision from rendered pixels with sensor noise, the
/// PMP on a learnt body model), side by side in one run:
///   shipped  - the shipped TX90L body schema, in-process cell;
///   degraded - the same network made deliberately wrong (outputs offset by
///              (3, -2, 2) mm and scaled by 1.02 about their mean; its error
///              against the URDF over the cell is printed first);
///   tcp      - shipped model, the robot and camera behind `darwin
///              controller-sim` in its own process, over a socket.
///   physics  - (with --physics) the shipped model in the MuJoCo cell:
///              the fuse held by friction, vision on MuJoCo's frames with
///              the arm in view (carmine_front), the cavities 1.0, 0.5 and
///              0.2 mm wider than the fuse, the insertion the physics'
///              verdict (where the fuse comes to rest);
/// Per mode: insertion rate, true sideways error at release (mean, p95,
/// max; the simulator's truth, read only here), the body model's sideways
/// error before any correction (vision-measured), align corrections (mean,
/// max), robot time and wall time per insertion (grasp + align), and, for
/// tcp, whether each scene's outcome equals the in-process one.
///
///   build/tests/bench/bench_insert [--scenes N] [--darwin PATH]
///                                  [--physics | --physics-only]
/// (--physics-only: the physics rows beside the kinematic shipped row.)

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <sys/wait.h>

#include <caf/actor_system.hpp>
#include <caf/scoped_actor.hpp>

#include "actors/node.hpp"
#include "actors/pmp.hpp"
#include "actors/robot_io.hpp"
#include "actors/world.hpp"
#include "io/files/token.hpp"
#include "io/robot/body_schema.hpp"
#include "io/robot/controller_client.hpp"
#include "io/robot/controller_session.hpp"
#include "io/robot/robot_config.hpp"
#include "messages/registry.hpp"
#include "messages/type_ids.hpp"

using namespace darwin;

namespace {

struct outcome {
  bool ok = false; ///< grasp and align answered
  align_report r;
  double wall_s = 0;
  std::string error;
};

struct mode_stats {
  std::vector<outcome> runs;
};

double pct(std::vector<double> v, double q) {
  if (v.empty())
    return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v)
    s += x;
  return v.empty() ? 0 : s / v.size();
}

// The motion token the controller-sim of the tcp mode was given.
std::string token_file;

// The MuJoCo cell's settings of a physics row.
struct physics_cell {
  bool on = false;
  uint32_t clearance_um = 1000;
};

outcome insert_once(caf::actor_system& sys, unsigned seed,
                    const std::string& model, const std::string& controller,
                    physics_cell physics = {}) {
  auto ctx = std::make_shared<node_context>();
  if (physics.on) {
    ctx->options<world_options>().engine = io::cell_engine::mujoco;
    ctx->options<world_options>().clearance_um = physics.clearance_um;
    ctx->options<vision_options>().camera = "carmine_front";
  }
  ctx->node = "bench";
  ctx->options<pmp_options>().robot = "tx90l";
  ctx->options<pmp_options>().model = model;
  ctx->options<world_options>().scene = "fuse_box";
  ctx->options<world_options>().seed = seed;
  ctx->request_timeout = std::chrono::seconds(30);
  std::vector<std::string> services = {"vision",   "opc",   "pmp",
                                       "robot_io", "grasp", "align"};
  if (controller.empty())
    services.push_back("world");
  else {
    ctx->options<robot_options>().controller =
      ctx->options<vision_options>().source = "tcp://" + controller;
    ctx->options<robot_options>().token_file = token_file;
  }
  auto node = start_node(sys, ctx, services);
  caf::scoped_actor self{sys};
  outcome out;
  // The supervisor registers the services as they start: wait for them.
  auto find = [&](const std::string& name) {
    caf::actor a;
    for (int i = 0; i < 500 && !a; ++i) {
      self
        ->request(node.directory, std::chrono::seconds(5), lookup_atom::value,
                  name)
        .receive([&](caf::actor& x) { a = x; }, [](caf::error&) {});
      if (!a)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!a)
      throw std::runtime_error("service " + name + " did not start");
    return a;
  };
  auto t0 = std::chrono::steady_clock::now();
  bool held = false;
  self
    ->request(caf::actor_cast<grasp_actor>(find("grasp")),
              std::chrono::seconds(60), grasp_atom::value, "fuse#1")
    .receive([&](gripper_state& g) { held = g.holding; },
             [&](caf::error& e) { out.error = "grasp: " + describe(e); });
  if (held)
    self
      ->request(caf::actor_cast<align_actor>(find("align")),
                std::chrono::seconds(60), align_atom::value, "fuse#1", "stan#1")
      .receive(
        [&](align_report& r) {
          out.ok = true;
          out.r = r;
        },
        [&](caf::error& e) { out.error = "align: " + describe(e); });
  out.wall_s =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
      .count();
  caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
  return out;
}

// `darwin controller-sim --port 0` in its own process; returns its address.
struct controller_process {
  pid_t pid = -1;
  FILE* out = nullptr;
  std::string address;

  explicit controller_process(const std::string& darwin) {
    int fd[2];
    if (pipe(fd) != 0)
      throw std::runtime_error("pipe failed");
    pid = fork();
    if (pid == 0) {
      dup2(fd[1], 1);
      close(fd[0]);
      execl(darwin.c_str(), darwin.c_str(), "controller-sim", "--port", "0",
            "--token-file", token_file.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fd[1]);
    out = fdopen(fd[0], "r");
    char line[256] = {0};
    if (fgets(line, sizeof line, out) == nullptr)
      throw std::runtime_error("controller-sim did not start (" + darwin + ")");
    // "listening on HOST:PORT (...)"
    char host_port[128] = {0};
    if (std::sscanf(line, "listening on %127s", host_port) != 1)
      throw std::runtime_error(std::string("controller-sim said: ") + line);
    address = host_port;
  }
  ~controller_process() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
    }
    if (out != nullptr)
      fclose(out);
  }
};

std::string degraded_model() {
  auto robot = io::load_robot("tx90l");
  auto net = io::load_model_for(robot, robot.weights_path);
  const double offset[3] = {0.003, -0.002, 0.002};
  for (int i = 0; i < 3; ++i)
    net.out_mean[i] += offset[i];
  net.out_scale *= 1.02;
  auto path =
    "/tmp/darwin_bench_degraded_" + std::to_string(getpid()) + ".json";
  io::save_model(net, robot, neural::train_report{}, path);
  // How wrong it is: against the URDF over tool-down postures whose tool
  // lands in the task workspace.
  auto shipped = io::load_model_for(robot, robot.weights_path);
  std::mt19937 rng(1);
  std::vector<double> bad, good;
  for (int k = 0; bad.size() < 2000 && k < 200000; ++k) {
    Eigen::VectorXd q = robot.rest;
    for (int i : {0, 1, 2}) {
      std::uniform_real_distribution<double> u(robot.sample_lower[i],
                                               robot.sample_upper[i]);
      q[i] = u(rng);
    }
    q[4] = M_PI - q[1] - q[2];
    if (q[4] < robot.sample_lower[4] || q[4] > robot.sample_upper[4])
      continue;
    const Eigen::Vector3d x = robot.chain.forward(q).translation();
    if (!robot.in_task_workspace(x))
      continue;
    bad.push_back((net.forward(q) - x).norm() * 1e3);
    good.push_back((shipped.forward(q) - x).norm() * 1e3);
  }
  std::printf("body models against the URDF over %zu tool-down postures in "
              "the task workspace: shipped %.2f mm mean, %.2f max; degraded "
              "%.2f mm mean, %.2f max\n",
              bad.size(), mean(good), pct(good, 1.0), mean(bad), pct(bad, 1.0));
  return path;
}

// Successes the MuJoCo cell's own figures contradict: "inserted" with the
// tip not below the entry by half the insert depth (the fuse's 12 mm).
// Counted on the physics rows only (the kinematic cell's verdict is its
// tolerance rule, not a depth).
int false_successes = 0;

void report(const char* mode, const mode_stats& m, bool physics = false) {
  std::vector<double> side, first, iters, robot_s, wall;
  int inserted = 0, answered = 0;
  for (const auto& o : m.runs) {
    wall.push_back(o.wall_s);
    if (!o.ok)
      continue;
    ++answered;
    inserted += o.r.inserted;
    false_successes +=
      physics && o.r.inserted && o.r.released.sim_height_m > -0.006;
    if (!o.r.released.outcome.empty())
      side.push_back(o.r.released.sim_sideways_error_m * 1e3);
    first.push_back(o.r.first_sideways_m * 1e3);
    iters.push_back(o.r.iterations);
    robot_s.push_back(o.r.motion_s);
  }
  const double n = static_cast<double>(m.runs.size());
  std::printf("| %s | %.1f %% (%d/%zu) | %.2f / %.2f / %.2f mm | %.1f / %.1f "
              "mm | %.2f / %.0f | %.1f s | %.2f s |\n",
              mode, 100.0 * inserted / n, inserted, m.runs.size(), mean(side),
              pct(side, 0.95), side.empty() ? 0.0 : pct(side, 1.0), mean(first),
              pct(first, 0.95), mean(iters),
              iters.empty() ? 0.0 : pct(iters, 1.0), mean(robot_s), mean(wall));
  for (const auto& o : m.runs)
    if (!o.ok)
      std::printf("|   failed: %s |\n", o.error.c_str());
    else if (!o.r.inserted)
      std::printf("|   not inserted (truly %.2f mm sideways, tip %.1f mm "
                  "below the entry): %s |\n",
                  o.r.released.sim_sideways_error_m * 1e3,
                  -o.r.released.sim_height_m * 1e3, o.r.why.c_str());
  (void)answered;
}

// The benchmark; throws on a setup that failed.
int run(int argc, char** argv) {
  int scenes = 100;
  std::string darwin_exe = DARWIN_EXE;
  bool physics = false, kinematic = true;
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--scenes") && i + 1 < argc)
      scenes = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--physics"))
      physics = true;
    else if (!std::strcmp(argv[i], "--physics-only"))
      physics = true, kinematic = false;
    else if (!std::strcmp(argv[i], "--darwin") && i + 1 < argc)
      darwin_exe = argv[++i];
  node_config cfg;
  cfg.set("scheduler.max-threads", 2);
  cfg.set("logger.verbosity", caf::atom("quiet"));
  caf::actor_system sys{cfg};
  const auto bad = degraded_model();
  // A token of this run's own, so the bench moves the arm with its own
  // credentials and leaves the user's alone.
  char dir[] = "/tmp/bench_insert.XXXXXX";
  if (mkdtemp(dir) == nullptr)
    throw std::runtime_error("cannot make a temporary directory");
  token_file = std::string(dir) + "/controller.token";
  const std::string token = io::ensure_token(token_file);
  controller_process ctl{darwin_exe};
  const std::string host = ctl.address.substr(0, ctl.address.rfind(':'));
  const auto port = static_cast<uint16_t>(
    std::stoi(ctl.address.substr(ctl.address.rfind(':') + 1)));
  // The scene loads on a connection of its own, closed at once: motion
  // control is one client's at a time (docs/protocols.md), and the last
  // scene's node may still be letting go of it.
  auto load_scene = [&](unsigned seed) {
    for (int attempt = 0;; ++attempt) {
      try {
        io::controller_client client{host, port,
                                     std::chrono::milliseconds(5000), token};
        client.load("fuse_box", seed);
        return;
      } catch (const io::controller_error& e) {
        if (e.code() != errc::busy || attempt == 200)
          throw;
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
      }
    }
  };
  mode_stats shipped, degraded, tcp;
  const uint32_t clearances_um[3] = {1000, 500, 200};
  mode_stats mujoco[3];
  int same = 0;
  for (int s = 1; s <= scenes; ++s) {
    const auto seed = static_cast<unsigned>(s);
    shipped.runs.push_back(insert_once(sys, seed, "", ""));
    if (physics)
      for (int c = 0; c < 3; ++c)
        mujoco[c].runs.push_back(
          insert_once(sys, seed, "", "", {true, clearances_um[c]}));
    if (!kinematic)
      continue;
    degraded.runs.push_back(insert_once(sys, seed, bad, ""));
    load_scene(seed);
    tcp.runs.push_back(insert_once(sys, seed, "", ctl.address));
    const auto &a = shipped.runs.back(), &b = tcp.runs.back();
    same += a.ok && b.ok && a.r.inserted == b.r.inserted
            && a.r.iterations == b.r.iterations
            && std::abs(a.r.released.sim_sideways_error_m
                        - b.r.released.sim_sideways_error_m)
                 < 1e-6;
  }
  std::remove(bad.c_str());
  std::remove(token_file.c_str());
  rmdir(dir);
  std::printf("insertion benchmark: %d seeded fuse_box scenes, grasp fuse#1 + "
              "align into stan#1 (kinematic cell: hole clearance 2 mm)\n\n",
              scenes);
  std::printf("| body model / path | inserted | true sideways at release "
              "mean / p95 / max | body-model offset before correcting mean / "
              "p95 | corrections mean / max | robot time | wall time |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  report("shipped, in-process (kinematic cell)", shipped);
  if (kinematic) {
    report("degraded, in-process", degraded);
    report("shipped, TCP controller-sim", tcp);
  }
  if (physics) {
    report("shipped, MuJoCo cell, 1.0 mm clearance", mujoco[0], true);
    report("shipped, MuJoCo cell, 0.5 mm clearance", mujoco[1], true);
    report("shipped, MuJoCo cell, 0.2 mm clearance", mujoco[2], true);
  }
  if (physics)
    std::printf("\nfalse successes of the MuJoCo rows (inserted, the tip "
                "not 6 mm below the entry): %d\n",
                false_successes);
  if (kinematic)
    std::printf("\nTCP vs in-process: the same outcome (inserted, "
                "corrections, sideways error within 1e-6 m) in %d of %d "
                "scenes\n",
                same, scenes);
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_insert: %s\n", e.what());
    return 1;
  }
}
