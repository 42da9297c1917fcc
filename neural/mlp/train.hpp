#pragma once
/// @file
/// Training an mlp on (input, output) samples: normalisation from the data,
/// a held-out validation set, Adam on minibatches, then full-batch L-BFGS
/// until the validation error has converged (it improved by less than
/// `converge_fraction` over the last `converge_window` iterations), keeping
/// the weights with the best validation error.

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
  /// Minibatch epochs before L-BFGS, at most when the plateau rule is on.
  int adam_epochs = 3000;
  int batch = 256;
  double learning_rate = 2e-3; ///< Adam's, at the start
  /// Adam's plateau rule: when the best validation error improved by less
  /// than `adam_fraction` over the last `adam_window` epochs, the learning
  /// rate is multiplied by `adam_cut`; at the `adam_cuts`-th plateau Adam
  /// has converged and ends. adam_window 0: no rule, the rate decays to
  /// 1 % over adam_epochs instead.
  int adam_window = 100;
  double adam_fraction = 0.01;
  double adam_cut = 0.3;
  int adam_cuts = 4;
  /// Full-batch iterations after Adam, at most: the convergence rule, the
  /// patience or the time cap end it sooner.
  int lbfgs_iterations = 20000;
  int lbfgs_history = 12;
  /// The convergence rule: L-BFGS stops once the best validation error
  /// improved by less than this fraction over the last `converge_window`
  /// iterations (0: no rule, the iterations or the patience end it).
  double converge_fraction = 0.01;
  int converge_window = 200;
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
  /// "converged" (the rule above), "done" (every planned iteration ran),
  /// "early stopping" (the patience), "line search failed", or "time cap"
  /// (then cut_by_time: the weights are not what the same command gives
  /// without the cap).
  std::string stop_reason;
  /// The best validation error's relative improvement over the last
  /// converge_window iterations when L-BFGS stopped (-1: fewer ran).
  double window_gain = -1;
  double converge_fraction = 0;
  int converge_window = 0;
  /// Adam's plateau rule: the learning rate's cuts, and whether Adam ended
  /// by it (converged) rather than by its epochs or the time cap.
  int adam_lr_cuts = 0;
  bool adam_converged = false;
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
