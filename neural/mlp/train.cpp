#include "neural/mlp/train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numeric>
#include <random>
#include <stdexcept>

namespace darwin::neural {

namespace {

using matf = Eigen::MatrixXf;
using vecf = Eigen::VectorXf;
using clock_type = std::chrono::steady_clock;

// The parameters of an mlp as one flat float vector, for the optimisers.
struct layout {
  std::vector<int> sizes;
  std::vector<Eigen::Index> w_off, b_off;
  Eigen::Index total = 0;

  explicit layout(const std::vector<int>& s)
    : sizes(s) {
    for (std::size_t l = 0; l + 1 < s.size(); ++l) {
      w_off.push_back(total);
      total += static_cast<Eigen::Index>(s[l + 1]) * s[l];
      b_off.push_back(total);
      total += s[l + 1];
    }
  }
  std::size_t layers() const { return w_off.size(); }
  Eigen::Map<matf> w(vecf& p, std::size_t l) const {
    return {p.data() + w_off[l], sizes[l + 1], sizes[l]};
  }
  Eigen::Map<const matf> w(const vecf& p, std::size_t l) const {
    return {p.data() + w_off[l], sizes[l + 1], sizes[l]};
  }
  Eigen::Map<vecf> b(vecf& p, std::size_t l) const {
    return {p.data() + b_off[l], sizes[l + 1]};
  }
  Eigen::Map<const vecf> b(const vecf& p, std::size_t l) const {
    return {p.data() + b_off[l], sizes[l + 1]};
  }
};

// Loss (mean over samples and outputs of the squared normalised error) and
// its gradient over columns [first, first + n) of X and T.
struct evaluator {
  const layout& lay;
  std::vector<matf> act, delta;

  explicit evaluator(const layout& l)
    : lay(l) {}

  float run(const vecf& p, const matf& X, const matf& T, Eigen::Index first,
            Eigen::Index n, vecf* grad) {
    const auto L = lay.layers();
    act.resize(L + 1);
    delta.resize(L + 1);
    act[0] = X.middleCols(first, n);
    for (std::size_t l = 0; l < L; ++l) {
      act[l + 1].noalias() = lay.w(p, l) * act[l];
      act[l + 1].colwise() += lay.b(p, l);
      if (l + 1 != L)
        act[l + 1] = act[l + 1].array().tanh();
    }
    delta[L] = act[L] - T.middleCols(first, n);
    const float scale = 1.0f / static_cast<float>(n * act[L].rows());
    float loss = delta[L].squaredNorm() * scale;
    if (grad == nullptr)
      return loss;
    grad->resize(lay.total);
    delta[L] *= 2.0f * scale;
    for (std::size_t l = L; l-- > 0;) {
      lay.w(*grad, l).noalias() = delta[l + 1] * act[l].transpose();
      lay.b(*grad, l) = delta[l + 1].rowwise().sum();
      if (l > 0) {
        delta[l].noalias() = lay.w(p, l).transpose() * delta[l + 1];
        delta[l].array() *= 1.0f - act[l].array().square();
      }
    }
    return loss;
  }
};

Eigen::VectorXd flatten(const mlp& net, const layout& lay) {
  vecf p(lay.total);
  for (std::size_t l = 0; l < lay.layers(); ++l) {
    lay.w(p, l) = net.W[l].cast<float>();
    lay.b(p, l) = net.b[l].cast<float>();
  }
  return p.cast<double>();
}

void unflatten(const Eigen::VectorXd& pd, const layout& lay, mlp& net) {
  // Master parameters are double; the float views only feed the products.
  for (std::size_t l = 0; l < lay.layers(); ++l) {
    net.W[l] = Eigen::Map<const Eigen::MatrixXd>(
      pd.data() + lay.w_off[l], lay.sizes[l + 1], lay.sizes[l]);
    net.b[l] = pd.segment(lay.b_off[l], lay.sizes[l + 1]);
  }
}

// RMS of the error norm in output units over columns of normalised Xv/Tv.
double rms_output_units(evaluator& ev, const vecf& p, const matf& X,
                        const matf& T, const Eigen::VectorXd& out_scale) {
  double sum = 0;
  const Eigen::Index chunk = 8192;
  for (Eigen::Index i = 0; i < X.cols(); i += chunk) {
    auto n = std::min(chunk, X.cols() - i);
    ev.run(p, X, T, i, n, nullptr);
    // delta = act - target, normalised; back to output units per row.
    matf d = ev.delta.back();
    for (Eigen::Index r = 0; r < d.rows(); ++r)
      d.row(r) *= static_cast<float>(out_scale[r]);
    sum += static_cast<double>(d.colwise().squaredNorm().sum());
  }
  return std::sqrt(sum / static_cast<double>(X.cols()));
}

} // namespace

Eigen::VectorXd errors(const mlp& net,
                       const Eigen::Ref<const Eigen::MatrixXd>& X,
                       const Eigen::Ref<const Eigen::MatrixXd>& Y) {
  if (X.cols() != Y.cols() || X.rows() != net.inputs()
      || Y.rows() != net.outputs())
    throw std::invalid_argument("errors: sample sizes do not match the net");
  auto ws = net.make_workspace();
  Eigen::VectorXd y(net.outputs()), e(X.cols());
  for (Eigen::Index i = 0; i < X.cols(); ++i) {
    net.forward(X.col(i), ws, y);
    e[i] = (y - Y.col(i)).norm();
  }
  return e;
}

namespace {

void check_samples(const mlp& net, const Eigen::Ref<const Eigen::MatrixXd>& X,
                   const Eigen::Ref<const Eigen::MatrixXd>& Y) {
  if (X.cols() != Y.cols())
    throw std::invalid_argument("train: " + std::to_string(X.cols())
                                + " inputs but " + std::to_string(Y.cols())
                                + " outputs");
  if (X.rows() != net.inputs() || Y.rows() != net.outputs())
    throw std::invalid_argument(
      "train: samples of size " + std::to_string(X.rows()) + "->"
      + std::to_string(Y.rows()) + " for a " + std::to_string(net.inputs())
      + "->" + std::to_string(net.outputs()) + " network");
  if (X.cols() < 10)
    throw std::invalid_argument("train: need at least 10 samples");
}

// The samples split (a seeded permutation, the last part held out) and
// normalised by the training part's statistics, which the net keeps.
struct split_samples {
  Eigen::Index n_train = 0, n_val = 0;
  matf Xn, Tn;            // training part, normalised
  matf Xvn, Tvn;          // held-out part, normalised
  Eigen::MatrixXd Xv, Yv; // held-out part, in the samples' units
};

void set_stats(const Eigen::MatrixXd& M, Eigen::VectorXd& mean,
               Eigen::VectorXd& scale) {
  mean = M.rowwise().mean();
  scale = ((M.colwise() - mean).array().square().rowwise().mean()).sqrt();
  for (Eigen::Index r = 0; r < scale.size(); ++r)
    if (!(scale[r] > 1e-12))
      scale[r] = 1.0; // a constant input carries no information
}

matf normalise(const Eigen::MatrixXd& M, const Eigen::VectorXd& mean,
               const Eigen::VectorXd& scale) {
  return ((M.colwise() - mean).array().colwise() / scale.array())
    .matrix()
    .cast<float>();
}

split_samples split(mlp& net, const Eigen::Ref<const Eigen::MatrixXd>& X,
                    const Eigen::Ref<const Eigen::MatrixXd>& Y,
                    double validation_fraction, std::mt19937_64& rng) {
  split_samples s;
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(X.cols()));
  std::iota(idx.begin(), idx.end(), 0);
  std::shuffle(idx.begin(), idx.end(), rng);
  s.n_val = static_cast<Eigen::Index>(
    std::max(1.0, validation_fraction * static_cast<double>(X.cols())));
  s.n_train = X.cols() - s.n_val;
  Eigen::MatrixXd Xt(X.rows(), s.n_train), Yt(Y.rows(), s.n_train);
  for (Eigen::Index i = 0; i < s.n_train; ++i) {
    Xt.col(i) = X.col(idx[static_cast<std::size_t>(i)]);
    Yt.col(i) = Y.col(idx[static_cast<std::size_t>(i)]);
  }
  set_stats(Xt, net.in_mean, net.in_scale);
  set_stats(Yt, net.out_mean, net.out_scale);
  s.Xn = normalise(Xt, net.in_mean, net.in_scale);
  s.Tn = normalise(Yt, net.out_mean, net.out_scale);
  s.Xv.resize(X.rows(), s.n_val);
  s.Yv.resize(Y.rows(), s.n_val);
  for (Eigen::Index i = 0; i < s.n_val; ++i) {
    s.Xv.col(i) = X.col(idx[static_cast<std::size_t>(s.n_train + i)]);
    s.Yv.col(i) = Y.col(idx[static_cast<std::size_t>(s.n_train + i)]);
  }
  s.Xvn = normalise(s.Xv, net.in_mean, net.in_scale);
  s.Tvn = normalise(s.Yv, net.out_mean, net.out_scale);
  return s;
}

// One training run's state: Adam on minibatches, then L-BFGS on the full
// training set, the best parameters by the held-out error kept.
class training {
public:
  training(mlp& net, const train_options& opt, split_samples& s,
           std::mt19937_64& rng, train_report& rep,
           clock_type::time_point start)
    : net_(net)
    , opt_(opt)
    , s_(s)
    , rng_(rng)
    , rep_(rep)
    , start_(start)
    , lay_(net.sizes())
    , ev_(lay_)
    , p_(flatten(net, lay_))
    , best_(p_) {
    pf_ = p_.cast<float>();
    best_val_ = rms_output_units(ev_, pf_, s_.Xvn, s_.Tvn, net_.out_scale);
  }

  void adam();
  void lbfgs();
  void finish();

private:
  double elapsed() const {
    return std::chrono::duration<double>(clock_type::now() - start_).count();
  }
  bool validate(const char* phase, int done, int planned, double loss);
  double full_loss(const Eigen::VectorXd& params, Eigen::VectorXd& gr);

  mlp& net_;
  const train_options& opt_;
  split_samples& s_;
  std::mt19937_64& rng_;
  train_report& rep_;
  const clock_type::time_point start_; // the budget's
  layout lay_;
  evaluator ev_;
  // Master parameters in double: float cannot absorb the small late steps
  // (a weight near 1 ignores updates below 6e-8), which stalled L-BFGS.
  Eigen::VectorXd p_, best_;
  vecf pf_;
  double best_val_ = 0;
};

// The held-out error of the current parameters, reported; kept as the best
// when it is.
bool training::validate(const char* phase, int done, int planned, double loss) {
  pf_ = p_.cast<float>();
  double v = rms_output_units(ev_, pf_, s_.Xvn, s_.Tvn, net_.out_scale);
  bool improved = v < best_val_;
  if (improved) {
    best_val_ = v;
    best_ = p_;
  }
  if (opt_.progress)
    opt_.progress(phase, done, planned, loss, v);
  return improved;
}

void training::adam() {
  const double total_budget = opt_.max_seconds;
  Eigen::VectorXd m = Eigen::VectorXd::Zero(lay_.total);
  Eigen::VectorXd v2 = Eigen::VectorXd::Zero(lay_.total);
  Eigen::VectorXd gd;
  vecf g;
  const double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  long step = 0;
  const Eigen::Index n_train = s_.n_train;
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n_train));
  std::iota(order.begin(), order.end(), 0);
  matf Xb, Tb;
  rep_.stop_reason = "done";
  const bool plateau = opt_.adam_window > 0;
  double lr = opt_.learning_rate;
  std::vector<double> best_at; // the best validation error after each epoch
  int since_cut = 0;
  for (int epoch = 0; epoch < opt_.adam_epochs; ++epoch) {
    if (elapsed() > 0.6 * total_budget) {
      rep_.stop_reason = "time cap";
      rep_.cut_by_time = true;
      break;
    }
    if (!plateau) {
      double frac = opt_.adam_epochs > 1
                      ? static_cast<double>(epoch) / (opt_.adam_epochs - 1)
                      : 1.0;
      lr = opt_.learning_rate * std::pow(0.01, frac);
    }
    std::shuffle(order.begin(), order.end(), rng_);
    double loss_sum = 0;
    long batches = 0;
    for (Eigen::Index s = 0; s < n_train; s += opt_.batch) {
      auto n = std::min<Eigen::Index>(opt_.batch, n_train - s);
      Xb.resize(s_.Xn.rows(), n);
      Tb.resize(s_.Tn.rows(), n);
      for (Eigen::Index i = 0; i < n; ++i) {
        Xb.col(i) = s_.Xn.col(order[static_cast<std::size_t>(s + i)]);
        Tb.col(i) = s_.Tn.col(order[static_cast<std::size_t>(s + i)]);
      }
      pf_ = p_.cast<float>();
      loss_sum += ev_.run(pf_, Xb, Tb, 0, n, &g);
      gd = g.cast<double>();
      ++batches;
      ++step;
      m = beta1 * m + (1 - beta1) * gd;
      v2 = beta2 * v2 + (1 - beta2) * gd.cwiseProduct(gd);
      double c1 = 1 - std::pow(beta1, static_cast<double>(step));
      double c2 = 1 - std::pow(beta2, static_cast<double>(step));
      p_.array() -= lr * (m.array() / c1) / ((v2.array() / c2).sqrt() + eps);
    }
    rep_.adam_epochs = epoch + 1;
    validate("adam", epoch + 1, opt_.adam_epochs,
             loss_sum / static_cast<double>(std::max(1L, batches)));
    if (!plateau)
      continue;
    best_at.push_back(best_val_);
    const auto back = static_cast<std::size_t>(opt_.adam_window);
    if (++since_cut < opt_.adam_window || best_at.size() <= back)
      continue;
    const double then = best_at[best_at.size() - 1 - back];
    const double gain = then > 0 ? (then - best_val_) / then : 0;
    if (gain >= opt_.adam_fraction)
      continue;
    if (rep_.adam_lr_cuts >= opt_.adam_cuts) {
      rep_.adam_converged = true;
      break;
    }
    lr *= opt_.adam_cut;
    ++rep_.adam_lr_cuts;
    since_cut = 0;
    p_ = best_; // the next rate starts from the best weights
    m.setZero();
    v2.setZero();
    step = 0;
  }
  p_ = best_;
}

// Full-batch loss and gradient, in chunks to bound memory; products in
// float, sums in double.
double training::full_loss(const Eigen::VectorXd& params, Eigen::VectorXd& gr) {
  const Eigen::Index chunk = 16384, n_train = s_.n_train;
  gr.setZero(lay_.total);
  vecf part;
  vecf pfl = params.cast<float>();
  double loss = 0;
  for (Eigen::Index i = 0; i < n_train; i += chunk) {
    auto n = std::min(chunk, n_train - i);
    loss += ev_.run(pfl, s_.Xn, s_.Tn, i, n, &part) * static_cast<double>(n);
    gr += part.cast<double>() * static_cast<double>(n);
  }
  gr /= static_cast<double>(n_train);
  return loss / static_cast<double>(n_train);
}

// The L-BFGS direction from the gradient and the kept pairs (two-loop
// recursion).
Eigen::VectorXd lbfgs_direction(const Eigen::VectorXd& grad,
                                const std::deque<Eigen::VectorXd>& S,
                                const std::deque<Eigen::VectorXd>& Yh,
                                const std::deque<double>& rho) {
  Eigen::VectorXd dir = -grad;
  std::vector<double> alpha(S.size());
  for (std::size_t k = S.size(); k-- > 0;) {
    alpha[k] = rho[k] * S[k].dot(dir);
    dir -= alpha[k] * Yh[k];
  }
  if (!S.empty())
    dir *= S.back().dot(Yh.back()) / Yh.back().squaredNorm();
  for (std::size_t k = 0; k < S.size(); ++k) {
    double beta = rho[k] * Yh[k].dot(dir);
    dir += (alpha[k] - beta) * S[k];
  }
  return dir;
}

void training::lbfgs() {
  const double total_budget = opt_.max_seconds;
  if (opt_.lbfgs_iterations <= 0)
    return;
  if (elapsed() >= total_budget) {
    rep_.stop_reason = "time cap";
    rep_.cut_by_time = true;
    return;
  }
  std::deque<Eigen::VectorXd> S, Yh;
  std::deque<double> rho;
  Eigen::VectorXd grad, grad_new, dir, p_new;
  double f = full_loss(p_, grad);
  int since_best = 0;
  // The best validation error at each validation, for the convergence
  // rule: entry k is after (k + 1) * validate_every iterations.
  std::vector<double> best_at;
  const int every = std::max(1, opt_.validate_every);
  const int window = std::max(every, opt_.converge_window);
  for (int it = 0; it < opt_.lbfgs_iterations; ++it) {
    if (elapsed() > total_budget) {
      rep_.stop_reason = "time cap";
      rep_.cut_by_time = true;
      break;
    }
    dir = lbfgs_direction(grad, S, Yh, rho);
    double slope = grad.dot(dir);
    if (!(slope < 0)) { // not a descent direction: restart from -grad
      S.clear();
      Yh.clear();
      rho.clear();
      dir = -grad;
      slope = grad.dot(dir);
    }
    // Backtracking line search (Armijo).
    double t = S.empty() ? std::min(1.0, 1.0 / grad.norm()) : 1.0;
    double f_new = 0;
    bool accepted = false;
    for (int ls = 0; ls < 20; ++ls) {
      p_new = p_ + t * dir;
      f_new = full_loss(p_new, grad_new);
      if (f_new <= f + 1e-4 * t * slope) {
        accepted = true;
        break;
      }
      t *= 0.5;
    }
    if (!accepted) {
      rep_.stop_reason = "line search failed";
      break;
    }
    Eigen::VectorXd s = p_new - p_, y = grad_new - grad;
    double sy = s.dot(y);
    if (sy > 1e-12 * s.norm() * y.norm()) {
      S.push_back(s);
      Yh.push_back(y);
      rho.push_back(1.0 / sy);
      if (static_cast<int>(S.size()) > opt_.lbfgs_history) {
        S.pop_front();
        Yh.pop_front();
        rho.pop_front();
      }
    }
    p_ = p_new;
    grad = grad_new;
    f = f_new;
    rep_.lbfgs_iterations = it + 1;
    if ((it + 1) % every == 0) {
      bool improved = validate("lbfgs", it + 1, opt_.lbfgs_iterations, f);
      since_best = improved ? 0 : since_best + every;
      best_at.push_back(best_val_);
      const auto back = static_cast<std::size_t>(window / every);
      if (best_at.size() > back) {
        const double then = best_at[best_at.size() - 1 - back];
        rep_.window_gain = then > 0 ? (then - best_val_) / then : 0;
        if (opt_.converge_fraction > 0
            && rep_.window_gain < opt_.converge_fraction) {
          rep_.stop_reason = "converged";
          break;
        }
      }
      if (since_best >= opt_.patience) {
        rep_.stop_reason = "early stopping";
        break;
      }
    }
  }
}

// The best parameters into the net; the final figures in double
// precision, in output units.
void training::finish() {
  p_ = best_;
  unflatten(p_, lay_, net_);
  pf_ = p_.cast<float>();
  rep_.seconds = elapsed();
  Eigen::VectorXd ev_val = errors(net_, s_.Xv, s_.Yv);
  rep_.val_rms =
    std::sqrt(ev_val.squaredNorm() / static_cast<double>(s_.n_val));
  rep_.val_max = ev_val.maxCoeff();
  std::vector<double> sorted(ev_val.data(), ev_val.data() + ev_val.size());
  std::sort(sorted.begin(), sorted.end());
  rep_.val_p95 = sorted[static_cast<std::size_t>(0.95 * (sorted.size() - 1))];
  rep_.train_rms = rms_output_units(ev_, pf_, s_.Xn, s_.Tn, net_.out_scale);
}

} // namespace

train_report train(mlp& net, const Eigen::Ref<const Eigen::MatrixXd>& X,
                   const Eigen::Ref<const Eigen::MatrixXd>& Y,
                   const train_options& opt) {
  check_samples(net, X, Y);
  const auto start = clock_type::now();
  train_report rep;
  rep.planned_adam_epochs = opt.adam_epochs;
  rep.planned_lbfgs_iterations = opt.lbfgs_iterations;
  rep.max_seconds = opt.max_seconds;
  rep.converge_fraction = opt.converge_fraction;
  rep.converge_window = opt.converge_window;
  std::mt19937_64 rng{opt.seed};
  split_samples s = split(net, X, Y, opt.validation_fraction, rng);
  rep.train_samples = static_cast<std::size_t>(s.n_train);
  rep.validation_samples = static_cast<std::size_t>(s.n_val);
  const int before = Eigen::nbThreads();
  if (opt.threads > 0)
    Eigen::setNbThreads(opt.threads);
  rep.threads = Eigen::nbThreads();
  struct restore {
    int n;
    ~restore() { Eigen::setNbThreads(n); }
  } restore_threads{before};
  training run(net, opt, s, rng, rep, start);
  run.adam();
  run.lbfgs();
  run.finish();
  return rep;
}

std::string cut_warning(const train_report& r) {
  if (!r.cut_by_time)
    return {};
  char cap[32];
  std::snprintf(cap, sizeof cap, "%.0f", r.max_seconds);
  std::string w = std::string("the ") + cap + " s time cap cut the training: ";
  if (r.adam_epochs < r.planned_adam_epochs)
    w += "Adam ran " + std::to_string(r.adam_epochs) + " of "
         + std::to_string(r.planned_adam_epochs) + " epochs and L-BFGS "
         + (r.lbfgs_iterations > 0 ? std::to_string(r.lbfgs_iterations)
                                   : std::string("none"))
         + " of " + std::to_string(r.planned_lbfgs_iterations) + " iterations";
  else
    w += "L-BFGS ran " + std::to_string(r.lbfgs_iterations) + " of "
         + std::to_string(r.planned_lbfgs_iterations) + " iterations";
  return w
         + "; these weights depend on the machine's speed (train without "
           "--max-time for reproducible weights)";
}

} // namespace darwin::neural
