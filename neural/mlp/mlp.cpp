#include "neural/mlp/mlp.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace darwin::neural {

mlp::mlp(std::vector<int> sizes)
  : sizes_(std::move(sizes)) {
  if (sizes_.size() < 2)
    throw std::invalid_argument("mlp: need at least input and output sizes");
  for (auto s : sizes_)
    if (s <= 0)
      throw std::invalid_argument("mlp: layer sizes must be positive");
  for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
    W.emplace_back(Eigen::MatrixXd::Zero(sizes_[l + 1], sizes_[l]));
    b.emplace_back(Eigen::VectorXd::Zero(sizes_[l + 1]));
  }
  in_mean = Eigen::VectorXd::Zero(inputs());
  in_scale = Eigen::VectorXd::Ones(inputs());
  out_mean = Eigen::VectorXd::Zero(outputs());
  out_scale = Eigen::VectorXd::Ones(outputs());
}

void mlp::init_random(uint64_t seed) {
  std::mt19937_64 rng{seed};
  for (std::size_t l = 0; l < W.size(); ++l) {
    double limit =
      std::sqrt(6.0 / static_cast<double>(W[l].rows() + W[l].cols()));
    std::uniform_real_distribution<double> u{-limit, limit};
    for (Eigen::Index i = 0; i < W[l].size(); ++i)
      W[l].data()[i] = u(rng);
    b[l].setZero();
  }
}

std::size_t mlp::parameters() const noexcept {
  std::size_t n = 0;
  for (std::size_t l = 0; l < W.size(); ++l)
    n += static_cast<std::size_t>(W[l].size() + b[l].size());
  return n;
}

mlp::workspace mlp::make_workspace() const {
  workspace ws;
  for (auto s : sizes_) {
    ws.a.emplace_back(Eigen::VectorXd::Zero(s));
    ws.g.emplace_back(Eigen::MatrixXd::Zero(outputs(), s));
  }
  return ws;
}

void mlp::forward(const Eigen::Ref<const Eigen::VectorXd>& x, workspace& ws,
                  Eigen::Ref<Eigen::VectorXd> y) const {
  if (x.size() != inputs() || y.size() != outputs())
    throw std::invalid_argument(
      "mlp::forward: input " + std::to_string(x.size()) + ", output "
      + std::to_string(y.size()) + " for a " + std::to_string(inputs()) + "-"
      + std::to_string(outputs()) + " network");
  ws.a[0] = (x - in_mean).cwiseQuotient(in_scale);
  const auto last = W.size() - 1;
  for (std::size_t l = 0; l < W.size(); ++l) {
    ws.a[l + 1].noalias() = W[l] * ws.a[l];
    ws.a[l + 1] += b[l];
    if (l != last)
      ws.a[l + 1] = ws.a[l + 1].array().tanh();
  }
  y = out_mean + out_scale.cwiseProduct(ws.a.back());
}

Eigen::VectorXd mlp::forward(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  auto ws = make_workspace();
  Eigen::VectorXd y(outputs());
  forward(x, ws, y);
  return y;
}

void mlp::jacobian(workspace& ws, Eigen::Ref<Eigen::MatrixXd> J) const {
  if (J.rows() != outputs() || J.cols() != inputs())
    throw std::invalid_argument("mlp::jacobian: wrong output size");
  // Backward from the output: G = diag(out_scale) W_L diag(1 - a^2) ... W_1.
  const auto L = W.size();
  ws.g[L - 1].noalias() = out_scale.asDiagonal() * W[L - 1];
  for (std::size_t l = L - 1; l-- > 0;) {
    ws.g[l + 1].array().rowwise() *=
      (1.0 - ws.a[l + 1].array().square()).transpose();
    // Coefficient-based products: for a 3-row Jacobian they beat the
    // blocked matrix product by several times (PMP hot loop).
    ws.g[l].noalias() = ws.g[l + 1].lazyProduct(W[l]);
  }
  J.noalias() = ws.g[0] * in_scale.cwiseInverse().asDiagonal();
}

void mlp::jacobian_transpose_times(const workspace& ws,
                                   const Eigen::Ref<const Eigen::VectorXd>& v,
                                   workspace& tmp,
                                   Eigen::Ref<Eigen::VectorXd> out) const {
  const auto L = W.size();
  tmp.a[L] = out_scale.cwiseProduct(v);
  for (std::size_t l = L; l-- > 0;) {
    tmp.a[l].noalias() = W[l].transpose() * tmp.a[l + 1];
    if (l > 0)
      tmp.a[l].array() *= 1.0 - ws.a[l].array().square();
  }
  out = tmp.a[0].cwiseQuotient(in_scale);
}

Eigen::MatrixXd
mlp::jacobian(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  auto ws = make_workspace();
  Eigen::VectorXd y(outputs());
  forward(x, ws, y);
  Eigen::MatrixXd J(outputs(), inputs());
  jacobian(ws, J);
  return J;
}

} // namespace darwin::neural
