#pragma once
/// @file
/// What `darwin body-schema`'s files share (actors/cli/body_schema.cpp:
/// its subcommands; actors/cli/body_schema_training.cpp: training and
/// evaluating a robot's network). Internal to the executable.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"
#include "neural/mlp/train.hpp"

namespace CLI {
class App;
}

namespace darwin::cli::body_schema_detail {

struct train_flags {
  std::vector<int> hidden; ///< empty: the robot's own
  /// The time budget in seconds (0: none): a cap that cuts the training
  /// says so. An hour: the convergence rule ends every shipped robot's
  /// training well inside it.
  double max_time_s = 3600;
  uint64_t seed = 1;
  int adam_epochs = neural::train_options{}.adam_epochs;
  int batch = neural::train_options{}.batch;
  double lr = neural::train_options{}.learning_rate;
  int adam_window = neural::train_options{}.adam_window;
  double adam_fraction = neural::train_options{}.adam_fraction;
  int lbfgs = neural::train_options{}.lbfgs_iterations;
  double converge = neural::train_options{}.converge_fraction;
  int converge_window = neural::train_options{}.converge_window;
  int threads = 1;
};

struct evaluate_flags {
  std::string robot, model, data, plot;
  std::size_t samples = 20000;
  uint64_t seed = 9001;
  bool json = false;
};

void add_train_flags(CLI::App* c, train_flags& t);

neural::train_report train_robot(const io::robot_config& robot,
                                 const io::body_samples& data,
                                 const std::vector<int>& hidden,
                                 const train_flags& t, neural::mlp& net);

void print_report(const neural::train_report& r);

nlohmann::json errors_json(const io::model_errors& e);

int evaluate(const io::robot_config& robot, const std::string& model_path,
             const evaluate_flags& o);

} // namespace darwin::cli::body_schema_detail
