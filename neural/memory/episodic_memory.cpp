#include "neural/memory/episodic_memory.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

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
  // Event-driven, exact up to rounding. Between two changes of the active
  // set S (a unit crossing zero) the dynamics are linear:
  //   u(t+1) = a u(t) + dt (T[:,S] u_S(t) - inh(t)),   a = 1 - dt lambda,
  // so with A(n) = sum_t a^(n-1-t) u_S(t) and B(n) = sum_t a^(n-1-t) inh(t)
  // over the epoch's steps,
  //   u(k0 + n) = a^n u(k0) + dt (T[:,S] A(n) - B(n)).
  // Only the active units are stepped (|S|^2 per step). An inactive unit at
  // distance d = -u below zero rises by at most g(t) = dt max(0, sum V -
  // inh) per step (T <= 1), and the leak shrinks d by at most the factor a
  // per step, so it cannot cross zero before the summed g reaches a^K d: it
  // is evaluated only then (a min-heap on that key). At a change of S every
  // unit is brought up to date with one product over S's columns, and a new
  // epoch starts. Units no active unit reaches get no input: never watched.
  const float a = 1.0f - dt * leak;
  const float shrink =
    std::pow(a, static_cast<float>(std::max(1, p.steps))) * 0.999f;
  std::vector<int> support;
  for (int i = 0; i < neurons; ++i)
    if (u[i] > 0)
      support.push_back(i);
  recall_result res;
  Eigen::VectorXf reach = Eigen::VectorXf::Zero(neurons);
  for (int j : support)
    reach += T_.col(j);
  Eigen::VectorXf u0, uS, A, cS;
  Eigen::MatrixXf TSS;
  using entry = std::pair<float, int>; // key, unit
  std::vector<entry> heap;
  const auto later = std::greater<>{};
  float B = 0, G = 0, pow_a = 1;
  auto begin_epoch = [&] {
    const auto n = static_cast<long>(support.size());
    u0 = u;
    uS.resize(n);
    TSS.resize(n, n);
    for (long c = 0; c < n; ++c) {
      const auto col = T_.col(support[static_cast<std::size_t>(c)]);
      uS[c] = u[support[static_cast<std::size_t>(c)]];
      for (long r = 0; r < n; ++r)
        TSS(r, c) = col[support[static_cast<std::size_t>(r)]];
    }
    A = Eigen::VectorXf::Zero(n);
    B = G = 0;
    pow_a = 1;
    heap.clear();
    for (int i = 0; i < neurons; ++i)
      if (reach[i] > 0.5f && u[i] <= 0)
        heap.emplace_back(shrink * -u[i], i);
    std::make_heap(heap.begin(), heap.end(), later);
    ++res.rebuilds;
  };
  // u of an inactive unit now, from the epoch's start.
  auto value = [&](int i) {
    float c = 0;
    for (std::size_t k = 0; k < support.size(); ++k)
      c += T_(i, support[k]) * A[static_cast<long>(k)];
    return pow_a * u0[i] + dt * (c - B);
  };
  // Every unit up to date (the active ones are, by stepping).
  auto end_epoch = [&] {
    Eigen::VectorXf input = Eigen::VectorXf::Zero(neurons);
    for (std::size_t k = 0; k < support.size(); ++k)
      input.noalias() += A[static_cast<long>(k)] * T_.col(support[k]);
    u = pow_a * u0 + dt * (input - Eigen::VectorXf::Constant(neurons, B));
    for (std::size_t k = 0; k < support.size(); ++k)
      u[support[k]] = uS[static_cast<long>(k)];
  };
  if (!support.empty())
    begin_epoch();
  std::vector<int> now;
  for (int k = 0; k < p.steps && !support.empty(); ++k) {
    const float sum = uS.sum();
    const float inh = std::max(
      0.0f, static_cast<float>(-p.alpha + p.beta * static_cast<double>(sum)));
    cS.noalias() = TSS * uS;
    A = a * A + uS;
    B = a * B + inh;
    pow_a *= a;
    G += dt * std::max(0.0f, sum - inh);
    uS = a * uS + dt * (cS - Eigen::VectorXf::Constant(uS.size(), inh));
    res.steps = k + 1;
    bool changed = (uS.array() <= 0).any();
    while (!heap.empty() && heap.front().first <= G) {
      std::pop_heap(heap.begin(), heap.end(), later);
      const int i = heap.back().second;
      const float ui = value(i);
      if (ui > 0) {
        changed = true;
        heap.pop_back();
        continue;
      }
      // Later than now, also for a unit sitting at zero.
      heap.back().first = std::max(G + shrink * -ui, std::nextafter(G, 1e30f));
      std::push_heap(heap.begin(), heap.end(), later);
    }
    if (!changed)
      continue;
    end_epoch();
    now.clear();
    for (int i = 0; i < neurons; ++i)
      if (u[i] > 0)
        now.push_back(i);
    for (int j : now)
      if (!std::binary_search(support.begin(), support.end(), j))
        reach += T_.col(j);
    for (int j : support)
      if (!std::binary_search(now.begin(), now.end(), j))
        reach -= T_.col(j);
    support.swap(now);
    if (!support.empty())
      begin_epoch();
  }
  if (!support.empty())
    end_epoch();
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
