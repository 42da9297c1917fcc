#pragma once
/// @file
/// What the observer's tests share: the fuse-box cell with a fresh memory,
/// and the goal's progress as the test's actor received it.

#include <cstdlib>
#include <functional>
#include <string>
#include <unistd.h>
#include <vector>

#include <catch2/catch.hpp>

#include "actors/fixture.hpp"
#include "actors/memory.hpp"
#include "actors/pmp.hpp"
#include "actors/world.hpp"

namespace darwin::test::observer {

inline const std::vector<std::string> observer_cell = {
  "world", "vision", "opc",    "pmp",     "robot_io",
  "grasp", "align",  "memory", "observer"};

// The fuse-box cell (or `scene`) with the TX90L (or `robot`) and a fresh
// memory seeded from `memory`, in the kinematic cell or the physics one.
inline std::function<void(node_context&)>
cell(const std::string& memory, const std::string& dir,
     const std::string& scene = "fuse_box", const std::string& robot = "tx90l",
     io::cell_engine engine = io::cell_engine::kinematic) {
  return [memory, dir, scene, robot, engine](node_context& c) {
    // The physics cell's arm hides the table from the overhead camera: the
    // one across the table sees past it.
    c.options<world_options>().engine = engine;
    if (engine == io::cell_engine::mujoco)
      c.options<vision_options>().camera = "carmine_front";
    c.options<pmp_options>().robot = robot;
    if (robot == "icub")
      c.options<vision_options>().camera = "icub_table";
    if (robot == "rx130b")
      c.options<vision_options>().camera = "carmine_rx130b";
    c.options<world_options>().scene = scene;
    c.options<world_options>().seed = 3;
    c.request_timeout = std::chrono::seconds(20);
    c.options<memory_options>().initial = memory;
    c.options<memory_options>().dir = dir;
  };
}

struct temp_dir {
  std::string path;
  temp_dir() {
    static int n = 0;
    path = "/tmp/darwin_observer_" + std::to_string(::getpid()) + "_"
           + std::to_string(n++);
  }
  ~temp_dir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

// The test's actor, where the goal's progress goes.
inline caf::actor me(node_fixture& n) {
  return caf::actor_cast<caf::actor>(n.self);
}

// Every progress message the test's actor received, in order.
inline std::vector<goal_progress> progress_of(node_fixture& n) {
  std::vector<goal_progress> out;
  while (!n.self->mailbox().empty())
    n.self->receive([&](goal_progress& p) { out.push_back(std::move(p)); });
  return out;
}

inline bool has_step(const std::vector<goal_progress>& ps,
                     const std::string& text, bool ok) {
  for (const auto& p : ps)
    if (p.kind == progress_kind::step_done && p.ok == ok
        && p.text.rfind(text + (ok ? ": ok" : ": failed"), 0) == 0)
      return true;
  return false;
}

// Runs the node one job at a time, collecting the goal's progress, until it
// ended, `after(jobs)` asks to stop, or nothing is left to run (then the
// timeouts fire: a request's, the goal's deadline). Returns the jobs run.
inline std::size_t
run_goal(node_fixture& n, std::vector<goal_progress>& ps,
         const std::function<bool(std::size_t)>& after = {}) {
  std::size_t jobs = 0;
  auto ended = [&] {
    return !ps.empty()
           && (ps.back().kind == progress_kind::done
               || ps.back().kind == progress_kind::failed);
  };
  for (int idle = 0; !ended() && idle < 50;) {
    if (n.sched.try_run_once()) {
      ++jobs;
      idle = 0;
    } else {
      n.sched.trigger_timeouts();
      ++idle;
    }
    while (!n.self->mailbox().empty())
      n.self->receive([&](goal_progress& p) { ps.push_back(std::move(p)); },
                      [](caf::message&) {}, // the acceptance, the fault's reply
                      caf::after(std::chrono::seconds(0)) >> [] {});
    if (after && after(jobs))
      break;
  }
  return jobs;
}

} // namespace darwin::test::observer
