#include "neural/memory/episodic_memory.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>

namespace darwin::neural::memory {

std::vector<int> context_code(std::size_t index, int units, int per_episode) {
  if (units < 0 || per_episode < 0 || per_episode > units)
    throw std::invalid_argument("context code: " + std::to_string(per_episode)
                                + " units of " + std::to_string(units)
                                + " (per episode must be 0..context units)");
  std::mt19937 rng(static_cast<std::mt19937::result_type>(index + 1));
  std::vector<char> taken(static_cast<std::size_t>(units), 0);
  std::vector<int> out;
  // Rejection against the largest multiple of `units` the generator draws,
  // so every unit is equally likely and the draw is the same everywhere.
  const auto span = static_cast<uint64_t>(std::mt19937::max()) + 1;
  const uint64_t limit =
    units > 0 ? span - span % static_cast<uint64_t>(units) : 0;
  while (static_cast<int>(out.size()) < per_episode) {
    const uint64_t r = rng();
    if (r >= limit)
      continue;
    const auto c = static_cast<int>(r % static_cast<uint64_t>(units));
    if (!taken[static_cast<std::size_t>(c)]) {
      taken[static_cast<std::size_t>(c)] = 1;
      out.push_back(c);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

episodic_memory::episodic_memory(storage_params s)
  : storage_(s) {
  context_code(0, s.context_units, s.context_per_episode); // validates
  units_ = neurons + s.context_units;
  words_ = (static_cast<std::size_t>(units_) + 63) / 64;
  bits_.assign(words_ * static_cast<std::size_t>(units_), 0);
}

void episodic_memory::set(int i, int j) {
  bits_[static_cast<std::size_t>(j) * words_
        + static_cast<std::size_t>(i >> 6)] |= uint64_t{1} << (i & 63);
}

Eigen::MatrixXf episodic_memory::dense(int n) const {
  Eigen::MatrixXf T(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      T(i, j) = linked(i, j) ? 1.0f : 0.0f;
  return T;
}

std::vector<int> episodic_memory::context_of(std::size_t k) const {
  if (k >= episodes_.size())
    throw std::out_of_range("no stored episode " + std::to_string(k));
  return context_code(k, storage_.context_units, storage_.context_per_episode);
}

std::size_t episodic_memory::store(std::vector<int> active) {
  std::sort(active.begin(), active.end());
  active.erase(std::unique(active.begin(), active.end()), active.end());
  if (active.empty())
    throw sheet_error("cannot store an empty episode");
  for (int n : active)
    if (n < 0 || n >= neurons)
      throw sheet_error("neuron " + std::to_string(n) + " is not on the sheet");
  std::vector<int> all = active;
  for (int c : context_code(episodes_.size(), storage_.context_units,
                            storage_.context_per_episode))
    all.push_back(neurons + c);
  for (int i : all)
    for (int j : all)
      if (i != j && !linked(i, j)) {
        set(i, j);
        ones_ += i < neurons && j < neurons;
      }
  episodes_.push_back(std::move(active));
  return episodes_.size() - 1;
}

void episodic_memory::connect(int i, int j) {
  if (i < 0 || i >= neurons || j < 0 || j >= neurons || i == j)
    throw sheet_error("no connection " + std::to_string(i) + " - "
                      + std::to_string(j) + " on the sheet");
  for (auto [a, b] : {std::pair{i, j}, std::pair{j, i}})
    if (!linked(a, b)) {
      set(a, b);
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
      if (linked(i, j) && !derived(i, j))
        out.emplace_back(i, j);
  return out;
}

double episodic_memory::density() const {
  return static_cast<double>(ones_)
         / (static_cast<double>(neurons) * (neurons - 1));
}

} // namespace darwin::neural::memory
