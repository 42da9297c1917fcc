#include "neural/mlp/train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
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

train_report train(mlp& net, const Eigen::Ref<const Eigen::MatrixXd>& X,
                   const Eigen::Ref<const Eigen::MatrixXd>& Y,
                   const train_options& opt) {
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
  const auto start = clock_type::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(clock_type::now() - start).count();
  };
  train_report rep;
  std::mt19937_64 rng{opt.seed};

  // Split: a seeded permutation, the last part held out.
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(X.cols()));
  std::iota(idx.begin(), idx.end(), 0);
  std::shuffle(idx.begin(), idx.end(), rng);
  auto n_val = static_cast<Eigen::Index>(
    std::max(1.0, opt.validation_fraction * static_cast<double>(X.cols())));
  auto n_train = X.cols() - n_val;
  rep.train_samples = static_cast<std::size_t>(n_train);
  rep.validation_samples = static_cast<std::size_t>(n_val);

  // Normalisation from the training part.
  Eigen::MatrixXd Xt(X.rows(), n_train), Yt(Y.rows(), n_train);
  for (Eigen::Index i = 0; i < n_train; ++i) {
    Xt.col(i) = X.col(idx[static_cast<std::size_t>(i)]);
    Yt.col(i) = Y.col(idx[static_cast<std::size_t>(i)]);
  }
  auto stats = [](const Eigen::MatrixXd& M, Eigen::VectorXd& mean,
                  Eigen::VectorXd& scale) {
    mean = M.rowwise().mean();
    scale = ((M.colwise() - mean).array().square().rowwise().mean()).sqrt();
    for (Eigen::Index r = 0; r < scale.size(); ++r)
      if (!(scale[r] > 1e-12))
        scale[r] = 1.0; // a constant input carries no information
  };
  stats(Xt, net.in_mean, net.in_scale);
  stats(Yt, net.out_mean, net.out_scale);
  auto normalise = [](const Eigen::MatrixXd& M, const Eigen::VectorXd& mean,
                      const Eigen::VectorXd& scale) -> matf {
    return ((M.colwise() - mean).array().colwise() / scale.array())
      .matrix()
      .cast<float>();
  };
  matf Xn = normalise(Xt, net.in_mean, net.in_scale);
  matf Tn = normalise(Yt, net.out_mean, net.out_scale);
  Eigen::MatrixXd Xv(X.rows(), n_val), Yv(Y.rows(), n_val);
  for (Eigen::Index i = 0; i < n_val; ++i) {
    Xv.col(i) = X.col(idx[static_cast<std::size_t>(n_train + i)]);
    Yv.col(i) = Y.col(idx[static_cast<std::size_t>(n_train + i)]);
  }
  matf Xvn = normalise(Xv, net.in_mean, net.in_scale);
  matf Tvn = normalise(Yv, net.out_mean, net.out_scale);
  Xt.resize(0, 0);
  Yt.resize(0, 0);

  layout lay{net.sizes()};
  evaluator ev{lay};
  // Master parameters in double: float cannot absorb the small late steps
  // (a weight near 1 ignores updates below 6e-8), which stalled L-BFGS.
  Eigen::VectorXd p = flatten(net, lay);
  Eigen::VectorXd best = p;
  vecf pf = p.cast<float>();
  double best_val = rms_output_units(ev, pf, Xvn, Tvn, net.out_scale);
  auto validate = [&](const char* phase, double progress, double loss) {
    pf = p.cast<float>();
    double v = rms_output_units(ev, pf, Xvn, Tvn, net.out_scale);
    bool improved = v < best_val;
    if (improved) {
      best_val = v;
      best = p;
    }
    if (opt.progress)
      opt.progress(phase, progress, loss, v);
    return improved;
  };

  // -- Adam on minibatches ----------------------------------------------------
  const double total_budget = opt.max_seconds;
  Eigen::VectorXd m = Eigen::VectorXd::Zero(lay.total);
  Eigen::VectorXd v2 = Eigen::VectorXd::Zero(lay.total);
  Eigen::VectorXd gd;
  vecf g;
  const double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  long step = 0;
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n_train));
  std::iota(order.begin(), order.end(), 0);
  matf Xb, Tb;
  rep.stop_reason = "done";
  for (int epoch = 0; epoch < opt.adam_epochs; ++epoch) {
    if (elapsed() > 0.6 * total_budget) {
      rep.stop_reason = "time budget";
      break;
    }
    double frac = opt.adam_epochs > 1
                    ? static_cast<double>(epoch) / (opt.adam_epochs - 1)
                    : 1.0;
    double lr = opt.learning_rate * std::pow(0.01, frac);
    std::shuffle(order.begin(), order.end(), rng);
    double loss_sum = 0;
    long batches = 0;
    for (Eigen::Index s = 0; s < n_train; s += opt.batch) {
      auto n = std::min<Eigen::Index>(opt.batch, n_train - s);
      Xb.resize(Xn.rows(), n);
      Tb.resize(Tn.rows(), n);
      for (Eigen::Index i = 0; i < n; ++i) {
        Xb.col(i) = Xn.col(order[static_cast<std::size_t>(s + i)]);
        Tb.col(i) = Tn.col(order[static_cast<std::size_t>(s + i)]);
      }
      pf = p.cast<float>();
      loss_sum += ev.run(pf, Xb, Tb, 0, n, &g);
      gd = g.cast<double>();
      ++batches;
      ++step;
      m = beta1 * m + (1 - beta1) * gd;
      v2 = beta2 * v2 + (1 - beta2) * gd.cwiseProduct(gd);
      double c1 = 1 - std::pow(beta1, static_cast<double>(step));
      double c2 = 1 - std::pow(beta2, static_cast<double>(step));
      p.array() -= lr * (m.array() / c1) / ((v2.array() / c2).sqrt() + eps);
    }
    rep.adam_epochs = epoch + 1;
    validate("adam",
             static_cast<double>(epoch + 1) / (opt.adam_epochs + 1)
               * (opt.lbfgs_iterations > 0 ? 0.5 : 1.0),
             loss_sum / static_cast<double>(std::max(1L, batches)));
  }
  p = best;

  // -- L-BFGS on the full training set
  // -------------------------------------------
  if (opt.lbfgs_iterations > 0 && elapsed() < total_budget) {
    std::deque<Eigen::VectorXd> S, Yh;
    std::deque<double> rho;
    Eigen::VectorXd grad, grad_new, dir, p_new;
    // Full-batch loss and gradient, in chunks to bound memory; products in
    // float, sums in double.
    auto full = [&](const Eigen::VectorXd& params, Eigen::VectorXd& gr) {
      const Eigen::Index chunk = 16384;
      gr.setZero(lay.total);
      vecf part;
      vecf pfl = params.cast<float>();
      double loss = 0;
      for (Eigen::Index i = 0; i < n_train; i += chunk) {
        auto n = std::min(chunk, n_train - i);
        loss += ev.run(pfl, Xn, Tn, i, n, &part) * static_cast<double>(n);
        gr += part.cast<double>() * static_cast<double>(n);
      }
      gr /= static_cast<double>(n_train);
      return loss / static_cast<double>(n_train);
    };
    double f = full(p, grad);
    int since_best = 0;
    for (int it = 0; it < opt.lbfgs_iterations; ++it) {
      if (elapsed() > total_budget) {
        rep.stop_reason = "time budget";
        break;
      }
      // Two-loop recursion.
      dir = -grad;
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
        p_new = p + t * dir;
        f_new = full(p_new, grad_new);
        if (f_new <= f + 1e-4 * t * slope) {
          accepted = true;
          break;
        }
        t *= 0.5;
      }
      if (!accepted) {
        rep.stop_reason = "line search failed";
        break;
      }
      Eigen::VectorXd s = p_new - p, y = grad_new - grad;
      double sy = s.dot(y);
      if (sy > 1e-12 * s.norm() * y.norm()) {
        S.push_back(s);
        Yh.push_back(y);
        rho.push_back(1.0 / sy);
        if (static_cast<int>(S.size()) > opt.lbfgs_history) {
          S.pop_front();
          Yh.pop_front();
          rho.pop_front();
        }
      }
      p = p_new;
      grad = grad_new;
      f = f_new;
      rep.lbfgs_iterations = it + 1;
      if ((it + 1) % opt.validate_every == 0) {
        double time_frac = elapsed() / total_budget;
        double it_frac = static_cast<double>(it + 1) / opt.lbfgs_iterations;
        bool improved = validate(
          "lbfgs", 0.5 + 0.5 * std::min(1.0, std::max(time_frac, it_frac)), f);
        since_best = improved ? 0 : since_best + opt.validate_every;
        if (since_best >= opt.patience) {
          rep.stop_reason = "early stopping";
          break;
        }
      }
    }
  }
  p = best;
  unflatten(p, lay, net);
  pf = p.cast<float>();
  rep.seconds = elapsed();
  // Final figures in double precision, in output units.
  Eigen::VectorXd ev_val = errors(net, Xv, Yv);
  rep.val_rms = std::sqrt(ev_val.squaredNorm() / static_cast<double>(n_val));
  rep.val_max = ev_val.maxCoeff();
  std::vector<double> sorted(ev_val.data(), ev_val.data() + ev_val.size());
  std::sort(sorted.begin(), sorted.end());
  rep.val_p95 = sorted[static_cast<std::size_t>(0.95 * (sorted.size() - 1))];
  rep.train_rms = rms_output_units(ev, pf, Xn, Tn, net.out_scale);
  return rep;
}

} // namespace darwin::neural
