/// @file
/// `darwin robot init`: a new robot from its URDF (io/robot/robot_init).

#include "io/robot/robot_init.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "io/files/atomic_file.hpp"
#include "io/robot/robot_config.hpp"

namespace darwin::cli {

namespace fs = std::filesystem;

namespace {

struct init_flags {
  std::string urdf, base, tip, name, out;
  std::size_t samples = 100000;
  bool force = false;
};

int run_init(const init_flags& o) {
  const fs::path out{o.out};
  if (fs::exists(out / "robot.json") && !o.force)
    throw std::runtime_error((out / "robot.json").string()
                             + " exists: give --force to overwrite it");
  fs::create_directories(out);
  // The URDF goes beside robot.json (robot.json names it relatively).
  const fs::path urdf{o.urdf};
  if (!fs::exists(urdf))
    throw std::runtime_error("cannot read URDF file '" + o.urdf + "'");
  const fs::path copy = out / urdf.filename();
  std::error_code ec;
  if (!fs::equivalent(urdf, copy, ec))
    fs::copy_file(urdf, copy, fs::copy_options::overwrite_existing);
  io::robot_draft_options d;
  d.urdf = copy.string();
  d.urdf_entry = urdf.filename().string();
  d.base = o.base;
  d.tip = o.tip;
  d.name = o.name;
  d.samples = o.samples;
  const auto draft = io::draft_robot(d);
  io::write_file_atomically((out / "robot.json").string(), draft.text);
  // Read back through the schema: what init writes must load.
  const auto robot = io::load_robot((out / "robot.json").string());
  std::printf("wrote %s: robot %s, %zu joints (%s -> %s), task workspace "
              "[%.2f %.2f %.2f]..[%.2f %.2f %.2f] m, margin %.2f m, network "
              "%zu-",
              (out / "robot.json").c_str(), robot.name.c_str(),
              robot.chain.dof(), draft.base.c_str(), draft.tip.c_str(),
              draft.box_min.x(), draft.box_min.y(), draft.box_min.z(),
              draft.box_max.x(), draft.box_max.y(), draft.box_max.z(),
              draft.margin_m, robot.chain.dof());
  for (int h : draft.hidden)
    std::printf("%d-", h);
  std::printf("3; %.1f %% of the sampled configurations reach the box and "
              "margin\n\ncheck before training:\n",
              100 * draft.kept_fraction);
  for (const auto& c : draft.checks)
    std::printf("  - %s\n", c.c_str());
  const std::string dir = out.string();
  std::printf("\nthen:\n"
              "  darwin body-schema generate --robot %s --samples 300000 "
              "--out %s/train.samples\n"
              "  darwin body-schema train --robot %s --data %s/train.samples\n"
              "  darwin pmp evaluate --robot %s --plot %s/reaches.png\n",
              dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str(),
              dir.c_str());
  return 0;
}

} // namespace

void add_robot(CLI::App& app, action& act) {
  auto* robot = app.add_subcommand("robot", "Declare a robot for darwin.");
  robot->require_subcommand(1);
  auto o = std::make_shared<init_flags>();
  auto* c = robot->add_subcommand(
    "init", "Draft robot.json for a URDF (the chain, a task workspace from "
            "sampled reachable points, a rest posture, sample ranges, a "
            "network size) and say what to check.");
  c->add_option("--urdf", o->urdf, "the robot's URDF")->required();
  c->add_option("--base", o->base, "the chain's base link (default: the root)");
  c->add_option("--tip", o->tip,
                "the tool point's link (default: the leaf with the most "
                "joints above it)");
  c->add_option("--name", o->name, "the robot's name (default: the URDF's)");
  c->add_option("--out", o->out,
                "the robot's directory (robot.json and a copy of the URDF)")
    ->required();
  c->add_option("--samples", o->samples, "configurations sampled")
    ->check(CLI::Range(1000, 10000000))
    ->capture_default_str();
  c->add_flag("--force", o->force, "overwrite an existing robot.json");
  c->callback([o, &act] { act = [o] { return run_init(*o); }; });
}

} // namespace darwin::cli
