/// @file
/// `darwin body-schema synergy`: fit a robot's tool-down couplings (a
/// wrist that keeps the tool's axis vertical) from reaches through its
/// learnt body model; prints the quality per round and robot.json's
/// "tool_down" array (io/robot/synergy.hpp).

#include "io/robot/synergy.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>

#include "actors/cli/cli.hpp"
#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"

namespace darwin::cli {

namespace {

void print_quality(const char* what, const io::synergy_quality& q) {
  std::printf("%-10s reached %3d of %3d   tilt median %5.2f  p95 %5.2f  max "
              "%5.2f deg\n",
              what, q.reached, q.targets, q.median_deg, q.p95_deg, q.max_deg);
}

} // namespace

void add_synergy(CLI::App* bs, action& act) {
  struct flags {
    std::string robot, model;
    std::vector<int> joints;
    io::synergy_options opt;
    bool urdf = false;
  };
  auto o = std::make_shared<flags>();
  auto* c = bs->add_subcommand(
    "synergy",
    "Fit tool-down couplings (the wrist keeps the tool's axis vertical) "
    "from reaches through the body model; prints robot.json's "
    "\"tool_down\".");
  c->add_option("--robot", o->robot,
                "a robot name in config/robots or a robot.json")
    ->required();
  c->add_option("--model", o->model,
                "the body model (default: the robot's shipped model)");
  c->add_flag("--urdf-model", o->urdf,
              "reach on the URDF's exact kinematics instead of the network");
  c->add_option("--joints", o->joints,
                "the coupled joints, 0-based (default: the last three)");
  c->add_option("--grid", o->opt.grid, "targets per side of the task box")
    ->check(CLI::Range(2, 12))
    ->capture_default_str();
  c->add_option("--rounds", o->opt.rounds, "reach-and-regress rounds")
    ->check(CLI::Range(1, 50))
    ->capture_default_str();
  c->add_option("--ridge", o->opt.ridge, "ridge lambda on the gains")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  c->callback([o, &act] {
    act = [o] {
      auto robot = io::load_robot(o->robot);
      o->opt.joints = o->joints;
      std::unique_ptr<neural::body_model> model;
      std::unique_ptr<neural::mlp> net;
      if (o->urdf) {
        model = std::make_unique<io::urdf_body_model>(robot.chain);
      } else {
        net = std::make_unique<neural::mlp>(io::load_model_for(
          robot, o->model.empty() ? robot.weights_path : o->model));
        model = std::make_unique<neural::mlp_body_model>(*net);
      }
      const auto fit = io::fit_tool_synergy(robot, *model, o->opt);
      std::printf("tool axis in the %s frame: %.4f %.4f %.4f\n",
                  robot.chain.tip_link().c_str(), fit.tool_axis.x(),
                  fit.tool_axis.y(), fit.tool_axis.z());
      print_quality("uncoupled", fit.before);
      for (std::size_t r = 0; r < fit.rounds.size(); ++r) {
        const auto name = "round " + std::to_string(r)
                          + (static_cast<int>(r) == fit.best_round ? "*" : "");
        print_quality(name.c_str(), fit.rounds[r]);
      }
      std::cout << "\"tool_down\": " << io::couplings_json(robot, fit.couplings)
                << "\n";
      return fit.couplings.empty() ? 1 : 0;
    };
  });
}

} // namespace darwin::cli
