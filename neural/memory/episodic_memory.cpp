#include "neural/memory/episodic_memory.hpp"

#include <algorithm>

namespace darwin::neural::memory {

episodic_memory::episodic_memory()
  : T_(Eigen::MatrixXf::Zero(neurons, neurons)) {}

std::size_t episodic_memory::store(std::vector<int> active) {
  std::sort(active.begin(), active.end());
  active.erase(std::unique(active.begin(), active.end()), active.end());
  if (active.empty())
    throw sheet_error("cannot store an empty episode");
  for (int n : active)
    if (n < 0 || n >= neurons)
      throw sheet_error("neuron " + std::to_string(n) + " is not on the sheet");
  for (int i : active)
    for (int j : active)
      if (i != j && T_(i, j) == 0.0f) {
        T_(i, j) = 1.0f;
        ++ones_;
      }
  episodes_.push_back(std::move(active));
  return episodes_.size() - 1;
}

double episodic_memory::density() const {
  return static_cast<double>(ones_)
         / (static_cast<double>(neurons) * (neurons - 1));
}

recall_result episodic_memory::recall(const std::vector<int>& cue,
                                      const recall_params& p) const {
  Eigen::VectorXf u = Eigen::VectorXf::Zero(neurons);
  Eigen::VectorXf input(neurons);
  std::vector<int> support;
  for (int n : cue) {
    if (n < 0 || n >= neurons)
      throw sheet_error("cue neuron " + std::to_string(n)
                        + " is not on the sheet");
    u[n] = 1.0f;
  }
  const auto dt = static_cast<float>(p.dt);
  const auto leak = static_cast<float>(p.lambda);
  recall_result res;
  for (int k = 0; k < p.steps; ++k) {
    // V = max(u, 0) is sparse: gather its support once per step.
    support.clear();
    float sum_v = 0;
    for (int i = 0; i < neurons; ++i)
      if (u[i] > 0) {
        support.push_back(i);
        sum_v += u[i];
      }
    if (support.empty())
      break; // nothing left to recall
    const float inh = std::max(
      0.0f, static_cast<float>(-p.alpha + p.beta * static_cast<double>(sum_v)));
    input.setZero();
    for (int j : support)
      input.noalias() += u[j] * T_.col(j);
    u += dt * (input - leak * u);
    u.array() -= dt * inh;
    res.steps = k + 1;
  }
  // Read out the units that are active AND held by the network: a cue unit
  // that no stored episode connects to keeps its start value (the leak is
  // slow and inhibition only engages above alpha / beta active units), but
  // it is not a memory.
  input.setZero();
  for (int j = 0; j < neurons; ++j)
    if (u[j] > 0)
      input.noalias() += u[j] * T_.col(j);
  for (int i = 0; i < neurons; ++i)
    if (u[i] > 0 && input[i] > 0)
      res.active.push_back(i);
  return res;
}

} // namespace darwin::neural::memory
