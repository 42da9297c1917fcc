// Which of the recall's kernels run (episodic_memory.hpp, recall_kernels):
// the build's and, in an AVX2 build, the AVX-512 ones where the CPU has
// them (neural/memory/kernels/).

#include <atomic>
#include <stdexcept>
#include <string>

#include "neural/memory/episodic_memory.hpp"

namespace darwin::neural::memory {

namespace {

std::atomic<int>& kernels_chosen() {
  static std::atomic<int> k{static_cast<int>(best_recall_kernels())};
  return k;
}

} // namespace

recall_kernels best_recall_kernels() {
#ifdef __AVX2__
  static const bool wide = [] {
    __builtin_cpu_init(); // also when called before the constructors ran
    return __builtin_cpu_supports("avx512f")
           && __builtin_cpu_supports("avx512bw")
           && __builtin_cpu_supports("avx512vl")
           && __builtin_cpu_supports("avx512dq");
  }();
  return wide ? recall_kernels::avx512 : recall_kernels::avx2;
#else
  return recall_kernels::portable;
#endif
}

recall_kernels recall_kernels_in_use() {
  return static_cast<recall_kernels>(kernels_chosen().load());
}

bool has_recall_kernels(recall_kernels k) {
  // An AVX2 build has the AVX2 kernels and, where the CPU has AVX-512,
  // those; a build without -march has the portable ones only.
  const recall_kernels best = best_recall_kernels();
  return k == best
         || (best == recall_kernels::avx512 && k == recall_kernels::avx2);
}

void use_recall_kernels(recall_kernels k) {
  const recall_kernels best = best_recall_kernels();
  if (!has_recall_kernels(k))
    throw std::invalid_argument(
      std::string("recall kernels ") + to_string(k)
      + " are not available in this build on this CPU (best: " + to_string(best)
      + ")");
  kernels_chosen().store(static_cast<int>(k));
}

const char* to_string(recall_kernels k) {
  switch (k) {
  case recall_kernels::portable:
    return "portable";
  case recall_kernels::avx2:
    return "avx2";
  case recall_kernels::avx512:
    return "avx512";
  }
  return "unknown";
}

recall_kernels recall_kernels_named(const std::string& name) {
  for (auto k :
       {recall_kernels::portable, recall_kernels::avx2, recall_kernels::avx512})
    if (name == to_string(k))
      return k;
  throw std::invalid_argument("unknown recall kernels '" + name
                              + "' (portable, avx2 or avx512)");
}

} // namespace darwin::neural::memory
