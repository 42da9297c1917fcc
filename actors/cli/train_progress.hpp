#pragma once
/// @file
/// The body-schema training's progress on stderr (`darwin body-schema
/// train` and `regenerate`).

#include <chrono>
#include <string>

#include "neural/mlp/train.hpp"

namespace darwin::cli {

// The training's progress: a bar redrawn in place on a terminal; in a log
// (not a terminal), a plain line every 10 % of a phase or every 30 s. The
// time left is estimated from the time per epoch and per iteration so far
// (an L-BFGS iteration is taken as one epoch until one has run) and capped
// by the time budget; the convergence rule usually ends L-BFGS sooner, so
// the estimate is an upper bound.
class train_progress {
public:
  train_progress(std::string title, const neural::train_options& o);

  /// One step of a phase ("adam" or "lbfgs"): `done` of `planned`, the
  /// training loss and the validation error (m).
  void update(const char* phase, int done, int planned, double loss,
              double val_m);
  void done() {
    if (tty_)
      std::fprintf(stderr, "\n");
  }

private:
  using clock = std::chrono::steady_clock;
  double seconds() const {
    return std::chrono::duration<double>(clock::now() - start_).count();
  }
  std::string title_;
  bool tty_;
  int adam_, lbfgs_;
  double budget_s_;
  clock::time_point start_;
  int adam_done_ = 0, lbfgs_done_ = 0;
  double adam_s_ = 0;
  int last_decile_ = -1;
  bool last_adam_ = true;
  double last_line_s_ = 0;
};

} // namespace darwin::cli
