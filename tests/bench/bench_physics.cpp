/// @file
/// bench_physics: the MuJoCo cell against the kinematic one, side by side in
/// one run (docs/physics.md, Measured):
///   - the physics' real-time factor for the TX90L cell (arm, gripper,
///     parts; 1 ms steps) on one core, moving free and carrying the fuse;
///   - render ms per 640x480 RGB-D frame, MuJoCo's (OSMesa) and the ray
///     caster's;
///   - grasps and carries over perturbed scenes: held %, creep in the
///     fingers over a 10 s carry;
///   - vision with the arm in view (MuJoCo frames, carmine_front) against
///     the ray-cast frames without it (carmine): found %, pose errors;
///   - the cavities' own verdict at 1.0, 0.5 and 0.2 mm clearance with the
///     fuse let go 3 mm above the entry where the truth says (no vision, no
///     PMP: what the physics accepts, not a skill of the robot).
///
///   bench_physics [--scenes N]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "io/physics_helpers.hpp"
#include "io/vision/camera.hpp"
#include "io/vision/detect.hpp"
#include "io/vision/pose_error.hpp"
#include "io/vision/render.hpp"
#include "io/world/mujoco_cell.hpp"

using namespace darwin;
using namespace darwin::test::physics;

namespace {

using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty())
    return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double largest(const std::vector<double>& v) {
  return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
}

// Grasps fuse#1 across its thin side; true when the fingers hold it.
bool grasp_fuse(io::cell& c, double& across) {
  across = down_across(c, "fuse#1");
  return c.close_gripper().holding;
}

} // namespace

int main(int argc, char** argv) {
  int scenes = 20;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--scenes") == 0 && i + 1 < argc) {
      scenes = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: bench_physics [--scenes N]\n");
      return 2;
    }
  }
  std::printf("bench_physics: TX90L fuse_box cell, %d perturbed scenes "
              "(seeds 1..%d), 1 ms steps, one thread\n\n",
              scenes, scenes);

  // -- real-time factor --------------------------------------------------
  {
    auto w = io::load_scene("fuse_box");
    auto c = io::open_mujoco_cell(w);
    const Eigen::VectorXd q0 = c->joints();
    Eigen::VectorXd q1 = q0;
    q1[0] += 0.6;
    q1[1] += 0.2;
    double sim0 = c->time_s();
    auto t0 = clock_type::now();
    for (int k = 0; k < 4; ++k)
      c->run(move(c->joints(), k % 2 == 0 ? q1 : q0, 2.5), nullptr);
    const double free_rt = (c->time_s() - sim0) / seconds_since(t0);
    double across = 0;
    grasp_fuse(*c, across);
    const Eigen::Vector3d g = grasp_point(*c, "fuse#1");
    sim0 = c->time_s();
    t0 = clock_type::now();
    go(*c, g + Eigen::Vector3d{0, 0, 0.10}, across, 2.0);
    go(*c, g + Eigen::Vector3d{0.05, -0.15, 0.10}, across, 4.0);
    go(*c, g + Eigen::Vector3d{-0.05, 0.0, 0.15}, across, 4.0);
    const double carry_rt = (c->time_s() - sim0) / seconds_since(t0);
    std::printf("| physics | robot s per wall s |\n|---|---|\n"
                "| arm and gripper moving, parts at rest | %.0fx |\n"
                "| carrying the fuse (contacts in the grip) | %.0fx |\n\n",
                free_rt, carry_rt);
  }

  // -- render ------------------------------------------------------------
  {
    auto w = io::load_scene("fuse_box");
    auto c = io::open_mujoco_cell(w);
    const auto front = io::load_camera(io::camera_path("carmine_front"));
    const auto top = io::load_camera(io::camera_path("carmine"));
    std::vector<double> mj, rc;
    for (int k = 0; k < 11; ++k) {
      io::render_options o;
      o.seed = static_cast<unsigned>(k + 1);
      auto t0 = clock_type::now();
      auto f = c->grab(front, o);
      mj.push_back(seconds_since(t0) * 1e3);
      t0 = clock_type::now();
      auto r = w.grab(top, o);
      rc.push_back(seconds_since(t0) * 1e3);
    }
    std::printf(
      "| 640x480 RGB-D frame (with the depth sensor's model) | median "
      "ms |\n|---|---|\n| MuJoCo, OSMesa (arm, gripper, parts) | "
      "%.1f |\n| ray caster of the kinematic cell (parts only) | "
      "%.1f |\n\n",
      median(mj), median(rc));
  }

  // -- grasps, carries, vision -------------------------------------------
  int held = 0, kept = 0;
  std::vector<double> creep;
  struct vision_row {
    int seen = 0, total = 0;
    std::vector<double> t_mm, r_deg;
  };
  vision_row mj_fuse, mj_stan, rc_fuse, rc_stan, aside_fuse, aside_stan;
  const auto front = io::load_camera(io::camera_path("carmine_front"));
  const auto top = io::load_camera(io::camera_path("carmine"));
  for (int s = 1; s <= scenes; ++s) {
    auto w = io::load_scene("fuse_box", static_cast<unsigned>(s));
    auto c = io::open_mujoco_cell(w);
    io::render_options o;
    o.seed = static_cast<unsigned>(s);
    auto score = [](const io::cell& cell, const io::rgbd_frame& f,
                    vision_row& fuse, vision_row& stan) {
      for (const auto& x :
           io::score_detections(cell, io::detect(f, cell.models()))) {
        auto& row = x.kind == "fuse" ? fuse : stan;
        ++row.total;
        if (!x.found)
          continue;
        ++row.seen;
        row.t_mm.push_back(x.error.translation_m * 1e3);
        row.r_deg.push_back(x.error.rotation_deg);
      }
    };
    score(*c, c->grab(front, o), mj_fuse, mj_stan);
    score(w, w.grab(top, o), rc_fuse, rc_stan);
    {
      // The ray caster's camera on MuJoCo's frames, the arm swung aside:
      // the renderers compared alone.
      auto aside = io::open_mujoco_cell(w);
      Eigen::VectorXd q = aside->joints();
      q[0] += 1.4;
      aside->run(move(aside->joints(), q, 1.0), nullptr);
      score(*aside, aside->grab(top, o), aside_fuse, aside_stan);
    }
    double across = 0;
    if (!grasp_fuse(*c, across))
      continue;
    ++held;
    const Eigen::Isometry3d in0 =
      c->tool().inverse() * c->object("fuse#1").pose;
    const Eigen::Vector3d g = grasp_point(*c, "fuse#1");
    go(*c, g + Eigen::Vector3d{0, 0, 0.10}, across, 0.8);
    go(*c, g + Eigen::Vector3d{0.05, -0.15, 0.10}, across, 4.0);
    go(*c, g + Eigen::Vector3d{-0.05, 0.0, 0.15}, across + 0.5, 5.2);
    if (!c->gripper().holding)
      continue;
    ++kept;
    const Eigen::Isometry3d in1 =
      c->tool().inverse() * c->object("fuse#1").pose;
    creep.push_back((in1.translation() - in0.translation()).norm() * 1e3);
  }
  std::printf("| grasp and 10 s carry | held | still held after the carry | "
              "creep in the fingers median / max |\n|---|---|---|---|\n"
              "| fuse, 8 N grip | %d / %d | %d / %d | %.3f / %.3f mm |\n\n",
              held, scenes, kept, held, median(creep), largest(creep));
  auto vrow = [](const char* what, const vision_row& v) {
    std::printf("| %s | %d / %d | %.2f / %.2f mm | %.2f / %.2f deg |\n", what,
                v.seen, v.total, median(v.t_mm), largest(v.t_mm),
                median(v.r_deg), largest(v.r_deg));
  };
  std::printf("| vision | found | position error median / max | rotation "
              "median / max |\n|---|---|---|---|\n");
  vrow("fuse, MuJoCo frames, arm in view (carmine_front)", mj_fuse);
  vrow("fuse, MuJoCo frames, arm swung aside (carmine)", aside_fuse);
  vrow("fuse, ray-cast frames, no arm (carmine)", rc_fuse);
  vrow("stand, MuJoCo frames, arm in view (carmine_front)", mj_stan);
  vrow("stand, MuJoCo frames, arm swung aside (carmine)", aside_stan);
  vrow("stand, ray-cast frames, no arm (carmine)", rc_stan);
  std::printf("\n");

  // -- the cavities' verdict ---------------------------------------------
  std::printf("| clearance (both sides) | inserted, let go 3 mm above the "
              "entry from the truth | resting depth below the entry median "
              "|\n|---|---|---|\n");
  for (double clearance : {0.001, 0.0005, 0.0002}) {
    io::physics_options po;
    po.clearance_m = clearance;
    int in = 0, tried = 0;
    std::vector<double> depth;
    for (int s = 1; s <= scenes; ++s) {
      auto w = io::load_scene("fuse_box", static_cast<unsigned>(s));
      auto c = io::open_mujoco_cell(w, po);
      double across = 0;
      if (!grasp_fuse(*c, across))
        continue;
      ++tried;
      const Eigen::Isometry3d held_in_tool =
        c->tool().inverse() * c->object("fuse#1").pose;
      const auto& stan = c->object("stan#1");
      const Eigen::Vector3d entry = stan.pose * c->model("stan").holes[0];
      const double along = yaw_of(stan.pose) + M_PI / 2;
      const Eigen::Vector3d g = grasp_point(*c, "fuse#1");
      go(*c, g + Eigen::Vector3d{0, 0, 0.08}, across);
      // The tool over the entry, corrected by where the fuse sits in the
      // fingers (turned with the wrist to the hole's yaw).
      const Eigen::Vector3d over = entry + Eigen::Vector3d{0, 0, 0.05};
      go(*c, over + Eigen::Vector3d{0, 0, held_in_tool.translation().z()},
         along, 1.5);
      const Eigen::Vector3d off =
        c->object("fuse#1").pose.translation() - c->tool().translation();
      const Eigen::Vector3d goal = entry - Eigen::Vector3d{off.x(), off.y(), 0}
                                   + Eigen::Vector3d{0, 0, 0.003 - off.z()};
      go(*c, goal, along, 0.8);
      const auto r = c->open_gripper();
      if (r.what == io::release_outcome::kind::inserted) {
        ++in;
        depth.push_back(-r.height_m * 1e3);
      }
    }
    std::printf("| %.1f mm | %d / %d | %.1f mm |\n", clearance * 1e3, in, tried,
                median(depth));
  }
  return 0;
}
