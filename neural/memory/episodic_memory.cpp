#include "neural/memory/episodic_memory.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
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

Eigen::MatrixXf episodic_memory::full_connectivity() const {
  Eigen::MatrixXf T(units_, units_);
  for (int j = 0; j < units_; ++j)
    for (int i = 0; i < units_; ++i)
      T(i, j) = linked(i, j) ? 1.0f : 0.0f;
  return T;
}

Eigen::MatrixXf episodic_memory::connectivity() const {
  Eigen::MatrixXf T(neurons, neurons);
  for (int j = 0; j < neurons; ++j)
    for (int i = 0; i < neurons; ++i)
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

recall_result episodic_memory::recall(const std::vector<int>& cue,
                                      const recall_params& p) const {
  const int N = units_;
  Eigen::VectorXf u0 = Eigen::VectorXf::Zero(N);
  u0.tail(N - neurons).setConstant(static_cast<float>(p.context_rest));
  for (int n : cue) {
    if (n < 0 || n >= neurons)
      throw sheet_error("cue neuron " + std::to_string(n)
                        + " is not on the sheet");
    u0[n] = 1.0f;
  }
  const auto dt = static_cast<float>(p.dt);
  const auto leak = static_cast<float>(p.lambda);
  // Event-driven, exact up to rounding. Every unit obeys the same linear
  // update whether it is active or not (T_ii = 0: its own V never feeds
  // it), only V = max(u, 0) is not linear, so after t steps
  //   u_i(t) = a^t (u_i(0) + dt (sum_k T_ik Ah_k(t) - Bh_pool(t))),
  //   a = 1 - dt lambda,  Ah_k(t) = sum_{s<t} a^-(s+1) V_k(s),
  //   Bh_pool(t) = sum_{s<t} a^-(s+1) inh_pool(s)
  // (pool = the sheet or the context units, each with its own inhibition),
  // where only units that were ever active have Ah_k != 0. The active set S
  // is stepped (|S|^2 per step). An inactive unit at distance d = -u below
  // zero rises by at most g(t) = dt max(0, sum V - inh_pool) per step
  // (T <= 1), and the leak shrinks d by at most the factor a per step, so
  // it cannot cross zero before its pool's summed g reaches a^K d: it is
  // evaluated (by the closed form, |ever active| terms) only then, from a
  // min-heap per pool on that key. Units no active unit ever reached had no
  // input: they are not watched, and their u is a^t (u(0) - dt Bh).
  const float a = 1.0f - dt * leak;
  const float shrink =
    std::pow(a, static_cast<float>(std::max(1, p.steps))) * 0.999f;
  recall_result res;
  using entry = std::pair<float, int>; // key, unit
  struct pool {
    std::vector<entry> heap;
    float Bh = 0, G = 0; // scaled summed inhibition, summed growth bound
  };
  pool sheet, context;
  auto pool_of = [&](int i) -> pool& { return i < neurons ? sheet : context; };
  const auto later = std::greater<>{};
  float pow_a = 1;        // a^t
  float inv_next = 1 / a; // a^-(t+1)
  Eigen::VectorXf Ah = Eigen::VectorXf::Zero(N);
  // sum_k T_ik Ah_k over the units k that were active and are not now: their
  // Ah no longer changes, so this input is kept up to date as they leave
  // and rejoin, and the closed form costs |S| terms.
  Eigen::VectorXf frozen = Eigen::VectorXf::Zero(N);
  std::vector<char> is_ever(static_cast<std::size_t>(N), 0);
  std::vector<char> watched(static_cast<std::size_t>(N), 0);
  std::vector<int> support; // the active units, ascending (sheet first)
  Eigen::VectorXf uS, cS, inhS, Ah_S; // Ah_S: Ah of the active units
  Eigen::MatrixXf TSS;
  long sheet_n = 0; // active sheet units: support[0, sheet_n)
  for (int i = 0; i < N; ++i)
    if (u0[i] > 0)
      support.push_back(i);
  auto column = [&](int j) {
    return bits_.data() + static_cast<std::size_t>(j) * words_;
  };
  auto for_each_linked = [&](int j, auto&& f) {
    const uint64_t* col = column(j);
    for (std::size_t w = 0; w < words_; ++w)
      for (uint64_t b = col[w]; b != 0; b &= b - 1)
        f(static_cast<int>(w * 64) + __builtin_ctzll(b));
  };
  auto closed_form = [&](int i) {
    ++res.evaluations;
    float c = frozen[i];
    const uint64_t* col = column(i); // T is symmetric: T_ik = T_ki
    const int* idx = support.data();
    const float* AhS = Ah_S.data();
    const auto n = static_cast<long>(support.size());
#pragma omp simd reduction(+ : c)
    for (long m = 0; m < n; ++m) {
      const int k = idx[m];
      c += static_cast<float>((col[k >> 6] >> (k & 63)) & 1u) * AhS[m];
    }
    return pow_a * (u0[i] + dt * (c - pool_of(i).Bh));
  };
  auto watch = [&](int i, float ui) {
    pool& q = pool_of(i);
    q.heap.emplace_back(
      std::max(q.G + shrink * -ui, std::nextafter(q.G, 1e30f)), i);
    std::push_heap(q.heap.begin(), q.heap.end(), later);
  };
  // S changed: its block of T, and every unit a newly active unit reaches
  // watched from now on.
  auto take = [&](const std::vector<int>& joined) {
    const auto n = static_cast<long>(support.size());
    TSS.resize(n, n);
    Ah_S.resize(n);
    sheet_n = 0;
    for (long c = 0; c < n; ++c) {
      const int j = support[static_cast<std::size_t>(c)];
      const uint64_t* col = column(j);
      sheet_n += j < neurons;
      Ah_S[c] = Ah[j];
      const int* idx = support.data();
      float* out = TSS.col(c).data();
#pragma omp simd
      for (long r = 0; r < n; ++r) {
        const int i = idx[r];
        out[r] = static_cast<float>((col[i >> 6] >> (i & 63)) & 1u);
      }
    }
    for (int j : joined)
      watched[static_cast<std::size_t>(j)] = 1;
    for (int j : joined) {
      const bool was = is_ever[static_cast<std::size_t>(j)];
      is_ever[static_cast<std::size_t>(j)] = 1;
      const float Aj = Ah[j];
      for_each_linked(j, [&](int i) {
        if (was)
          frozen[i] -= Aj;
        if (!watched[static_cast<std::size_t>(i)]) {
          watched[static_cast<std::size_t>(i)] = 1;
          // Never reached before: no input so far.
          watch(i, pow_a * (u0[i] - dt * pool_of(i).Bh));
        }
      });
    }
    ++res.rebuilds;
    res.most_active = std::max(res.most_active, static_cast<int>(n));
  };
  uS.resize(static_cast<long>(support.size()));
  for (std::size_t k = 0; k < support.size(); ++k)
    uS[static_cast<long>(k)] = u0[support[k]];
  if (!support.empty())
    take(support);
  std::vector<int> joined, next;
  std::vector<std::pair<int, float>> joined_at;
  std::vector<float> next_u;
  for (int k = 0; k < p.steps && !support.empty(); ++k) {
    const long n = uS.size();
    const float sum_sheet = uS.head(sheet_n).sum();
    const float sum_context = uS.tail(n - sheet_n).sum();
    const float sum = sum_sheet + sum_context;
    const float inh_sheet = std::max(
      0.0f,
      static_cast<float>(-p.alpha + p.beta * static_cast<double>(sum_sheet)));
    const float inh_context = std::max(
      0.0f,
      static_cast<float>(-p.context_alpha
                         + p.context_beta * static_cast<double>(sum_context)));
    inhS.resize(n);
    inhS.head(sheet_n).setConstant(inh_sheet);
    inhS.tail(n - sheet_n).setConstant(inh_context);
    cS.noalias() = TSS * uS;
    Ah_S += inv_next * uS;
    sheet.Bh += inv_next * inh_sheet;
    context.Bh += inv_next * inh_context;
    pow_a *= a;
    inv_next /= a;
    sheet.G += dt * std::max(0.0f, sum - inh_sheet);
    context.G += dt * std::max(0.0f, sum - inh_context);
    uS = a * uS + dt * (cS - inhS);
    res.steps = k + 1;
    joined_at.clear();
    for (pool* q : {&sheet, &context}) {
      auto& heap = q->heap;
      while (!heap.empty() && heap.front().first <= q->G) {
        std::pop_heap(heap.begin(), heap.end(), later);
        const int i = heap.back().second;
        heap.pop_back();
        const float ui = closed_form(i);
        if (ui > 0)
          joined_at.emplace_back(i, ui);
        else
          watch(i, ui); // later than now, also for a unit sitting at zero
      }
    }
    const bool left = (uS.array() <= 0).any();
    if (joined_at.empty() && !left)
      continue;
    for (std::size_t c = 0; c < support.size(); ++c)
      Ah[support[c]] = Ah_S[static_cast<long>(c)];
    // The new active set, ascending; units that left are watched again.
    std::sort(joined_at.begin(), joined_at.end());
    joined.clear();
    for (auto [i, ui] : joined_at)
      joined.push_back(i);
    next.clear();
    next_u.clear();
    std::size_t jn = 0;
    for (std::size_t c = 0; c <= support.size(); ++c) {
      const int here = c < support.size() ? support[c] : N;
      for (; jn < joined.size() && joined[jn] < here; ++jn) {
        next.push_back(joined[jn]);
        next_u.push_back(joined_at[jn].second);
      }
      if (c == support.size())
        break;
      const float uc = uS[static_cast<long>(c)];
      if (uc > 0) {
        next.push_back(here);
        next_u.push_back(uc);
      } else {
        watch(here, uc);
        const float Ak = Ah[here];
        for_each_linked(here, [&](int i) { frozen[i] += Ak; });
      }
    }
    support.swap(next);
    uS = Eigen::Map<const Eigen::VectorXf>(next_u.data(),
                                           static_cast<long>(next_u.size()));
    take(joined);
  }
  // Read out the sheet units that are active AND held by the network: a
  // cue unit that no stored episode connects to keeps its start value (the
  // leak is slow and inhibition only engages above alpha / beta active
  // units), but it is not a memory.
  if (!support.empty()) {
    cS.noalias() = TSS * uS;
    for (long c = 0; c < sheet_n; ++c)
      if (uS[c] > 0 && cS[c] > 0)
        res.active.push_back(support[static_cast<std::size_t>(c)]);
  }
  return res;
}

} // namespace darwin::neural::memory
