/// @file
/// Training and evaluating a robot's body schema for `darwin body-schema`
/// (actors/cli/body_schema_internal.hpp).

#include <algorithm>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "actors/cli/body_schema_internal.hpp"
#include "actors/cli/train_progress.hpp"

namespace darwin::cli::body_schema_detail {

void add_train_flags(CLI::App* c, train_flags& t) {
  c->add_option("--max-time", t.max_time_s,
                "the time budget in seconds (0: none); a cap that cuts the "
                "training makes weights that depend on the machine's "
                "speed, and says so")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  c->add_option("--threads", t.threads,
                "threads of the matrix products (the same data, seed and "
                "thread count give the same weights; more threads help only "
                "on an idle machine: on a busy one they wait for each other)")
    ->check(CLI::PositiveNumber)
    ->capture_default_str();
  c->add_option("--lbfgs-iterations", t.lbfgs,
                "full-batch L-BFGS iterations after Adam, at most (the "
                "convergence rule ends sooner)")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  c->add_option("--converge", t.converge,
                "the convergence rule: L-BFGS stops when the validation "
                "error improved by less than this fraction over the last "
                "--converge-window iterations (0: run every iteration)")
    ->check(CLI::Range(0.0, 1.0))
    ->capture_default_str();
  c->add_option("--converge-window", t.converge_window,
                "iterations the convergence rule looks back over")
    ->check(CLI::PositiveNumber)
    ->capture_default_str();
  c->add_option("--adam-epochs", t.adam_epochs,
                "minibatch epochs before L-BFGS, at most (Adam's plateau "
                "rule ends sooner)")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  c->add_option("--adam-window", t.adam_window,
                "Adam's plateau rule: when the validation error improved by "
                "less than --adam-fraction over this many epochs, the "
                "learning rate falls to 0.3 of itself; at the fifth plateau "
                "Adam ends (0: no rule, the rate decays to 1 % over "
                "--adam-epochs)")
    ->check(CLI::NonNegativeNumber)
    ->capture_default_str();
  c->add_option("--adam-fraction", t.adam_fraction,
                "the improvement Adam's plateau rule asks for over its "
                "window")
    ->check(CLI::Range(0.0, 1.0))
    ->capture_default_str();
  c->add_option("--batch", t.batch, "minibatch size")
    ->check(CLI::PositiveNumber)
    ->capture_default_str();
  c->add_option("--lr", t.lr, "Adam's learning rate")
    ->check(CLI::PositiveNumber)
    ->capture_default_str();
}

neural::train_report train_robot(const io::robot_config& robot,
                                 const io::body_samples& data,
                                 const std::vector<int>& hidden,
                                 const train_flags& t, neural::mlp& net) {
  if (data.q.rows() != static_cast<Eigen::Index>(robot.chain.dof()))
    throw std::invalid_argument("the data has " + std::to_string(data.q.rows())
                                + " joints, robot " + robot.name + " has "
                                + std::to_string(robot.chain.dof()));
  std::vector<int> sizes{static_cast<int>(robot.chain.dof())};
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  sizes.push_back(3);
  net = neural::mlp{sizes};
  net.init_random(t.seed);
  neural::train_options opt;
  opt.seed = t.seed;
  if (t.max_time_s > 0)
    opt.max_seconds = t.max_time_s;
  opt.adam_epochs = t.adam_epochs;
  opt.batch = t.batch;
  opt.learning_rate = t.lr;
  opt.adam_window = t.adam_window;
  opt.adam_fraction = t.adam_fraction;
  opt.lbfgs_iterations = t.lbfgs;
  opt.converge_fraction = t.converge;
  opt.converge_window = t.converge_window;
  opt.threads = t.threads;
  train_progress bar{"train " + robot.name, opt};
  opt.progress = [&](const char* phase, int done, int planned, double loss,
                     double val) {
    bar.update(phase, done, planned, loss, val);
  };
  auto rep = neural::train(net, data.q, data.x, opt);
  bar.done();
  return rep;
}

void print_report(const neural::train_report& r) {
  std::string adam = std::to_string(r.adam_epochs) + " Adam epochs";
  if (r.adam_converged)
    adam +=
      " (converged after " + std::to_string(r.adam_lr_cuts) + " rate cuts)";
  std::string why = r.stop_reason;
  if (r.window_gain >= 0) {
    char gain[96];
    std::snprintf(gain, sizeof gain, ", %.2f %% better over the last %d",
                  100 * r.window_gain, r.converge_window);
    why += gain;
  }
  std::printf("trained in %.0f s (%s, %d L-BFGS iterations, %s): "
              "validation RMS %.3f mm, p95 %.3f mm, max %.3f mm on %zu "
              "held-out samples\n",
              r.seconds, adam.c_str(), r.lbfgs_iterations, why.c_str(),
              r.val_rms * 1e3, r.val_p95 * 1e3, r.val_max * 1e3,
              r.validation_samples);
  if (auto w = neural::cut_warning(r); !w.empty())
    std::printf("WARNING: %s\n", w.c_str());
}

nlohmann::json errors_json(const io::model_errors& e) {
  return {{"samples", e.samples},
          {"rms_mm", e.rms_mm},
          {"mean_mm", e.mean_mm},
          {"p95_mm", e.p95_mm},
          {"max_mm", e.max_mm}};
}

int evaluate(const io::robot_config& robot, const std::string& model_path,
             const evaluate_flags& o) {
  auto net = io::load_model_for(robot, model_path);
  io::body_samples s =
    !o.data.empty()
      ? io::load_samples(o.data)
      : io::generate_samples(robot, o.samples, o.seed, io::sample_space::task);
  // The bars are about the task workspace; the margin is reported apart.
  auto [task, margin] = io::split_by_workspace(robot, s);
  auto et = io::evaluate_model(net, task);
  auto em = io::evaluate_model(net, margin);
  if (!o.plot.empty() && !io::plot_errors(net, s, robot, o.plot))
    throw std::runtime_error("cannot write '" + o.plot + "'");
  if (o.json) {
    nlohmann::json j = {{"robot", robot.name},
                        {"model", model_path},
                        {"task_workspace", errors_json(et)},
                        {"margin", errors_json(em)}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s, model %s\n  task workspace: %zu samples, RMS %.3f mm, "
                "p95 %.3f mm, max %.3f mm\n  margin:         %zu samples, "
                "RMS %.3f mm, p95 %.3f mm, max %.3f mm\n",
                robot.name.c_str(), model_path.c_str(), et.samples, et.rms_mm,
                et.p95_mm, et.max_mm, em.samples, em.rms_mm, em.p95_mm,
                em.max_mm);
    if (!o.plot.empty())
      std::printf("  error map: %s\n", o.plot.c_str());
  }
  return 0;
}

} // namespace darwin::cli::body_schema_detail
