// The event-driven recall of episodic_memory (docs/memory_and_hubs.md,
// Memory): its phases as the member functions of one recall_run, its inner
// loops in kernels/, its queue in due_queue.hpp, what it keeps between
// recalls in a recall_workspace.
//
// Exact up to rounding. Every unit obeys the same linear update whether it
// is active or not (T_ii = 0: its own V never feeds it), only V = max(u, 0)
// is not linear, so after t steps
//   u_i(t) = a^t (u_i(0) + dt (sum_k T_ik Ah_k(t) - Bh_pool(t))),
//   a = 1 - dt lambda,  Ah_k(t) = sum_{s<t} a^-(s+1) V_k(s),
//   Bh_pool(t) = sum_{s<t} a^-(s+1) inh_pool(s)
// (pool = the sheet or the context units, each with its own inhibition),
// where only units that were ever active have Ah_k != 0, and the part of
// the sum over units that were active and are not now no longer changes
// ("frozen", updated as units leave and rejoin). The active set S is
// stepped (|S|^2 per step, T between S's units kept by slot: a unit joins
// a free slot and writes its row and column; the live slots are packed
// once a quarter of them is free). An inactive unit at distance d = -u
// below zero rises by at most g(t) = dt max(0, sum V - inh_pool) per step
// (T <= 1), and the leak shrinks d by at most the factor a per step, so it
// cannot cross zero before its pool's summed g reaches a^K d: it is
// evaluated (the closed form over the active units linked to it: a masked
// sum over the slots, see reach) only then, from a bucketed queue on that
// key. Units no active unit ever reached had no input: they are not
// watched, and their u is a^t (u(0) - dt Bh).
//   The bound is kept per lane: a pool's units by how many cue units they
// are linked to, w. A unit's input from the active cue units is at most
// min(w Vc, sum_cue) (Vc the largest V among them, sum_cue their sum), from
// the others at most their sum, so lane w's g is dt max(0, sum V - sum_cue
// + min(w Vc, sum_cue) - inh_pool); the context pool's lanes bound the
// context part further (see links). The cue units hold most of V for many
// steps, so a unit linked to few of them waits longer (2-row cues at 235
// episodes: 7100 -> 1100 evaluations per recall).

#include <algorithm>
#include <cmath>
#include <new>

#include "neural/memory/due_queue.hpp"
#include "neural/memory/episodic_memory.hpp"
#include "neural/memory/kernels/kernel_set.hpp"

namespace darwin::neural::memory {

namespace {

// Allocations on whole cache lines (64 bytes), so an AVX-512 load of 16
// floats never spans two: Eigen aligns to 32 bytes in an AVX2 build, and
// the wide kernels on such arrays were 5 % slower than the AVX2 ones
// instead of 8 % faster.
template <class T>
struct line_allocator {
  using value_type = T;
  static constexpr std::align_val_t line{64};
  line_allocator() = default;
  template <class U>
  line_allocator(const line_allocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), line));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, line); }
  friend bool operator==(const line_allocator&, const line_allocator&) {
    return true;
  }
  friend bool operator!=(const line_allocator&, const line_allocator&) {
    return false;
  }
};
template <class T>
using lines = std::vector<T, line_allocator<T>>;

// Lanes of due queues per pool in a recall, by the number of cue units a
// unit is linked to (0 .. 14, then 15 or more).
constexpr int max_cue_classes = 16;

} // namespace

// What a recall keeps by slot from one recall to the next: T between the
// slots grows to a few MB in the 1-row cues' burst (500 slots), and
// allocating, copying and first touching it anew in every recall cost
// about 5 % of the recall. Between recalls the reach bytes are all zero
// (cleared as a recall ends, wholly if one ended by an exception) and the
// per-slot vectors are zeroed as one starts; T between the slots needs no
// clearing (no entry is read before it was written in the recall).
struct recall_workspace::buffers {
  // The slots' u, sheet and cue flags, live flags, input and Ah (their
  // units'); capacity = size.
  lines<float> uS, sheetS, cueS, liveS, cS, AhS;
  lines<float> TSS; // T between the slots: column-major, ld rows by uS.size()
  long ld = 0;
  // For every 8 slots a row of one byte per unit: bit c % 8 of byte (c / 8,
  // i) set when slot c's unit is linked to unit i (see recall_run::mark).
  lines<unsigned char> reach;
  bool reach_clean = true;
};

recall_workspace::recall_workspace()
  : b_(std::make_unique<buffers>()) {}
recall_workspace::~recall_workspace() = default;
recall_workspace::recall_workspace(recall_workspace&&) noexcept = default;
recall_workspace&
recall_workspace::operator=(recall_workspace&&) noexcept = default;

std::size_t recall_workspace::bytes() const noexcept {
  if (!b_)
    return 0;
  std::size_t n = 0;
  for (const lines<float>* v : {&b_->uS, &b_->sheetS, &b_->cueS, &b_->liveS,
                                &b_->cS, &b_->AhS, &b_->TSS})
    n += v->capacity() * sizeof(float);
  return n + b_->reach.capacity();
}

namespace {

using kernels::kernel_set;
namespace narrow = kernels::narrow;

// One recall, phase by phase: start (the cue joins), then per step advance
// the active slots, raise the lanes' bounds, evaluate the units due, let the
// fallen leave and the risen join; then read out and clear the marks.
class recall_run {
public:
  recall_run(const episodic_memory& mem, const std::vector<int>& cue,
             const recall_params& p, recall_workspace::buffers& ws);
  recall_run(const recall_run&) = delete;
  recall_run& operator=(const recall_run&) = delete;

  recall_result run();

private:
  struct pool {
    float Bh = 0; // scaled summed inhibition
  };
  struct lane {
    due_queue due;
    float G = 0; // summed growth bound
  };

  // Set-up.
  void assign_lanes(const std::vector<int>& cue);
  void prepare_slots();
  // Phases.
  void start();
  void step(int k);
  void raise_bounds(const kernels::step_sums& sums, float inh_sheet,
                    float inh_context);
  void evaluate_due();
  void apply_changes(bool any_leaves, long groups);
  void read_out();
  void finish();
  // Units and slots.
  float closed_form(int i);
  void watch_in(lane& q, int i, float ui);
  void watch(int i, float ui) { watch_in(lane_of(i), i, ui); }
  lane& lane_of(int i) {
    return lanes_[static_cast<std::size_t>(
      lane_of_unit_[static_cast<std::size_t>(i)])];
  }
  pool& pool_of(int i) { return i < neurons ? sheet_ : context_; }
  const uint64_t* column(int j) const { return mem_.column_bits(j); }
  unsigned char* reach_of(long c) { return reach_.data() + (c >> 3) * stride_; }
  void join(int j, float uj);
  void leave(long c);
  void relink(int j, int32_t by);
  void mark(long c, int j);
  void reserve(long want);
  void slot_column(long c, long from = 0);
  void update_TSS(long before);
  void compact();

  const episodic_memory& mem_;
  const recall_params& p_;
  recall_workspace::buffers& ws_;
  const int N_;
  const std::size_t words_;
  const long stride_; // N, padded to whole words
  const kernel_set kern_;
  const float dt_, a_, shrink_;
  recall_result res_;

  Eigen::VectorXf u0_;
  std::vector<char> is_cue_;
  int cue_units_ = 0, classes_ = 0;
  // Lanes: w = 0 .. classes - 1 cue units linked, the last lane for w >=
  // classes - 1 bounded with w = the cue's size; the sheet's, then the
  // context's.
  std::vector<int> lane_of_unit_;
  due_links links_of_due_;
  std::vector<lane> lanes_;
  pool sheet_, context_;
  float pow_a_ = 1;    // a^t
  float inv_next_ = 1; // a^-(t+1)
  Eigen::VectorXf Ah_;
  // sum_k T_ik Ah_k over the units k that were active and are not now:
  // their Ah no longer changes, so this input is kept up to date as they
  // leave and rejoin, and the closed form costs |S| terms.
  lines<float> frozen_;
  std::vector<char> is_ever_;
  std::vector<uint64_t> watched_; // bits: reached, or the cue

  // The active set by slot: a unit joins a free slot and leaves it free (u
  // = 0 there, so it adds nothing to the step; the closed form only sums
  // over active units).
  std::vector<int> unit_of_, free_slots_;
  lines<float>&uS_, &sheetS_, &cueS_, &liveS_, &cS_, &AhS_, &TSS_;
  long& ld_;
  // reach (the workspace's): a join marks its slot's bit in the bytes of
  // its column of T, 64 units at a time; an evaluation sums AhS under unit
  // i's bytes, 8 slots at a time. For a free slot the bits are its last
  // unit's: see marked_of_.
  lines<unsigned char>& reach_;
  long slots_ = 0, active_ = 0;

  // A tighter growth bound for the context pool: an inactive context unit
  // gets at most sum V_sheet + m V_ctx,max from the active units, m the
  // number of active context units linked to it. links[c] = m of context
  // unit c, less `busy` while c is active itself (and for the padding), so
  // top = the largest m of an inactive context unit = max(0, max links),
  // taken again after a context unit joined or left.
  static constexpr int32_t busy = 1 << 24;
  std::size_t ctx_groups_ = 0;
  lines<int32_t> links_;
  int top_ = 0;
  bool top_stale_ = false;

  // The unit whose column slot c's bits in reach are (-1: none). A unit
  // leaving keeps them there (its AhS is set to 0, so they add nothing to
  // an evaluation, and the product skips the slot): they are replaced by
  // the next unit's in one pass, or stay past the slots in use after a
  // compaction; the rows of every slot once used are cleared as the recall
  // ends.
  std::vector<int> marked_of_;

  // Scratch of the steps.
  std::vector<std::pair<long, long>> moves_; // compact: (from, to)
  std::vector<char> moved_;
  std::vector<long> fresh_slots_; // slots joined since update_TSS
  std::vector<std::pair<int, float>> joined_;
  std::vector<int> due_;
  std::vector<unsigned char> fell_; // per 8 slots: which left at this step
};

recall_run::recall_run(const episodic_memory& mem, const std::vector<int>& cue,
                       const recall_params& p, recall_workspace::buffers& ws)
  : mem_(mem)
  , p_(p)
  , ws_(ws)
  , N_(mem.units())
  , words_(mem.words_per_column())
  , stride_(static_cast<long>(words_) * 64)
  , kern_{recall_kernels_in_use() == recall_kernels::avx512}
  , dt_(static_cast<float>(p.dt))
  , a_(1.0f - dt_ * static_cast<float>(p.lambda))
  , shrink_(std::pow(a_, static_cast<float>(std::max(1, p.steps))) * 0.999f)
  , u0_(Eigen::VectorXf::Zero(N_))
  , is_cue_(static_cast<std::size_t>(N_), 0)
  , lane_of_unit_(static_cast<std::size_t>(N_), 0)
  , links_of_due_(N_)
  , Ah_(Eigen::VectorXf::Zero(N_))
  , frozen_(static_cast<std::size_t>(stride_), 0.0f)
  , is_ever_(static_cast<std::size_t>(N_), 0)
  , watched_(words_, 0)
  , uS_(ws.uS)
  , sheetS_(ws.sheetS)
  , cueS_(ws.cueS)
  , liveS_(ws.liveS)
  , cS_(ws.cS)
  , AhS_(ws.AhS)
  , TSS_(ws.TSS)
  , ld_(ws.ld)
  , reach_(ws.reach) {
  u0_.tail(N_ - neurons).setConstant(static_cast<float>(p.context_rest));
  for (int n : cue) {
    if (n < 0 || n >= neurons)
      throw sheet_error("cue neuron " + std::to_string(n)
                        + " is not on the sheet");
    u0_[n] = 1.0f;
  }
  inv_next_ = 1 / a_;
  assign_lanes(cue);
  prepare_slots();
}

// The lanes: each unit's by the number of cue units linked to it.
void recall_run::assign_lanes(const std::vector<int>& cue) {
  for (int n : cue)
    if (!is_cue_[static_cast<std::size_t>(n)]) {
      is_cue_[static_cast<std::size_t>(n)] = 1;
      ++cue_units_;
    }
  classes_ = std::min(cue_units_, max_cue_classes - 1) + 1;
  for (int n = 0; n < neurons; ++n) { // first: w, the cue units linked
    if (!is_cue_[static_cast<std::size_t>(n)])
      continue;
    const uint64_t* col = column(n);
    for (std::size_t w = 0; w < words_; ++w)
      for (uint64_t b = col[w]; b != 0; b &= b - 1)
        ++lane_of_unit_[64 * w + static_cast<std::size_t>(__builtin_ctzll(b))];
  }
  for (int i = 0; i < N_; ++i) {
    int& l = lane_of_unit_[static_cast<std::size_t>(i)];
    l = std::min(l, classes_ - 1) + (i < neurons ? 0 : classes_);
  }
  lanes_.reserve(static_cast<std::size_t>(2 * classes_));
  for (int l = 0; l < 2 * classes_; ++l)
    lanes_.push_back(lane{due_queue(links_of_due_, 256, 1024)});
}

// The workspace's slots zeroed, its reach rows sized for this memory, the
// context links counted from zero.
void recall_run::prepare_slots() {
  for (lines<float>* v : {&uS_, &sheetS_, &cueS_, &liveS_, &AhS_, &cS_})
    std::fill(v->begin(), v->end(), 0.0f);
  if (!ws_.reach_clean)
    std::fill(reach_.begin(), reach_.end(), 0);
  ws_.reach_clean = false;
  // This memory's rows (another memory's units may number otherwise).
  reach_.resize(uS_.size() / 8 * static_cast<std::size_t>(stride_), 0);
  static_assert(neurons % 8 == 0, "context units start at a byte");
  const int H = N_ - neurons;
  ctx_groups_ = static_cast<std::size_t>((H + 7) / 8);
  links_.assign(8 * ctx_groups_, -busy);
  std::fill_n(links_.begin(), H, 0);
}

recall_result recall_run::run() {
  start();
  for (int k = 0; k < p_.steps && active_ > 0; ++k)
    step(k);
  read_out();
  finish();
  return std::move(res_);
}

// The cue joins; none of it is watched.
void recall_run::start() {
  for (int i = 0; i < neurons; ++i)
    if (u0_[i] > 0)
      watched_[static_cast<std::size_t>(i >> 6)] |= uint64_t{1} << (i & 63);
  for (int i = 0; i < neurons; ++i)
    if (u0_[i] > 0)
      join(i, u0_[i]);
  update_TSS(0);
}

// Step k of the active slots, then the bounds, the units due and the
// changes of the active set.
void recall_run::step(int k) {
  const kernels::step_sums sums = narrow::sum_slots(
    uS_.data(), sheetS_.data(), cueS_.data(), (slots_ + 7) / 8);
  const float sum_sheet = sums.sheet;
  const float sum_context = sums.all - sum_sheet;
  const float inh_sheet = std::max(
    0.0f,
    static_cast<float>(-p_.alpha + p_.beta * static_cast<double>(sum_sheet)));
  const float inh_context =
    std::max(0.0f, static_cast<float>(-p_.context_alpha
                                      + p_.context_beta
                                          * static_cast<double>(sum_context)));
  kern_.slot_product(TSS_.data(), ld_, uS_.data(), slots_, cS_.data());
  // inh per slot: the context's, plus the difference on sheet slots; AhS
  // of free slots gains nothing (u = 0 there).
  const long groups = (slots_ + 7) / 8;
  fell_.resize(static_cast<std::size_t>(groups));
  const bool any_leaves =
    kern_.step_slots(uS_.data(), AhS_.data(), cS_.data(), sheetS_.data(),
                     liveS_.data(), fell_.data(), groups, a_, dt_, inv_next_,
                     inh_context, inh_sheet - inh_context);
  sheet_.Bh += inv_next_ * inh_sheet;
  context_.Bh += inv_next_ * inh_context;
  pow_a_ *= a_;
  inv_next_ /= a_;
  raise_bounds(sums, inh_sheet, inh_context);
  res_.steps = k + 1;
  evaluate_due();
  apply_changes(any_leaves, groups);
}

// Every lane's G by its bound on this step's growth, each raised by a 1e-5
// of sum V against the rounding of the subtraction.
void recall_run::raise_bounds(const kernels::step_sums& sums, float inh_sheet,
                              float inh_context) {
  const float sum = sums.all, sum_sheet = sums.sheet;
  const float sum_context = sum - sum_sheet;
  if (top_stale_) {
    int32_t m = 0;
    for (const int32_t l : links_) // vectorised
      m = std::max(m, l);
    top_ = m;
    top_stale_ = false;
  }
  const float slack = 1e-5f * sum;
  const float ctx_part =
    std::min(sum_context, static_cast<float>(top_) * sums.context_max);
  for (int w = 0; w < classes_; ++w) {
    const float linked_cue = std::min(
      static_cast<float>(w < classes_ - 1 ? w : cue_units_) * sums.cue_max,
      sums.cue);
    lanes_[static_cast<std::size_t>(w)].G +=
      dt_
      * std::max(0.0f, std::min(sum, sum - sums.cue + linked_cue + slack)
                         - inh_sheet);
    lanes_[static_cast<std::size_t>(classes_ + w)].G +=
      dt_
      * std::max(0.0f, std::min(sum, sum_sheet - sums.cue + linked_cue
                                       + ctx_part + slack)
                         - inh_context);
  }
}

// The units whose key their lane's G reached: evaluated, and joined_ if
// they rose above zero, else watched again.
void recall_run::evaluate_due() {
  joined_.clear();
  for (lane& q : lanes_) {
    if (!q.due.may_be_due(q.G))
      continue;
    due_.clear();
    q.due.drain(q.G, due_);
    for (int i : due_) {
      const float ui = closed_form(i);
      if (ui > 0)
        joined_.emplace_back(i, ui);
      else
        watch_in(q, i, ui); // later than now, also for a unit at zero
    }
  }
}

// The slots that fell leave, the units that rose join, T between the slots
// follows, and the slots are packed when a quarter of them is free.
void recall_run::apply_changes(bool any_leaves, long groups) {
  bool changed = !joined_.empty();
  if (any_leaves) {
    changed = true;
    for (long g = 0; g < groups; ++g)
      for (unsigned f = fell_[static_cast<std::size_t>(g)]; f != 0; f &= f - 1)
        leave(8 * g + __builtin_ctz(f));
  }
  const long before = slots_;
  for (auto [i, ui] : joined_)
    join(i, ui);
  update_TSS(before);
  res_.activity += active_;
  if (changed) {
    ++res_.rebuilds;
    res_.most_active = std::max(res_.most_active, static_cast<int>(active_));
    if (slots_ > 32 && 4 * (slots_ - active_) > slots_)
      compact();
  }
}

// Read out the sheet units that are active AND held by the network: a cue
// unit that no stored episode connects to keeps its start value (the leak
// is slow and inhibition only engages above alpha / beta active units), but
// it is not a memory.
void recall_run::read_out() {
  if (slots_ == 0)
    return;
  Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>> T(
    TSS_.data(), slots_, slots_, Eigen::OuterStride<>(ld_));
  Eigen::Map<Eigen::VectorXf>(cS_.data(), slots_).noalias() =
    T * Eigen::Map<const Eigen::VectorXf>(uS_.data(), slots_);
  for (long c = 0; c < slots_; ++c) {
    const int i = unit_of_[static_cast<std::size_t>(c)];
    if (liveS_[c] > 0 && i < neurons && uS_[c] > 0 && cS_[c] > 0)
      res_.active.push_back(i);
  }
  std::sort(res_.active.begin(), res_.active.end());
}

// The rows of every slot once used hold marks; past them all are clear.
void recall_run::finish() {
  std::fill_n(reach_.begin(),
              (static_cast<long>(marked_of_.size()) + 7) / 8 * stride_, 0);
  ws_.reach_clean = true;
}

// u_i now, from the active units linked to i: its reach bits over the
// slots, in eight lanes, then the lanes in order.
float recall_run::closed_form(int i) {
  ++res_.evaluations;
  float part[8];
  kern_.reach_sum(reach_.data() + i, stride_, AhS_.data(), (slots_ + 7) / 8,
                  part);
  float c = frozen_[i];
  for (float l : part)
    c += l;
  return pow_a_ * (u0_[i] + dt_ * (c - pool_of(i).Bh));
}

void recall_run::watch_in(lane& q, int i, float ui) {
  q.due.push(i, std::max(q.G + shrink_ * -ui, kernels::next_up(q.G)));
}

void recall_run::relink(int j, int32_t by) { // context unit j joins or leaves
  links_[static_cast<std::size_t>(j - neurons)] -= by * busy;
  kern_.add_where(links_.data(),
                  reinterpret_cast<const unsigned char*>(column(j))
                    + neurons / 8,
                  ctx_groups_, by);
  top_stale_ = true;
}

// Slot c's bits in reach become unit j's (replacing the unit's it last had).
void recall_run::mark(long c, int j) {
  if (static_cast<long>(marked_of_.size()) <= c)
    marked_of_.resize(static_cast<std::size_t>(c + 1), -1);
  int& was = marked_of_[static_cast<std::size_t>(c)];
  kern_.replace_marks(reach_of(c), static_cast<unsigned char>(1u << (c & 7)),
                      was >= 0 ? column(was) : nullptr, column(j), words_);
  was = j;
}

void recall_run::reserve(long want) {
  if (want <= static_cast<long>(uS_.size()))
    return;
  // A quarter more than asked for: the capacity stays for the workspace's
  // later recalls, and a tighter T between the slots spans fewer pages.
  const long words = std::max<long>(2, (5 * want / 4 + 63) / 64);
  const long cap = 64 * words;
  const long had = static_cast<long>(uS_.size());
  for (lines<float>* v : {&uS_, &sheetS_, &cueS_, &liveS_, &AhS_, &cS_})
    v->resize(static_cast<std::size_t>(cap), 0.0f);
  // Rows padded by a cache line: a power-of-two column stride would put a
  // row of TSS in one cache set. New entries zero: the product reads whole
  // groups of 8 rows (past the last slot into unset memory, whose bits
  // might be slow denormals).
  const long new_ld = cap + 16;
  lines<float> grown(static_cast<std::size_t>(new_ld * cap), 0.0f);
  for (long c = 0; c < had; ++c)
    std::copy_n(TSS_.data() + c * ld_, had, grown.data() + c * new_ld);
  TSS_.swap(grown);
  ld_ = new_ld;
  reach_.resize(static_cast<std::size_t>(cap / 8 * stride_), 0);
}

// Column c of TSS (rows 8 from .. slots-1) from the reach bytes of its
// unit: the live slots linked to it.
void recall_run::slot_column(long c, long from) {
  kern_.lanes_of_bytes(TSS_.data() + c * ld_,
                       reach_.data() + unit_of_[static_cast<std::size_t>(c)],
                       stride_, from, (slots_ + 7) / 8);
}

// T between the slots after a step's joins (`before`: the slots there were
// before them): the new slots' columns from reach, and their rows copied
// from them (T is symmetric) - or, when many joined, every column from
// reach (cheaper than rows scattered over the columns); when all new slots
// were added past the old ones (the 1-row cues' burst: 155 joins to 331
// slots), the old columns' rows from there on only.
void recall_run::update_TSS(long before) {
  const bool past_old = std::all_of(fresh_slots_.begin(), fresh_slots_.end(),
                                    [&](long c) { return c >= before; });
  if (8 * static_cast<long>(fresh_slots_.size()) > slots_) {
    // Free slots too: the product reads them (times u = 0), never unset.
    for (long c = 0; c < slots_; ++c)
      slot_column(c, past_old && c < before ? before / 8 : 0);
  } else {
    for (long c : fresh_slots_)
      slot_column(c); // its own slot is not among them: T_jj = 0
    for (long c : fresh_slots_)
      for (long r = 0; r < slots_; ++r)
        TSS_[static_cast<std::size_t>(r * ld_ + c)] =
          TSS_[static_cast<std::size_t>(c * ld_ + r)];
  }
  fresh_slots_.clear();
}

// Few live slots among many: the live slots past the first `active` move
// into the free ones before them, with their reach bits, their row and
// column of TSS and their values, and the rest is cut off. Moving only
// those costs a fraction of re-marking and rebuilding every slot.
void recall_run::compact() {
  const long n = slots_;
  moves_.clear();
  long hole = 0; // as many free slots below `active` as live ones above
  for (long c = active_; c < n; ++c)
    if (liveS_[c] > 0) {
      while (liveS_[hole] > 0)
        ++hole;
      moves_.emplace_back(c, hole++);
    }
  float* T = TSS_.data();
  const long ld = ld_;
  moved_.assign(static_cast<std::size_t>(active_), 0);
  for (auto [from, to] : moves_) {
    const int j = unit_of_[static_cast<std::size_t>(from)];
    unit_of_[static_cast<std::size_t>(to)] = j;
    mark(to, j); // `from` keeps its marks: past the slots in use
    uS_[to] = uS_[from];
    sheetS_[to] = sheetS_[from];
    cueS_[to] = cueS_[from];
    AhS_[to] = AhS_[from];
    liveS_[to] = 1;
    std::copy_n(T + from * ld, active_, T + to * ld); // its column
    moved_[static_cast<std::size_t>(to)] = 1;
  }
  // Rows: T is symmetric, so row `to` of a slot's column is the slot's row
  // of column `to` (slot by slot, so each column is written in one place),
  // and between two moved slots it is the old entry.
  for (long x = 0; x < active_; ++x)
    if (!moved_[static_cast<std::size_t>(x)])
      for (auto [from, to] : moves_)
        T[x * ld + to] = T[to * ld + x];
  for (auto [from, to] : moves_)
    for (auto [from2, to2] : moves_)
      T[to * ld + to2] = T[from * ld + from2]; // 0 for the slot itself
  for (lines<float>* v : {&uS_, &sheetS_, &cueS_, &AhS_, &liveS_})
    std::fill_n(v->begin() + active_, n - active_, 0.0f); // read 8 at a time
  slots_ = active_;
  unit_of_.resize(static_cast<std::size_t>(slots_));
  free_slots_.clear();
}

// Unit j, now at uj > 0, takes a free slot (or a new one): its marks, its
// frozen input withdrawn, the units it reaches for the first time watched.
void recall_run::join(int j, float uj) {
  long c;
  if (!free_slots_.empty()) {
    c = free_slots_.back();
    free_slots_.pop_back();
  } else {
    reserve(slots_ + 1);
    c = slots_++;
    unit_of_.push_back(j);
  }
  unit_of_[static_cast<std::size_t>(c)] = j;
  fresh_slots_.push_back(c);
  const bool was = is_ever_[static_cast<std::size_t>(j)];
  is_ever_[static_cast<std::size_t>(j)] = 1;
  const float Aj = Ah_[j];
  mark(c, j);
  const uint64_t* col = column(j);
  if (was)
    kern_.add_where(frozen_.data(), col, words_, -Aj);
  if (j >= neurons)
    relink(j, 1);
  for (std::size_t w = 0; w < words_; ++w) {      // never reached before: no
    const uint64_t fresh = col[w] & ~watched_[w]; // input so far
    watched_[w] |= fresh;
    for (uint64_t b = fresh; b != 0; b &= b - 1) {
      const int i = static_cast<int>(w * 64) + __builtin_ctzll(b);
      watch(i, pow_a_ * (u0_[i] - dt_ * pool_of(i).Bh));
    }
  }
  uS_[c] = uj;
  AhS_[c] = Aj;
  sheetS_[c] = j < neurons ? 1.0f : 0.0f;
  cueS_[c] = is_cue_[static_cast<std::size_t>(j)] ? 1.0f : 0.0f;
  liveS_[c] = 1;
  ++active_;
}

// Slot c's unit fell to zero: its Ah frozen, its slot free, itself watched.
void recall_run::leave(long c) {
  const int k = unit_of_[static_cast<std::size_t>(c)];
  const float Ak = AhS_[c];
  Ah_[k] = Ak;
  kern_.add_where(frozen_.data(), column(k), words_, Ak);
  if (k >= neurons)
    relink(k, -1);
  watch(k, uS_[c]);
  uS_[c] = sheetS_[c] = cueS_[c] = liveS_[c] = AhS_[c] = 0; // marks stay
  free_slots_.push_back(static_cast<int>(c));
  --active_;
}

} // namespace

recall_result episodic_memory::recall(const std::vector<int>& cue,
                                      recall_workspace& ws,
                                      const recall_params& p) const {
  return recall_run(*this, cue, p, ws.data()).run();
}

recall_result episodic_memory::recall(const std::vector<int>& cue,
                                      const recall_params& p) const {
  recall_workspace ws;
  return recall(cue, ws, p);
}

} // namespace darwin::neural::memory
