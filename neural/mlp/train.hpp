#pragma once
/// @file
/// Training an mlp on (input, output) samples: normalisation from the data,
/// a held-out validation set, Adam on minibatches, then full-batch L-BFGS,
/// keeping the weights with the best validation error (early stopping).

#include <cstdint>
#include <functional>
#include <string>

#include <Eigen/Core>

#include "neural/mlp/mlp.hpp"

namespace darwin::neural {

struct train_options {
  uint64_t seed = 1;
  double validation_fraction = 0.1;
  double max_seconds = 280; ///< wall-clock budget of both phases (infinity:
                            ///< bounded by the iteration counts alone)
  int adam_epochs = 400;    ///< minibatch epochs before L-BFGS
  int batch = 256;
  double learning_rate = 2e-3; ///< Adam, decayed to 1 % over the epochs
  int lbfgs_iterations = 4000; ///< full-batch iterations after Adam
  int lbfgs_history = 12;
  int patience = 400;      ///< L-BFGS iterations without improvement
  int validate_every = 10; ///< L-BFGS iterations between validations
  /// Called after each validation: phase ("adam"/"lbfgs"), progress 0-1,
  /// training loss (normalised MSE), validation RMS in output units.
  std::function<void(const char* phase, double progress, double loss,
                     double val_rms)>
    progress;
};

struct train_report {
  double train_rms = 0; ///< output units, over the training set
  double val_rms = 0;   ///< output units, over the validation set
  double val_p95 = 0;   ///< of the per-sample error norm
  double val_max = 0;
  int adam_epochs = 0;
  int lbfgs_iterations = 0;
  double seconds = 0;
  std::string stop_reason;
  std::size_t train_samples = 0, validation_samples = 0;
};

/// Trains `net` (whose sizes fix the architecture) on columns of X
/// (inputs x N) and Y (outputs x N). Sets the normalisation from the
/// training data; throws std::invalid_argument on mismatched sizes or fewer
/// than 10 samples.
train_report train(mlp& net, const Eigen::Ref<const Eigen::MatrixXd>& X,
                   const Eigen::Ref<const Eigen::MatrixXd>& Y,
                   const train_options& options);

/// Per-sample error norms |f(x) - y| of `net` over columns of X and Y.
Eigen::VectorXd errors(const mlp& net,
                       const Eigen::Ref<const Eigen::MatrixXd>& X,
                       const Eigen::Ref<const Eigen::MatrixXd>& Y);

} // namespace darwin::neural
