#pragma once
/// @file
/// Self-organising maps (docs/memory_and_hubs.md, Hubs, manual eq. 6):
/// Gaussian-kernel activation with lateral inhibition, and Kohonen training on
/// a line of neurons.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace darwin::neural {

/// a_i = gain exp(-|w_i - s| / width); a_i -= inhibition sum_{j!=i} a_j;
/// clipped at 0, normalised by the maximum. Word map: 5.64, 0.25, 0.03;
/// colour and shape maps: 1, 40, 0.035.
struct som_activation {
  double gain = 1;
  double width = 40;
  double inhibition = 0.035;
};

struct kohonen_options {
  int epochs = 300;
  double rate_start = 0.5, rate_end = 0.01;
  double radius_start = 0; ///< 0: a quarter of the map
  double radius_end = 0.5;
  uint64_t seed = 1;
};

class som {
public:
  som() = default;
  som(int neurons, int inputs, som_activation a);

  int neurons() const { return static_cast<int>(W.rows()); }
  int inputs() const { return static_cast<int>(W.cols()); }

  /// Activity for stimulus `s` (size inputs()); throws
  /// std::invalid_argument for a wrong size.
  Eigen::VectorXd activate(const Eigen::VectorXd& s) const;
  /// Best-matching unit.
  int winner(const Eigen::VectorXd& s) const;

  /// Kohonen rule on a line topology: every epoch visits the samples in a
  /// seeded random order; rate and neighbourhood radius decay
  /// exponentially. Weights start at seeded random samples plus noise.
  void train(const std::vector<Eigen::VectorXd>& samples,
             const kohonen_options& o = {});

  Eigen::MatrixXd W; ///< neurons x inputs
  som_activation act;
};

/// The bidirectional relaxation between property maps x and a hub h of
/// manual eqs. 7-8, Euler steps of size `rate`:
///   h += rate (-h + (1 - beta) W x)
///   x += rate (-x + (1 - beta) s + beta W^T h)
/// with the stimulus s held as the maps' bottom-up input; values below
/// `floor` are set to 0. (The Euler form without the held stimulus
/// and with gain 1.3 on the top-down term is a power iteration: it forgets
/// the stimulus and settles on W's leading pattern, whatever was shown.)
/// Stable while beta (1 - beta) lambda_max(W^T W) < 1. Returns h; `x` is
/// the maps' settled activity (the top-down completion of s).
Eigen::VectorXd relax(const Eigen::MatrixXd& W, const Eigen::VectorXd& s,
                      Eigen::VectorXd* x = nullptr, int steps = 500,
                      double rate = 0.015, double beta = 0.2,
                      double floor = 1e-4);

} // namespace darwin::neural
