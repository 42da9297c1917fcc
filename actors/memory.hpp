#pragma once
/// @file
/// The episodic memory service's options (actors/memory.cpp).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "actors/options.hpp"
#include "neural/memory/defaults.hpp"

namespace darwin {

/// The recall's inner loops as an option: the fastest this CPU has, or one
/// by name (neural::memory::recall_kernels).
enum class recall_kernel_choice { automatic, avx512, avx2, portable };

inline const std::vector<std::pair<recall_kernel_choice, const char*>>&
choices(recall_kernel_choice) {
  static const std::vector<std::pair<recall_kernel_choice, const char*>> c = {
    {recall_kernel_choice::automatic, "auto"},
    {recall_kernel_choice::avx512, "avx512"},
    {recall_kernel_choice::avx2, "avx2"},
    {recall_kernel_choice::portable, "portable"}};
  return c;
}

struct memory_options {
  std::string dir = "darwin-memory";  ///< the versioned directory
  std::string initial = "reach_only"; ///< config/memory/NAME seed
  uint32_t recall_steps =
    neural::memory::default_recall_steps; ///< K of the recall dynamics
  uint32_t context_units =
    neural::memory::default_context_units; ///< 0: the sheet alone
  uint32_t context_per_episode =
    neural::memory::default_context_per_episode; ///< context code size
  recall_kernel_choice recall_kernels = recall_kernel_choice::automatic;
  /// Threads of a plan request's recalls (0: one per core).
  uint32_t recall_threads = 0;
  /// darwin.debug.kill-after-store: the process kills itself (SIGKILL)
  /// once memory has persisted a new episode, before it acknowledges it.
  bool kill_after_store = false;

  /// What the ranges alone do not say, or "" (context sizes, the kernels
  /// this CPU has).
  std::string check() const;

  template <class F>
  void each(F&& f) {
    f(dir, {"memory.dir", "the versioned memory directory (seeded when it "
                          "holds no version)"});
    f(initial, {"memory.initial", "the shipped memory (config/memory/NAME) "
                                  "that seeds an empty directory"});
    f(recall_steps,
      option_meta{"memory.recall-steps",
                  "Euler steps of every recall (the original: 500)"}
        .in(1, 100000));
    f(context_units, option_meta{"memory.context-units",
                                 "hidden context units beside the sheet (0: "
                                 "the original's sheet alone)"}
                       .in(0, 20000));
    f(context_per_episode,
      option_meta{"memory.context-per-episode",
                  "context units each stored episode recruits (1 to "
                  "context-units; 0 when there are none)"}
        .in(0, 20000));
    f(recall_kernels,
      {"memory.recall-kernels",
       "the recall's inner loops: auto (AVX-512 where the CPU has it, else "
       "the build's), avx512, avx2 or portable (the same recalls at other "
       "speeds; one not in this build or CPU is refused at start-up)"});
    f(recall_threads,
      option_meta{"memory.recall-threads",
                  "threads of a plan request's recalls: 0 one per core, 1 "
                  "for a node whose cores other work keeps busy; the plan is "
                  "the same for every count"}
        .in(0, 256));
    f(kill_after_store,
      {"debug.kill-after-store",
       "the process kills itself (SIGKILL) once memory has persisted a new "
       "episode and before it acknowledges it: the worst moment to lose a "
       "memory node, for the tests of retried stores; never in production"});
  }
};

} // namespace darwin
