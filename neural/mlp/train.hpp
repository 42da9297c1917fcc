#pragma once
/// @file
/// Training an mlp on (input, output) samples: normalisation from the data,
/// a held-out validation set, Adam on minibatches, then full-batch L-BFGS,
/// keeping the weights with the best validation error (early stopping).

#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "neural/mlp/mlp.hpp"

namespace darwin::neural {

struct train_options {
  uint64_t seed = 1;
  double validation_fraction = 0.1;
  /// An optional wall-clock cap on both phases (infinity, the default: the
  /// training is bounded by the epoch and iteration counts alone, so the
  /// same data, seed and thread count give the same weights). A cap that
  /// cuts the training says so in the report (cut_by_time).
  double max_seconds = std::numeric_limits<double>::infinity();
  int adam_epochs = 400; ///< minibatch epochs before L-BFGS
  int batch = 256;
  double learning_rate = 2e-3; ///< Adam, decayed to 1 % over the epochs
  int lbfgs_iterations = 4000; ///< full-batch iterations after Adam
  int lbfgs_history = 12;
  int patience = 400;      ///< L-BFGS iterations without improvement
  int validate_every = 10; ///< L-BFGS iterations between validations
  /// Threads of Eigen's matrix products during the training (0: leave
  /// Eigen's setting); restored afterwards.
  int threads = 0;
  /// Called after each validation: phase ("adam"/"lbfgs"), the epochs or
  /// iterations of that phase done and planned, training loss (normalised
  /// MSE), validation RMS in output units.
  std::function<void(const char* phase, int done, int planned, double loss,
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
  int planned_adam_epochs = 0, planned_lbfgs_iterations = 0;
  double seconds = 0;
  /// "done" (every planned iteration ran), "early stopping", "line search
  /// failed", or "time cap" (then cut_by_time: the weights are not what the
  /// same command gives without the cap).
  std::string stop_reason;
  bool cut_by_time = false;
  int threads = 0; ///< of the matrix products
  double max_seconds = std::numeric_limits<double>::infinity();
  std::size_t train_samples = 0, validation_samples = 0;
};

/// What a cut training missed, in words ("the 60 s time cap cut Adam at
/// epoch 69 of 400 and skipped L-BFGS"); empty when it was not cut.
std::string cut_warning(const train_report& r);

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
