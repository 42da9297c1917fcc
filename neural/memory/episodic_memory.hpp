#pragma once
/// @file
/// The neural episodic memory (ALGORITHMS 2.2-2.3): clipped Hebbian storage
/// of sparse 20 x 50 episodes into a 1000 x 1000 connectivity, and recall
/// from a partial cue through the relaxation dynamics
///   I_inh = max(0, -alpha + beta sum V)
///   u += dt (-lambda u + T V - I_inh),  V = max(u, 0)
/// which only ever touches the columns of T whose unit is active.

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "neural/memory/sheet.hpp"

namespace darwin::neural::memory {

/// Recall dynamics; the defaults are the original C++ code's tested values.
struct recall_params {
  double alpha = 30;
  double beta = 3.5;
  double dt = 0.0015;
  double lambda = 0.01;
  int steps = 500;
};

/// Outcome of one recall.
struct recall_result {
  /// Recalled neurons: V > 0 and excited by the other recalled units
  /// (T V > 0), ascending.
  std::vector<int> active;
  int steps = 0;    ///< relaxation steps run
  int rebuilds = 0; ///< times the set of active units changed
};

class episodic_memory {
public:
  episodic_memory();

  /// Stores an episode (active neurons, each < 1000) online: T_ij = 1 for
  /// every co-active pair i != j. Returns its index. Throws sheet_error for
  /// an empty episode or a neuron off the sheet.
  std::size_t store(std::vector<int> active);

  /// Sets T_ij = T_ji = 1 for connections that no stored episode explains
  /// (an imported connectivity). Throws sheet_error off the sheet or for
  /// i == j.
  void connect(int i, int j);

  /// Connections of T that no stored episode explains, i < j.
  std::vector<std::pair<int, int>> unexplained() const;

  /// Recalls from a cue (neurons set to 1 at the start).
  recall_result recall(const std::vector<int>& cue,
                       const recall_params& p = {}) const;

  const std::vector<std::vector<int>>& episodes() const noexcept {
    return episodes_;
  }
  /// Share of ones in T (off the diagonal).
  double density() const;
  /// T as 0/1 floats, column j = the units that j excites.
  const Eigen::MatrixXf& connectivity() const noexcept { return T_; }

private:
  Eigen::MatrixXf T_;
  std::vector<std::vector<int>> episodes_;
  std::size_t ones_ = 0;
};

} // namespace darwin::neural::memory
