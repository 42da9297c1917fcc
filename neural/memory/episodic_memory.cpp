#include "neural/memory/episodic_memory.hpp"

#include <algorithm>
#include <cmath>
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
  // where only units that were ever active have Ah_k != 0, and the part of
  // the sum over units that were active and are not now no longer changes
  // ("frozen", updated as units leave and rejoin). The active set S is
  // stepped (|S|^2 per step, T between S's units kept by slot: a unit
  // joins a free slot and writes its row and column). An inactive unit at
  // distance d = -u below zero rises by at most g(t) = dt max(0, sum V -
  // inh_pool) per step (T <= 1), and the leak shrinks d by at most the
  // factor a per step, so it cannot cross zero before its pool's summed g
  // reaches a^K d: it is evaluated (the closed form over the active units
  // linked to it, found by AND-ing bit columns) only then, from a min-heap
  // per pool on that key. Units no active unit ever reached had no input:
  // they are not watched, and their u is a^t (u(0) - dt Bh).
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
  // The active set by slot: a unit joins a free slot and leaves it free
  // (u = 0 there, so it adds nothing to the step; the closed form only sums
  // over active units); TSS is T between the slots' units.
  std::vector<int> unit_of, free_slots;
  Eigen::VectorXf uS, sheetS, liveS, cS; // Ah of an active unit: in Ah
  Eigen::MatrixXf TSS;
  long slots = 0, active = 0;
  std::vector<uint64_t> active_bits(words_, 0);
  auto is_active = [&](int i) {
    return (active_bits[static_cast<std::size_t>(i >> 6)] >> (i & 63)) & 1u;
  };
  // A tighter growth bound for the context pool: an inactive context unit
  // gets at most sum V_sheet + m V_ctx,max from the active units, m the
  // number of active context units linked to it. links[c] = m of context
  // unit c, count[m] = how many inactive context units have m, top = the
  // largest m with count[m] > 0.
  const int H = N - neurons;
  std::vector<int> links(static_cast<std::size_t>(H), 0);
  std::vector<int> count(static_cast<std::size_t>(H) + 1, 0);
  count[0] = H;
  int top = 0;
  auto relink = [&](int i, int by) { // context unit i, inactive or not
    auto& m = links[static_cast<std::size_t>(i - neurons)];
    if (!is_active(i)) {
      --count[static_cast<std::size_t>(m)];
      ++count[static_cast<std::size_t>(m + by)];
      top = std::max(top, m + by);
    }
    m += by;
  };
  auto settle_top = [&] {
    while (top > 0 && count[static_cast<std::size_t>(top)] == 0)
      --top;
  };
  auto column = [&](int j) {
    return bits_.data() + static_cast<std::size_t>(j) * words_;
  };
  auto bit = [](const uint64_t* col, int i) {
    return static_cast<float>((col[i >> 6] >> (i & 63)) & 1u);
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
    // The active units linked to i: column i's bits AND the active set's.
    for (std::size_t w = 0; w < words_; ++w)
      for (uint64_t b = col[w] & active_bits[w]; b != 0; b &= b - 1)
        c +=
          Ah[static_cast<long>(w * 64) + static_cast<long>(__builtin_ctzll(b))];
    return pow_a * (u0[i] + dt * (c - pool_of(i).Bh));
  };
  auto watch = [&](int i, float ui) {
    pool& q = pool_of(i);
    q.heap.emplace_back(
      std::max(q.G + shrink * -ui, std::nextafter(q.G, 1e30f)), i);
    std::push_heap(q.heap.begin(), q.heap.end(), later);
  };
  auto reserve = [&](long want) {
    if (want <= uS.size())
      return;
    const long cap = std::max<long>(64, 2 * want);
    for (Eigen::VectorXf* v : {&uS, &sheetS, &liveS})
      v->conservativeResize(cap);
    TSS.conservativeResize(cap, cap);
  };
  // Few live slots among many: pack them (TSS rebuilt once).
  auto compact = [&] {
    long to = 0;
    for (long c = 0; c < slots; ++c)
      if (liveS[c] > 0) {
        unit_of[static_cast<std::size_t>(to)] =
          unit_of[static_cast<std::size_t>(c)];
        uS[to] = uS[c];
        sheetS[to] = sheetS[c];
        liveS[to] = 1;
        ++to;
      }
    slots = to;
    unit_of.resize(static_cast<std::size_t>(slots));
    free_slots.clear();
    for (long c = 0; c < slots; ++c) {
      const uint64_t* col = column(unit_of[static_cast<std::size_t>(c)]);
      for (long r = 0; r < slots; ++r)
        TSS(r, c) = bit(col, unit_of[static_cast<std::size_t>(r)]);
    }
  };
  auto join = [&](int j, float uj) {
    long c;
    if (!free_slots.empty()) {
      c = free_slots.back();
      free_slots.pop_back();
    } else {
      reserve(slots + 1);
      c = slots++;
      unit_of.push_back(j);
    }
    const auto s = static_cast<std::size_t>(c);
    unit_of[s] = j;
    const uint64_t* col = column(j);
    for (long r = 0; r < slots; ++r) {
      const float t = bit(col, unit_of[static_cast<std::size_t>(r)]);
      TSS(r, c) = t;
      TSS(c, r) = t;
    }
    const bool was = is_ever[static_cast<std::size_t>(j)];
    is_ever[static_cast<std::size_t>(j)] = 1;
    const float Aj = Ah[j];
    const bool ctx_j = j >= neurons;
    if (ctx_j) // j is no longer an inactive context unit
      --count[static_cast<std::size_t>(
        links[static_cast<std::size_t>(j - neurons)])];
    for_each_linked(j, [&](int i) {
      if (was)
        frozen[i] -= Aj;
      if (ctx_j && i >= neurons)
        relink(i, 1);
      if (!watched[static_cast<std::size_t>(i)]) {
        watched[static_cast<std::size_t>(i)] = 1;
        // Never reached before: no input so far.
        watch(i, pow_a * (u0[i] - dt * pool_of(i).Bh));
      }
    });
    uS[c] = uj;
    active_bits[static_cast<std::size_t>(j >> 6)] |= uint64_t{1} << (j & 63);
    sheetS[c] = j < neurons ? 1.0f : 0.0f;
    liveS[c] = 1;
    ++active;
    settle_top();
  };
  auto leave = [&](long c) {
    const int k = unit_of[static_cast<std::size_t>(c)];
    const float Ak = Ah[k];
    const bool ctx_k = k >= neurons;
    for_each_linked(k, [&](int i) {
      frozen[i] += Ak;
      if (ctx_k && i >= neurons)
        relink(i, -1);
    });
    watch(k, uS[c]);
    uS[c] = sheetS[c] = liveS[c] = 0;
    active_bits[static_cast<std::size_t>(k >> 6)] &= ~(uint64_t{1} << (k & 63));
    if (ctx_k) { // an inactive context unit again
      const int m = links[static_cast<std::size_t>(k - neurons)];
      ++count[static_cast<std::size_t>(m)];
      top = std::max(top, m);
    }
    settle_top();
    free_slots.push_back(static_cast<int>(c));
    --active;
  };
  for (int i = 0; i < neurons; ++i) // the cue: none of it is watched
    watched[static_cast<std::size_t>(i)] = u0[i] > 0;
  for (int i = 0; i < neurons; ++i)
    if (u0[i] > 0)
      join(i, u0[i]);
  std::vector<std::pair<int, float>> joined;
  for (int k = 0; k < p.steps && active > 0; ++k) {
    const auto u = uS.head(slots);
    const float sum_sheet = sheetS.head(slots).dot(u);
    const float sum = u.sum();
    const float sum_context = sum - sum_sheet;
    const float inh_sheet = std::max(
      0.0f,
      static_cast<float>(-p.alpha + p.beta * static_cast<double>(sum_sheet)));
    const float inh_context = std::max(
      0.0f,
      static_cast<float>(-p.context_alpha
                         + p.context_beta * static_cast<double>(sum_context)));
    cS.noalias() = TSS.topLeftCorner(slots, slots) * u;
    for (long c = 0; c < slots; ++c)
      if (liveS[c] > 0)
        Ah[unit_of[static_cast<std::size_t>(c)]] += inv_next * uS[c];
    sheet.Bh += inv_next * inh_sheet;
    context.Bh += inv_next * inh_context;
    pow_a *= a;
    inv_next /= a;
    sheet.G += dt * std::max(0.0f, sum - inh_sheet);
    float ctx_max = 0;
    for (long c = 0; c < slots; ++c)
      if (sheetS[c] == 0)
        ctx_max = std::max(ctx_max, uS[c]); // 0 for free slots
    context.G +=
      dt
      * std::max(0.0f,
                 std::min(sum, sum_sheet + static_cast<float>(top) * ctx_max)
                   - inh_context);
    // inh per slot: the context's, plus the difference on sheet slots.
    uS.head(slots) = liveS.head(slots).cwiseProduct(
      a * u
      + dt
          * (cS - Eigen::VectorXf::Constant(slots, inh_context)
             - (inh_sheet - inh_context) * sheetS.head(slots)));
    res.steps = k + 1;
    joined.clear();
    for (pool* q : {&sheet, &context}) {
      auto& heap = q->heap;
      while (!heap.empty() && heap.front().first <= q->G) {
        std::pop_heap(heap.begin(), heap.end(), later);
        const int i = heap.back().second;
        heap.pop_back();
        const float ui = closed_form(i);
        if (ui > 0)
          joined.emplace_back(i, ui);
        else
          watch(i, ui); // later than now, also for a unit sitting at zero
      }
    }
    bool changed = !joined.empty();
    for (long c = 0; c < slots; ++c)
      if (liveS[c] > 0 && uS[c] <= 0) {
        leave(c);
        changed = true;
      }
    for (auto [i, ui] : joined)
      watched[static_cast<std::size_t>(i)] = 1;
    for (auto [i, ui] : joined)
      join(i, ui);
    if (changed) {
      ++res.rebuilds;
      res.most_active = std::max(res.most_active, static_cast<int>(active));
      if (slots > 32 && 2 * active < slots)
        compact();
    }
  }
  // Read out the sheet units that are active AND held by the network: a
  // cue unit that no stored episode connects to keeps its start value (the
  // leak is slow and inhibition only engages above alpha / beta active
  // units), but it is not a memory.
  if (slots > 0) {
    cS.noalias() = TSS.topLeftCorner(slots, slots) * uS.head(slots);
    for (long c = 0; c < slots; ++c) {
      const int i = unit_of[static_cast<std::size_t>(c)];
      if (liveS[c] > 0 && i < neurons && uS[c] > 0 && cS[c] > 0)
        res.active.push_back(i);
    }
    std::sort(res.active.begin(), res.active.end());
  }
  return res;
}

} // namespace darwin::neural::memory
