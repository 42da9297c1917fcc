#include "neural/hubs/som.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace darwin::neural {

som::som(int neurons, int inputs, som_activation a)
  : W(Eigen::MatrixXd::Zero(neurons, inputs))
  , act(a) {
  if (neurons < 1 || inputs < 1)
    throw std::invalid_argument("a map needs neurons and inputs");
}

Eigen::VectorXd som::activate(const Eigen::VectorXd& s) const {
  if (s.size() != W.cols())
    throw std::invalid_argument("stimulus of size " + std::to_string(s.size())
                                + " for a map of " + std::to_string(W.cols())
                                + " inputs");
  Eigen::VectorXd a(W.rows());
  for (Eigen::Index i = 0; i < W.rows(); ++i)
    a[i] = act.gain * std::exp(-(W.row(i).transpose() - s).norm() / act.width);
  const double total = a.sum();
  for (Eigen::Index i = 0; i < a.size(); ++i)
    a[i] = std::max(0.0, a[i] - act.inhibition * (total - a[i]));
  const double mx = a.maxCoeff();
  if (mx > 0)
    a /= mx;
  return a;
}

int som::winner(const Eigen::VectorXd& s) const {
  Eigen::Index best = 0;
  (W.rowwise() - s.transpose()).rowwise().squaredNorm().minCoeff(&best);
  return static_cast<int>(best);
}

void som::train(const std::vector<Eigen::VectorXd>& samples,
                const kohonen_options& o) {
  if (samples.empty())
    throw std::invalid_argument("a map needs samples to learn from");
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0, 0.01);
  std::uniform_int_distribution<std::size_t> pick(0, samples.size() - 1);
  for (Eigen::Index i = 0; i < W.rows(); ++i) {
    const auto& s = samples[pick(rng)];
    if (s.size() != W.cols())
      throw std::invalid_argument("sample of size " + std::to_string(s.size())
                                  + " for a map of " + std::to_string(W.cols())
                                  + " inputs");
    for (Eigen::Index j = 0; j < W.cols(); ++j)
      W(i, j) = s[j] + noise(rng);
  }
  const double r0 = o.radius_start > 0 ? o.radius_start : W.rows() / 4.0;
  std::vector<std::size_t> order(samples.size());
  std::iota(order.begin(), order.end(), 0);
  for (int e = 0; e < o.epochs; ++e) {
    const double f = o.epochs > 1 ? static_cast<double>(e) / (o.epochs - 1) : 1;
    const double rate = o.rate_start * std::pow(o.rate_end / o.rate_start, f);
    const double radius = r0 * std::pow(o.radius_end / r0, f);
    std::shuffle(order.begin(), order.end(), rng);
    for (auto k : order) {
      const auto& s = samples[k];
      const int bmu = winner(s);
      for (Eigen::Index i = 0; i < W.rows(); ++i) {
        const double d = static_cast<double>(i - bmu);
        const double h = std::exp(-d * d / (2 * radius * radius));
        if (h > 1e-4)
          W.row(i) += rate * h * (s.transpose() - W.row(i));
      }
    }
  }
}

Eigen::VectorXd relax(const Eigen::MatrixXd& W, const Eigen::VectorXd& s,
                      Eigen::VectorXd* x_out, int steps, double rate,
                      double beta, double floor) {
  if (s.size() != W.cols())
    throw std::invalid_argument(
      "relax: maps of size " + std::to_string(s.size()) + " for a hub reading "
      + std::to_string(W.cols()));
  Eigen::VectorXd h = Eigen::VectorXd::Zero(W.rows());
  Eigen::VectorXd x = s;
  auto clip = [floor](Eigen::VectorXd& v) {
    v = (v.array() < floor).select(0.0, v);
  };
  for (int k = 0; k < steps; ++k) {
    h += rate * (-h + (1 - beta) * (W * x));
    clip(h);
    x += rate * (-x + (1 - beta) * s + beta * (W.transpose() * h));
    clip(x);
  }
  if (x_out != nullptr)
    *x_out = x;
  return h;
}

} // namespace darwin::neural
