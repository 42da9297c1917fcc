#include "neural/memory/episodic_memory.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#ifdef __AVX2__
#include <immintrin.h>
#endif

namespace darwin::neural::memory {

namespace {

// Bit-column helpers of the recall: a column of T is n 64-bit words, bit k
// of word w = unit 64 w + k. With AVX2 they expand 8 or 32 bits at a time
// into lanes; without it they loop over the set bits. Both give the same
// results (the float sums are laid out the same way).
#ifdef __AVX2__
// Byte k of the result is 0xff when bit k of v is set.
__m256i byte_mask(uint32_t v) {
  const __m256i spread =
    _mm256_setr_epi8(0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2,
                     2, 2, 2, 2, 3, 3, 3, 3, 3, 3, 3, 3);
  const __m256i select =
    _mm256_set1_epi64x(static_cast<long long>(0x8040201008040201ull));
  const __m256i b =
    _mm256_shuffle_epi8(_mm256_set1_epi32(static_cast<int>(v)), spread);
  return _mm256_cmpeq_epi8(_mm256_and_si256(b, select), select);
}
// Float lane k of the result is all ones when bit k of v is set.
__m256 lane_mask(unsigned v) {
  const __m256i pick = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  return _mm256_castsi256_ps(_mm256_cmpeq_epi32(
    _mm256_and_si256(_mm256_set1_epi32(static_cast<int>(v)), pick), pick));
}
#endif

// dst[k] |= flag (on) or &= ~flag (off) for every set bit k of col.
void mark(unsigned char* dst, const uint64_t* col, std::size_t n,
          unsigned char flag, bool on) {
  for (std::size_t w = 0; w < n; ++w) {
    uint64_t x = col[w];
    if (x == 0)
      continue;
    unsigned char* out = dst + 64 * w;
#ifdef __AVX2__
    const __m256i f = _mm256_set1_epi8(static_cast<char>(flag));
    for (int h = 0; h < 2; ++h) {
      auto* at = reinterpret_cast<__m256i*>(out + 32 * h);
      const __m256i m =
        _mm256_and_si256(byte_mask(static_cast<uint32_t>(x >> (32 * h))), f);
      const __m256i v = _mm256_loadu_si256(at);
      _mm256_storeu_si256(at, on ? _mm256_or_si256(v, m)
                                 : _mm256_andnot_si256(m, v));
    }
#else
    for (; x != 0; x &= x - 1) {
      unsigned char& o = out[__builtin_ctzll(x)];
      o = on ? static_cast<unsigned char>(o | flag)
             : static_cast<unsigned char>(o & ~flag);
    }
#endif
  }
}

// v[k] += x for every set bit k of col (v has 64 n floats).
void add_where(float* v, const uint64_t* col, std::size_t n, float x) {
#ifdef __AVX2__
  // Every group, not only those with a set bit: adding +0 changes nothing,
  // and a branch per group would be mispredicted half of the time.
  const auto* bytes = reinterpret_cast<const unsigned char*>(col);
  const __m256 add = _mm256_set1_ps(x);
  for (std::size_t g = 0; g < 8 * n; ++g) {
    float* at = v + 8 * g;
    _mm256_storeu_ps(at,
                     _mm256_add_ps(_mm256_loadu_ps(at),
                                   _mm256_and_ps(lane_mask(bytes[g]), add)));
  }
#else
  for (std::size_t w = 0; w < n; ++w)
    for (uint64_t b = col[w]; b != 0; b &= b - 1)
      v[64 * w + static_cast<std::size_t>(__builtin_ctzll(b))] += x;
#endif
}

// v[k] += x for every set bit k of the `groups` bytes (v has 8 groups ints).
void add_where(int32_t* v, const unsigned char* bytes, std::size_t groups,
               int32_t x) {
#ifdef __AVX2__
  const __m256i add = _mm256_set1_epi32(x);
  for (std::size_t g = 0; g < groups; ++g) {
    auto* at = reinterpret_cast<__m256i*>(v + 8 * g);
    const __m256i m = _mm256_castps_si256(lane_mask(bytes[g]));
    _mm256_storeu_si256(
      at, _mm256_add_epi32(_mm256_loadu_si256(at), _mm256_and_si256(m, add)));
  }
#else
  for (std::size_t g = 0; g < groups; ++g)
    for (int l = 0; l < 8; ++l)
      if ((bytes[g] >> l) & 1u)
        v[8 * g + static_cast<std::size_t>(l)] += x;
#endif
}

// The next float above x >= 0 (std::nextafter without the library call).
float next_up(float x) {
  uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  ++b;
  std::memcpy(&x, &b, sizeof b);
  return x;
}

// The units waiting to be evaluated, by key, for one pool of the recall:
// its summed growth bound G only grows, and a unit is due once G reaches
// its key. Buckets of 1 / per_unit in a ring of `buckets` (beyond it, one
// overflow list), each a list threaded through next_, so a push is O(1)
// and a drain visits the buckets G passed. A unit is in a queue at most
// once.
class due_queue {
public:
  /// Buckets of 1 / per_unit of key; `buckets` a power of two.
  due_queue(int units, float per_unit, long buckets)
    : per_unit_(per_unit)
    , ring_(buckets)
    , key_(static_cast<std::size_t>(units))
    , next_(static_cast<std::size_t>(units))
    , head_(static_cast<std::size_t>(buckets), -1) {}

  void push(int i, float key) {
    key_[static_cast<std::size_t>(i)] = key;
    const float b = key * per_unit_; // keys are >= 0: truncation = floor
    if (b >= static_cast<float>(base_ + ring_)) {
      link(over_, i);
      over_min_ = std::min(over_min_, key);
      return;
    }
    link(head_[slot(std::max(base_, static_cast<long>(b)))], i);
  }

  /// Moves every unit whose key <= G to `out` (in a fixed order).
  void drain(float G, std::vector<int>& out) {
    const auto last = static_cast<long>(G * per_unit_);
    for (;; ++base_) {
      if (over_ >= 0
          && over_min_ * per_unit_ < static_cast<float>(base_ + ring_))
        refill();
      int& h = head_[slot(base_)];
      int keep = -1;
      for (int i = h; i >= 0;) {
        const int n = next_[static_cast<std::size_t>(i)];
        if (key_[static_cast<std::size_t>(i)] <= G)
          out.push_back(i);
        else
          link(keep, i);
        i = n;
      }
      h = -1;
      if (base_ >= last) {
        h = keep;
        return;
      }
      for (int i = keep; i >= 0;) { // not due after all: G's bucket
        const int n = next_[static_cast<std::size_t>(i)];
        link(head_[slot(last)], i);
        i = n;
      }
    }
  }

private:
  std::size_t slot(long b) const {
    return static_cast<std::size_t>(b & (ring_ - 1));
  }
  void link(int& head, int i) {
    next_[static_cast<std::size_t>(i)] = head;
    head = i;
  }
  void refill() { // the overflow entries that fit in the ring now
    int i = over_;
    over_ = -1;
    over_min_ = std::numeric_limits<float>::infinity();
    while (i >= 0) {
      const int n = next_[static_cast<std::size_t>(i)];
      push(i, key_[static_cast<std::size_t>(i)]);
      i = n;
    }
  }

  float per_unit_;
  long ring_, base_ = 0;
  std::vector<float> key_;
  std::vector<int> next_, head_;
  int over_ = -1;
  float over_min_ = std::numeric_limits<float>::infinity();
};

} // namespace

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
  // joins a free slot and writes its row and column; the live slots are
  // packed once a quarter of them is free). An inactive unit at distance d = -u
  // below zero rises by at most g(t) = dt max(0, sum V - inh_pool) per step
  // (T <= 1), and the leak shrinks d by at most the factor a per step, so
  // it cannot cross zero before its pool's summed g reaches a^K d: it is
  // evaluated (the closed form over the active units linked to it: a
  // masked sum over the slots, see reach) only then, from a bucketed queue
  // per pool on that key. Units no active unit ever reached had no input:
  // they are not watched, and their u is a^t (u(0) - dt Bh).
  const float a = 1.0f - dt * leak;
  const float shrink =
    std::pow(a, static_cast<float>(std::max(1, p.steps))) * 0.999f;
  recall_result res;
  struct pool {
    due_queue due;
    float Bh = 0, G = 0; // scaled summed inhibition, summed growth bound
  };
  pool sheet{due_queue(N, 256, 2048)}, context{due_queue(N, 256, 2048)};
  auto pool_of = [&](int i) -> pool& { return i < neurons ? sheet : context; };
  float pow_a = 1;        // a^t
  float inv_next = 1 / a; // a^-(t+1)
  Eigen::VectorXf Ah = Eigen::VectorXf::Zero(N);
  // sum_k T_ik Ah_k over the units k that were active and are not now: their
  // Ah no longer changes, so this input is kept up to date as they leave
  // and rejoin, and the closed form costs |S| terms.
  const long stride = static_cast<long>(words_) * 64; // N, padded
  Eigen::VectorXf frozen = Eigen::VectorXf::Zero(stride);
  std::vector<char> is_ever(static_cast<std::size_t>(N), 0);
  std::vector<uint64_t> watched(words_, 0); // bits: reached, or the cue
  auto set_watched = [&](int i) {
    watched[static_cast<std::size_t>(i >> 6)] |= uint64_t{1} << (i & 63);
  };
  // The active set by slot: a unit joins a free slot and leaves it free
  // (u = 0 there, so it adds nothing to the step; the closed form only sums
  // over active units); TSS is T between the slots' units.
  std::vector<int> unit_of, free_slots;
  Eigen::VectorXf uS, sheetS, liveS, cS, AhS; // AhS: Ah of the slot's unit
  Eigen::MatrixXf TSS;
  // reach: for every 8 slots a row of one byte per unit, bit c % 8 of
  // byte (c / 8, i) set when slot c is live and its unit is linked to unit
  // i. A join or leave marks its slot's bit in the bytes of its column of
  // T, 32 units at a time; an evaluation sums AhS under unit i's bytes, 8
  // slots at a time.
  std::vector<unsigned char> reach;
  auto reach_of = [&](long c) { return reach.data() + (c >> 3) * stride; };
  long slots = 0, active = 0;
  auto column = [&](int j) {
    return bits_.data() + static_cast<std::size_t>(j) * words_;
  };
  // A tighter growth bound for the context pool: an inactive context unit
  // gets at most sum V_sheet + m V_ctx,max from the active units, m the
  // number of active context units linked to it. links[c] = m of context
  // unit c, less `busy` while c is active itself (and for the padding), so
  // top = the largest m of an inactive context unit = max(0, max links),
  // taken again after a context unit joined or left.
  static_assert(neurons % 8 == 0, "context units start at a byte");
  const int H = N - neurons;
  const auto ctx_groups = static_cast<std::size_t>((H + 7) / 8);
  constexpr int32_t busy = 1 << 24;
  std::vector<int32_t> links(8 * ctx_groups, -busy);
  std::fill_n(links.begin(), H, 0);
  int top = 0;
  bool top_stale = false;
  auto relink = [&](int j, int32_t by) { // context unit j joins or leaves
    links[static_cast<std::size_t>(j - neurons)] -= by * busy;
    add_where(links.data(),
              reinterpret_cast<const unsigned char*>(column(j)) + neurons / 8,
              ctx_groups, by);
    top_stale = true;
  };
  auto mark_slot = [&](long c, bool on) {
    mark(reach_of(c), column(unit_of[static_cast<std::size_t>(c)]), words_,
         static_cast<unsigned char>(1u << (c & 7)), on);
  };

  auto closed_form = [&](int i) {
    ++res.evaluations;
    // The active units linked to i: its reach bits over the slots. Two sets
    // of eight lanes, the even and the odd groups of eight slots (two
    // chains of adds instead of one), lane l summing every eighth slot;
    // then the two sets lane by lane, then the lanes in order: the same sum
    // with or without AVX2.
    const unsigned char* bytes = reach.data() + i;
    const long groups = (slots + 7) / 8;
    float lane[8];
#ifdef __AVX2__
    // No branch: adding +0 is exact.
    auto group = [&](long g) {
      return _mm256_and_ps(lane_mask(bytes[g * stride]),
                           _mm256_loadu_ps(AhS.data() + 8 * g));
    };
    __m256 even = _mm256_setzero_ps(), odd = _mm256_setzero_ps();
    long g = 0;
    for (; g + 1 < groups; g += 2) {
      even = _mm256_add_ps(even, group(g));
      odd = _mm256_add_ps(odd, group(g + 1));
    }
    if (g < groups)
      even = _mm256_add_ps(even, group(g));
    _mm256_storeu_ps(lane, _mm256_add_ps(even, odd));
#else
    float odd[8];
    for (int l = 0; l < 8; ++l)
      lane[l] = odd[l] = 0;
    for (long g = 0; g < groups; ++g)
      for (int l = 0; l < 8; ++l)
        if ((bytes[g * stride] >> l) & 1u)
          (g % 2 ? odd : lane)[l] += AhS[8 * g + l];
    for (int l = 0; l < 8; ++l)
      lane[l] += odd[l];
#endif
    float c = frozen[i];
    for (float l : lane)
      c += l;
    return pow_a * (u0[i] + dt * (c - pool_of(i).Bh));
  };
  auto watch = [&](int i, float ui) {
    pool& q = pool_of(i);
    q.due.push(i, std::max(q.G + shrink * -ui, next_up(q.G)));
  };
  auto reserve = [&](long want) {
    if (want <= uS.size())
      return;
    const long words = std::max<long>(2, (2 * want + 63) / 64);
    const long cap = 64 * words;
    const long had = uS.size();
    for (Eigen::VectorXf* v : {&uS, &sheetS, &liveS, &AhS}) {
      v->conservativeResize(cap);
      v->tail(cap - had).setZero();
    }
    // Rows padded by a cache line: a power-of-two column stride would put
    // a row of TSS in one cache set.
    TSS.conservativeResize(cap + 16, cap);
    TSS.bottomRows(cap + 16 - had).setZero(); // every entry finite: a free
    TSS.rightCols(cap - had).setZero();       // slot's column times u = 0
    reach.resize(static_cast<std::size_t>(cap / 8 * stride), 0);
  };
  // Column c of TSS (rows 0..slots-1) from the reach bytes of its unit:
  // the live slots linked to it.
  auto slot_column = [&](long c) {
    const unsigned char* own =
      reach.data() + unit_of[static_cast<std::size_t>(c)];
    float* out = TSS.col(c).data();
    for (long g = 0; 8 * g < slots; ++g) {
      const unsigned m = own[g * stride];
#ifdef __AVX2__
      _mm256_storeu_ps(out + 8 * g,
                       _mm256_and_ps(lane_mask(m), _mm256_set1_ps(1.0f)));
#else
      for (long l = 0; l < 8; ++l)
        out[8 * g + l] = static_cast<float>((m >> l) & 1u);
#endif
    }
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
        AhS[to] = AhS[c];
        liveS[to] = 1;
        ++to;
      }
    std::fill_n(reach.begin(), (slots + 7) / 8 * stride, 0); // rows in use
    slots = to;
    unit_of.resize(static_cast<std::size_t>(slots));
    free_slots.clear();
    for (long c = 0; c < slots; ++c)
      mark_slot(c, true);
    for (long c = 0; c < slots; ++c) // T between the slots, from reach
      slot_column(c);
  };
  // T between the slots after a step's joins: the new slots' columns from
  // reach, and their rows copied from them (T is symmetric) - or, when many
  // joined, every live column from reach (cheaper than rows scattered over
  // the columns).
  std::vector<long> fresh_slots;
  auto update_TSS = [&] {
    if (8 * static_cast<long>(fresh_slots.size()) > slots) {
      for (long c = 0; c < slots; ++c)
        if (liveS[c] > 0)
          slot_column(c);
    } else {
      for (long c : fresh_slots)
        slot_column(c); // its own slot is not among them: T_jj = 0
      for (long c : fresh_slots)
        for (long r = 0; r < slots; ++r)
          TSS(c, r) = TSS(r, c);
    }
    fresh_slots.clear();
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
    unit_of[static_cast<std::size_t>(c)] = j;
    fresh_slots.push_back(c);
    const bool was = is_ever[static_cast<std::size_t>(j)];
    is_ever[static_cast<std::size_t>(j)] = 1;
    const float Aj = Ah[j];
    const bool ctx_j = j >= neurons;
    mark_slot(c, true);
    const uint64_t* col = column(j);
    if (was)
      add_where(frozen.data(), col, words_, -Aj);
    if (ctx_j)
      relink(j, 1);
    for (std::size_t w = 0; w < words_; ++w) {     // never reached before: no
      const uint64_t fresh = col[w] & ~watched[w]; // input so far
      watched[w] |= fresh;
      for (uint64_t b = fresh; b != 0; b &= b - 1) {
        const int i = static_cast<int>(w * 64) + __builtin_ctzll(b);
        watch(i, pow_a * (u0[i] - dt * pool_of(i).Bh));
      }
    }
    uS[c] = uj;
    AhS[c] = Aj;
    sheetS[c] = j < neurons ? 1.0f : 0.0f;
    liveS[c] = 1;
    ++active;
  };
  auto leave = [&](long c) {
    const int k = unit_of[static_cast<std::size_t>(c)];
    const float Ak = AhS[c];
    Ah[k] = Ak;
    const bool ctx_k = k >= neurons;
    mark_slot(c, false);
    add_where(frozen.data(), column(k), words_, Ak);
    if (ctx_k)
      relink(k, -1);
    watch(k, uS[c]);
    uS[c] = sheetS[c] = liveS[c] = 0;
    free_slots.push_back(static_cast<int>(c));
    --active;
  };
  for (int i = 0; i < neurons; ++i) // the cue: none of it is watched
    if (u0[i] > 0)
      set_watched(i);
  for (int i = 0; i < neurons; ++i)
    if (u0[i] > 0)
      join(i, u0[i]);
  update_TSS();
  std::vector<std::pair<int, float>> joined;
  std::vector<int> due;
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
    AhS.head(slots) += inv_next * uS.head(slots); // free slots: u = 0
    sheet.Bh += inv_next * inh_sheet;
    context.Bh += inv_next * inh_context;
    pow_a *= a;
    inv_next /= a;
    sheet.G += dt * std::max(0.0f, sum - inh_sheet);
    const float ctx_max = // >= 0: dead slots and sheet slots count 0
      (u.array() * (1.0f - sheetS.head(slots).array())).maxCoeff();
    if (top_stale) {
      top = std::max(0, *std::max_element(links.begin(), links.end()));
      top_stale = false;
    }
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
      due.clear();
      q->due.drain(q->G, due);
      for (int i : due) {
        const float ui = closed_form(i);
        if (ui > 0)
          joined.emplace_back(i, ui);
        else
          watch(i, ui); // later than now, also for a unit sitting at zero
      }
    }
    bool changed = !joined.empty();
    if ((liveS.head(slots).array() > 0 && uS.head(slots).array() <= 0).any())
      for (long c = 0; c < slots; ++c)
        if (liveS[c] > 0 && uS[c] <= 0) {
          leave(c);
          changed = true;
        }
    for (auto [i, ui] : joined)
      join(i, ui);
    update_TSS();
    if (changed) {
      ++res.rebuilds;
      res.most_active = std::max(res.most_active, static_cast<int>(active));
      if (slots > 32 && 4 * (slots - active) > slots)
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
