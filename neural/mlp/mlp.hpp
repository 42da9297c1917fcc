#pragma once
/// @file
/// A multilayer perceptron for body schemas (manual eq. 2): tanh hidden
/// layers, linear output, with input and output normalisation, and its
/// Jacobian from the weights (manual eq. 3).

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace darwin::neural {

/// y = out_mean + out_scale .* net((x - in_mean) ./ in_scale), where net has
/// tanh hidden layers and a linear output layer.
class mlp {
public:
  mlp() = default;

  /// Layer sizes [inputs, hidden..., outputs]; at least two entries, each
  /// positive. Weights start at zero: call init_random() or load them.
  explicit mlp(std::vector<int> sizes);

  /// Glorot-uniform weights, zero biases, identity normalisation.
  void init_random(uint64_t seed);

  const std::vector<int>& sizes() const noexcept { return sizes_; }
  int inputs() const noexcept { return sizes_.front(); }
  int outputs() const noexcept { return sizes_.back(); }
  std::size_t layers() const noexcept { return W.size(); }
  /// Number of weights and biases.
  std::size_t parameters() const noexcept;

  /// Pre-allocated activations for the hot loop (no allocation per call).
  struct workspace {
    std::vector<Eigen::VectorXd> a; ///< a[0] normalised input, a[l] layer l
    std::vector<Eigen::MatrixXd> g; ///< g[l]: outputs x sizes[l], Jacobian
  };
  workspace make_workspace() const;

  /// y = f(x); throws std::invalid_argument on a size mismatch.
  Eigen::VectorXd forward(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  /// y = f(x) into `y`, keeping the activations in `ws` for the Jacobian
  /// calls below; does not allocate.
  void forward(const Eigen::Ref<const Eigen::VectorXd>& x, workspace& ws,
               Eigen::Ref<Eigen::VectorXd> y) const;

  /// dy/dx at the x of the last forward(x, ws, y), outputs x inputs; uses
  /// ws.g as scratch and does not allocate.
  void jacobian(workspace& ws, Eigen::Ref<Eigen::MatrixXd> J) const;

  /// J^T v at the x of the last forward(x, ws, y) without forming J: one
  /// backward pass, for a fixed-stiffness J^T loop (the PMP's adaptive
  /// stiffness needs J itself); `tmp` is scratch of ws's shape.
  void jacobian_transpose_times(const workspace& ws,
                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                workspace& tmp,
                                Eigen::Ref<Eigen::VectorXd> out) const;

  /// Convenience: the Jacobian at x (allocates).
  Eigen::MatrixXd jacobian(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  // Parameters, public for the trainer and the file format.
  std::vector<Eigen::MatrixXd> W; ///< W[l]: sizes[l+1] x sizes[l]
  std::vector<Eigen::VectorXd> b; ///< b[l]: sizes[l+1]
  Eigen::VectorXd in_mean, in_scale, out_mean, out_scale;

private:
  std::vector<int> sizes_;
};

} // namespace darwin::neural
