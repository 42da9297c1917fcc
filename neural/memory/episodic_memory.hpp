#pragma once
/// @file
/// The neural episodic memory (docs/memory_and_hubs.md, Memory): clipped
/// Hebbian storage of sparse 20 x 50 episodes, each with its own code of hidden
/// context units (see storage_params), into one binary connectivity T, and
/// recall from a partial cue through the relaxation dynamics
///   I_inh = max(0, -alpha + beta sum V)   (per pool: sheet, context)
///   u += dt (-lambda u + T V - I_inh),  V = max(u, 0)
/// computed event by event: only the active units are stepped.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "neural/memory/defaults.hpp"
#include "neural/memory/sheet.hpp"

namespace darwin::neural::memory {

/// How episodes are laid down. Beside the 1000 units of the sheet the
/// memory has `context_units` hidden context units; every stored episode
/// recruits its own `context_per_episode` of them (a sparse random code,
/// fixed by the episode's index: see context_code) and T joins all of them,
/// sheet and context, clipped Hebbian. Context units are never shown or
/// cued; they make every episode a clique no other unit is part of, which
/// the sheet alone cannot (at 235 episodes 9 % of them have a unit outside
/// connected to all of theirs, so no recall reading the sheet's T alone
/// could return them exactly). `context_units = 0` is the original model.
struct storage_params {
  int context_units = default_context_units;
  int context_per_episode = default_context_per_episode;
};

/// Recall dynamics; alpha, beta, dt, lambda and steps are the original C++
/// code's tested values. The context units have their own inhibitory pool,
///   I_ctx = max(0, -context_alpha + context_beta sum V_ctx),
/// as the sheet's I_inh counts only the sheet's units (so with no context
/// units the dynamics are the original's), and they rest below threshold:
/// a recall starts them at u = context_rest instead of 0, so a context unit
/// joins only once the cue and the recalled units drive it, not at the
/// first step because one cue unit touches it.
struct recall_params {
  double alpha = 30;
  double beta = 3.5;
  double dt = 0.0015;
  double lambda = 0.01;
  int steps = default_recall_steps;
  double context_alpha = 15;
  double context_beta = 3.5;
  double context_rest = -0.3;
};

/// The instruction sets of the recall's inner loops. A build with AVX2
/// (DARWIN_ARCH x86-64-v3, the default) has the AVX2 kernels and AVX-512
/// ones, used where the CPU has AVX-512 (F, BW, VL, DQ); a build without
/// -march has portable loops only. In one build the kernels give the same
/// recall to the bit (the choice is speed only). Across builds the recalled
/// units are the same (every recall of bench_memory's cues), but the portable
/// build's product (Eigen's) sums in another order, so the timing of a join
/// may differ by a step (5 of 6.9 million evaluations in 2740 recalls).
enum class recall_kernels { portable, avx2, avx512 };
/// The fastest kernels of this build on this CPU.
recall_kernels best_recall_kernels();
/// The kernels recalls use now (process-wide; best_recall_kernels() at
/// first).
recall_kernels recall_kernels_in_use();
/// Whether this build on this CPU has those kernels: the best and, where
/// the best are the AVX-512 ones, the AVX2 ones too.
bool has_recall_kernels(recall_kernels k);
/// Chooses the kernels of later recalls (tests, benchmarks). Throws
/// std::invalid_argument for kernels this build or CPU does not have.
void use_recall_kernels(recall_kernels k);
/// "portable", "avx2" or "avx512".
const char* to_string(recall_kernels k);
/// The kernels of that name (to_string's); throws std::invalid_argument
/// naming the known ones for any other.
recall_kernels recall_kernels_named(const std::string& name);

/// The context code of the episode stored `index`-th: `per_episode`
/// distinct units of 0..units-1, ascending, drawn by rejection from the raw
/// output of std::mt19937 seeded with index + 1 (so the same on every
/// platform and after every restart; a memory directory stores no codes).
/// Throws std::invalid_argument when per_episode > units.
std::vector<int> context_code(std::size_t index, int units, int per_episode);

/// Outcome of one recall.
struct recall_result {
  /// Recalled sheet neurons: V > 0 and excited by the other recalled units
  /// (T V > 0), ascending.
  std::vector<int> active;
  int steps = 0;        ///< relaxation steps run
  int rebuilds = 0;     ///< times the set of active units changed
  long evaluations = 0; ///< inactive units evaluated (closed form)
  int most_active = 0;  ///< largest number of active units at once
  /// Active units summed over the steps (after each step): the timing of
  /// every join and leave in one number, comparable with a stepped run.
  long activity = 0;
};

/// What recalls write (Pinocchio's model/data split): the memory is only
/// read by a recall, so many threads may recall from one memory at once,
/// each through its own workspace. A workspace keeps its buffers from one
/// recall to the next (T between the active units grows to a few MB in a
/// recall of a 1-row cue; allocating and first touching it anew cost about
/// 5 % of a recall), and may serve memories of any size in turn. It holds
/// nothing that changes a result: a recall through a used workspace equals
/// one through a fresh one, to the bit. Not for two recalls at once.
class recall_workspace {
public:
  recall_workspace();
  ~recall_workspace();
  recall_workspace(recall_workspace&&) noexcept;
  recall_workspace& operator=(recall_workspace&&) noexcept;

  /// Bytes its buffers hold now.
  std::size_t bytes() const noexcept;

  struct buffers; ///< defined in recall.cpp
  buffers& data() noexcept { return *b_; }

private:
  std::unique_ptr<buffers> b_;
};

class episodic_memory {
public:
  explicit episodic_memory(storage_params s = {});

  /// Stores an episode (active neurons, each < 1000) online: T_ij = 1 for
  /// every co-active pair i != j of its sheet units and its context code.
  /// Returns its index. Throws sheet_error for
  /// an empty episode or a neuron off the sheet.
  std::size_t store(std::vector<int> active);

  /// Sets T_ij = T_ji = 1 for connections that no stored episode explains
  /// (an imported connectivity). Throws sheet_error off the sheet or for
  /// i == j.
  void connect(int i, int j);

  /// Connections of T that no stored episode explains, i < j.
  std::vector<std::pair<int, int>> unexplained() const;

  /// Recalls from a cue (neurons set to 1 at the start) through the
  /// relaxation dynamics, writing only `ws`. Throws sheet_error for a cue
  /// neuron off the sheet.
  recall_result recall(const std::vector<int>& cue, recall_workspace& ws,
                       const recall_params& p = {}) const;
  /// The same through a workspace of its own (hold one to recall often).
  recall_result recall(const std::vector<int>& cue,
                       const recall_params& p = {}) const;

  const std::vector<std::vector<int>>& episodes() const noexcept {
    return episodes_;
  }
  /// The context units of stored episode k, ascending (indices into the
  /// context population; unit c is row 1000 + c of T).
  std::vector<int> context_of(std::size_t k) const;
  const storage_params& storage() const noexcept { return storage_; }

  /// Share of ones in the sheet's block of T (off the diagonal).
  double density() const;
  /// Whether T_ij = 1 (units of the sheet 0-999, then the context units).
  bool linked(int i, int j) const noexcept {
    return (bits_[static_cast<std::size_t>(j) * words_
                  + static_cast<std::size_t>(i >> 6)]
            >> (i & 63))
           & 1u;
  }
  /// Number of units: the sheet's, then the context units.
  int units() const noexcept { return units_; }
  /// 64-bit words per column of T: units() rounded up to 64, over 64.
  std::size_t words_per_column() const noexcept { return words_; }
  /// Column j of T (T is symmetric: also row j) as words_per_column()
  /// words: bit k of word w set when T(64 w + k, j) = 1; the padding is 0.
  const uint64_t* column_bits(int j) const noexcept {
    return bits_.data() + static_cast<std::size_t>(j) * words_;
  }
  /// The sheet's block of T as 0/1 floats (1000 x 1000, the original's
  /// connectivity), column j = the units that j excites. Built on demand.
  Eigen::MatrixXf connectivity() const { return dense(neurons); }
  /// All of T as 0/1 floats, units() x units(). Built on demand.
  Eigen::MatrixXf full_connectivity() const { return dense(units_); }

private:
  void set(int i, int j);
  Eigen::MatrixXf dense(int n) const; // T's first n units as 0/1 floats

  storage_params storage_;
  int units_ = 0;
  std::size_t words_ = 0;      // 64-bit words per column of T
  std::vector<uint64_t> bits_; // T, column-major bits (T is symmetric)
  std::vector<std::vector<int>> episodes_;
  std::size_t ones_ = 0;
};

} // namespace darwin::neural::memory
