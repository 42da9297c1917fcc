/// @file
/// `darwin pmp evaluate`: seeded reaches through a robot's learnt body
/// schema, judged on its URDF's true kinematics (io/robot/reach_evaluation).

#include <cstdio>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "actors/cli/cli.hpp"
#include "io/robot/body_schema.hpp"
#include "io/robot/reach_evaluation.hpp"
#include "io/robot/robot_config.hpp"
#include "io/robot/synergy.hpp"

namespace darwin::cli {

namespace {

struct evaluate_flags {
  std::string robot, model, plot;
  int targets = 1000;
  uint64_t seed = 2024;
  bool json = false, urdf = false;
};

int run_evaluate(const evaluate_flags& o) {
  const auto robot = io::load_robot(o.robot);
  const auto model_path = o.model.empty() ? robot.weights_path : o.model;
  std::unique_ptr<neural::mlp> net;
  std::unique_ptr<neural::body_model> model;
  if (o.urdf) {
    model = std::make_unique<io::urdf_body_model>(robot.chain);
  } else {
    net = std::make_unique<neural::mlp>(io::load_model_for(robot, model_path));
    model = std::make_unique<neural::mlp_body_model>(*net);
  }
  const auto targets = io::reach_targets(robot, o.targets, o.seed);
  const auto outcomes = io::run_reaches(robot, *model, targets);
  const auto s = io::summarise(outcomes);
  if (!o.plot.empty() && !io::plot_reach_errors(robot, outcomes, o.plot))
    throw std::runtime_error("cannot write '" + o.plot + "'");
  const std::string source = o.urdf ? "the URDF (reference)" : model_path;
  if (o.json) {
    nlohmann::json j = {
      {"robot", robot.name},
      {"model", o.urdf ? "urdf" : model_path},
      {"reaches", s.reaches},
      {"seed", o.seed},
      {"within_1mm_pct", s.within_1mm_pct},
      {"in_limits_pct", s.in_limits_pct},
      {"within_1mm_in_limits_pct", s.good_pct},
      {"model_success_pct", s.model_success_pct},
      {"false_successes", s.false_successes},
      {"true_error_mm",
       {{"mean", s.mean_mm}, {"p95", s.p95_mm}, {"max", s.max_mm}}},
      {"time_ms", {{"median", s.median_ms}, {"p95", s.p95_ms}}}};
    if (!o.plot.empty())
      j["plot"] = o.plot;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf(
    "%s through %s: %zu reaches (seed %llu) from the rest posture, judged "
    "on the URDF\n"
    "  within 1 mm of the target:     %.1f %%\n"
    "  joints inside the URDF limits: %.1f %%\n"
    "  both:                          %.1f %%\n"
    "  true error:                    mean %.3f mm, p95 %.3f mm, max %.3f mm\n"
    "  the PMP said success:          %.1f %% (%zu of them missed by >= 1 "
    "mm)\n"
    "  time per reach:                median %.2f ms, p95 %.2f ms (one "
    "thread)\n",
    robot.name.c_str(), source.c_str(), s.reaches,
    static_cast<unsigned long long>(o.seed), s.within_1mm_pct, s.in_limits_pct,
    s.good_pct, s.mean_mm, s.p95_mm, s.max_mm, s.model_success_pct,
    s.false_successes, s.median_ms, s.p95_ms);
  if (!o.plot.empty())
    std::printf("  error map:                     %s\n", o.plot.c_str());
  return 0;
}

} // namespace

void add_pmp(CLI::App& app, action& act) {
  auto* pmp = app.add_subcommand(
    "pmp", "The neural PMP offline: how well it reaches, on the true "
           "kinematics.");
  pmp->require_subcommand(1);
  auto o = std::make_shared<evaluate_flags>();
  auto* c = pmp->add_subcommand(
    "evaluate", "Seeded reaches of the task workspace through the learnt "
                "body schema, each judged on the URDF: the share within 1 mm, "
                "the true error, joints in limits, time per reach.");
  c->add_option("--robot", o->robot,
                "a robot name in config/robots or a robot.json")
    ->required();
  auto* model = c->add_option(
    "--model", o->model, "the model file (default: the robot's own model)");
  c->add_option("--targets", o->targets, "how many reaches")
    ->check(CLI::PositiveNumber)
    ->capture_default_str();
  c->add_option("--seed", o->seed, "the targets' seed")->capture_default_str();
  c->add_flag("--json", o->json, "print the figures as JSON");
  c->add_option("--plot", o->plot, "write a PNG of the true error, top view");
  c->add_flag("--urdf", o->urdf,
              "reach through the URDF's own kinematics instead (the PMP loop's "
              "reference, no network)")
    ->excludes(model);
  c->callback([o, &act] { act = [o] { return run_evaluate(*o); }; });
}

} // namespace darwin::cli
