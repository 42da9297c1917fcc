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

void episodic_memory::connect(int i, int j) {
  if (i < 0 || i >= neurons || j < 0 || j >= neurons || i == j)
    throw sheet_error("no connection " + std::to_string(i) + " - "
                      + std::to_string(j) + " on the sheet");
  for (auto [a, b] : {std::pair{i, j}, std::pair{j, i}})
    if (T_(a, b) == 0.0f) {
      T_(a, b) = 1.0f;
      ++ones_;
    }
}

std::vector<std::pair<int, int>> episodic_memory::unexplained() const {
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> derived =
    Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(
      neurons, neurons, false);
  for (const auto& e : episodes_)
    for (int i : e)
      for (int j : e)
        derived(i, j) = true;
  std::vector<std::pair<int, int>> out;
  for (int j = 0; j < neurons; ++j)
    for (int i = 0; i < j; ++i)
      if (T_(i, j) != 0.0f && !derived(i, j))
        out.emplace_back(i, j);
  return out;
}

double episodic_memory::density() const {
  return static_cast<double>(ones_)
         / (static_cast<double>(neurons) * (neurons - 1));
}

recall_result episodic_memory::recall(const std::vector<int>& cue,
                                      const recall_params& p) const {
  Eigen::VectorXf u = Eigen::VectorXf::Zero(neurons);
  for (int n : cue) {
    if (n < 0 || n >= neurons)
      throw sheet_error("cue neuron " + std::to_string(n)
                        + " is not on the sheet");
    u[n] = 1.0f;
  }
  const auto dt = static_cast<float>(p.dt);
  const auto leak = static_cast<float>(p.lambda);
  // V = max(u, 0) is sparse and its support changes rarely: keep the block
  // of T that matters - the columns of the active units, restricted to the
  // rows they reach - and rebuild it only when the support changes. Rows no
  // active unit reaches get no input; they only leak and feel inhibition.
  std::vector<int> support, next, reached, candidates;
  Eigen::VectorXf reach(neurons);
  Eigen::MatrixXf block;
  Eigen::VectorXf v, input;
  for (int i = 0; i < neurons; ++i)
    if (u[i] > 0)
      next.push_back(i);
  recall_result res;
  for (int k = 0; k < p.steps && !next.empty(); ++k) {
    if (next != support) {
      support = next;
      reached.clear();
      reach.setZero();
      for (int j : support)
        reach += T_.col(j);
      for (int i = 0; i < neurons; ++i)
        if (reach[i] > 0)
          reached.push_back(i);
      block.resize(static_cast<long>(reached.size()),
                   static_cast<long>(support.size()));
      for (std::size_t c = 0; c < support.size(); ++c)
        for (std::size_t r = 0; r < reached.size(); ++r)
          block(static_cast<long>(r), static_cast<long>(c)) =
            T_(reached[r], support[c]);
      v.resize(static_cast<long>(support.size()));
      // Only these units can be active after a step: any other has u <= 0
      // and no input, and leak and inhibition never lift it above zero.
      candidates.clear();
      std::set_union(reached.begin(), reached.end(), support.begin(),
                     support.end(), std::back_inserter(candidates));
      ++res.rebuilds;
      res.block_cells += block.size();
    }
    for (std::size_t c = 0; c < support.size(); ++c)
      v[static_cast<long>(c)] = u[support[c]];
    const float inh = std::max(
      0.0f,
      static_cast<float>(-p.alpha + p.beta * static_cast<double>(v.sum())));
    input.noalias() = block * v;
    u -= dt * (leak * u + Eigen::VectorXf::Constant(neurons, inh));
    for (std::size_t r = 0; r < reached.size(); ++r)
      u[reached[r]] += dt * input[static_cast<long>(r)];
    next.clear();
    for (int i : candidates)
      if (u[i] > 0)
        next.push_back(i);
    res.steps = k + 1;
  }
  // Read out the units that are active AND held by the network: a cue unit
  // that no stored episode connects to keeps its start value (the leak is
  // slow and inhibition only engages above alpha / beta active units), but
  // it is not a memory.
  Eigen::VectorXf held = Eigen::VectorXf::Zero(neurons);
  for (int j = 0; j < neurons; ++j)
    if (u[j] > 0)
      held.noalias() += u[j] * T_.col(j);
  for (int i = 0; i < neurons; ++i)
    if (u[i] > 0 && held[i] > 0)
      res.active.push_back(i);
  return res;
}

} // namespace darwin::neural::memory
