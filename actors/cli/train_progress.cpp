#include "actors/cli/train_progress.hpp"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

namespace darwin::cli {

train_progress::train_progress(std::string title,
                               const neural::train_options& o)
  : title_(std::move(title))
  , tty_(::isatty(2) != 0)
  , adam_(o.adam_epochs)
  , lbfgs_(o.lbfgs_iterations)
  , budget_s_(o.max_seconds)
  , start_(clock::now()) {}

void train_progress::update(const char* phase, int done, int planned,
                            double loss, double val_m) {
  const double now = seconds();
  const bool adam = std::string(phase) == "adam";
  if (adam) {
    adam_done_ = done;
    adam_s_ = now;
  } else {
    lbfgs_done_ = done;
  }
  const double per_epoch = adam_done_ > 0 ? adam_s_ / adam_done_ : 0;
  const double per_iter =
    lbfgs_done_ > 0 ? (now - adam_s_) / lbfgs_done_ : per_epoch;
  const double left = std::min((adam_ - adam_done_) * per_epoch
                                 + (lbfgs_ - lbfgs_done_) * per_iter,
                               std::max(0.0, budget_s_ - now));
  const double total = adam_ + lbfgs_;
  const double frac = total > 0 ? (adam_done_ + lbfgs_done_) / total : 1;
  char line[256];
  std::snprintf(line, sizeof line,
                "%s: %s %d/%d, loss %.2e, validation %.3f mm, %.0f s, "
                "at most ~%.0f s left",
                title_.c_str(), adam ? "Adam epoch" : "L-BFGS iteration", done,
                planned, loss, val_m * 1e3, now, left);
  if (tty_) {
    const int filled = static_cast<int>(frac * 30);
    std::string bar(static_cast<std::size_t>(std::max(0, filled)), '#');
    bar.resize(30, '.');
    std::fprintf(stderr, "\r[%s] %s\033[K", bar.c_str(), line);
    return;
  }
  const int decile = planned > 0 ? 10 * done / planned : 10;
  if (decile > last_decile_ || adam != last_adam_ || now - last_line_s_ >= 30) {
    last_decile_ = adam != last_adam_ ? 0 : decile;
    last_adam_ = adam;
    last_line_s_ = now;
    std::fprintf(stderr, "%s\n", line);
  }
}

} // namespace darwin::cli
