#pragma once
/// @file
/// The kernels one recall runs: `narrow` are the build's (AVX2 with -march
/// x86-64-v3, else portable loops); an AVX2 build has the AVX-512 ones too
/// (DARWIN_RECALL_WIDE), chosen per recall on a CPU that has them. Included
/// by neural/memory/recall.cpp only.

#ifdef __AVX2__
#include "neural/memory/kernels/avx2.hpp"
#include "neural/memory/kernels/avx512.hpp"
#define DARWIN_RECALL_WIDE 1
#else
#include "neural/memory/kernels/portable.hpp"
#endif

namespace darwin::neural::memory::kernels {
namespace {

#ifdef __AVX2__
namespace narrow = avx2;
#else
namespace narrow = portable;
#endif

// The kernels one recall runs.
struct kernel_set {
  bool wide = false;
#ifdef DARWIN_RECALL_WIDE
#define DARWIN_KERNEL(name, ...)                                               \
  return wide ? avx512::name(__VA_ARGS__) : narrow::name(__VA_ARGS__)
#else
#define DARWIN_KERNEL(name, ...) return narrow::name(__VA_ARGS__)
#endif
  void replace_marks(unsigned char* dst, unsigned char flag,
                     const uint64_t* was_col, const uint64_t* col,
                     std::size_t n) const {
    DARWIN_KERNEL(replace_marks, dst, flag, was_col, col, n);
  }
  void add_where(float* v, const uint64_t* col, std::size_t n, float x) const {
    DARWIN_KERNEL(add_where, v, col, n, x);
  }
  void add_where(int32_t* v, const unsigned char* bytes, std::size_t groups,
                 int32_t x) const {
    DARWIN_KERNEL(add_where, v, bytes, groups, x);
  }
  void reach_sum(const unsigned char* bytes, long stride, const float* Ah,
                 long groups, float part[8]) const {
    DARWIN_KERNEL(reach_sum, bytes, stride, Ah, groups, part);
  }
  void lanes_of_bytes(float* out, const unsigned char* bytes, long stride,
                      long from, long to) const {
    DARWIN_KERNEL(lanes_of_bytes, out, bytes, stride, from, to);
  }
  bool step_slots(float* u, float* Ah, const float* c, const float* sheet,
                  const float* live, unsigned char* fell, long groups, float a,
                  float dt, float inv_next, float inh, float d) const {
    DARWIN_KERNEL(step_slots, u, Ah, c, sheet, live, fell, groups, a, dt,
                  inv_next, inh, d);
  }
  void slot_product(const float* T, long ld, const float* u, long n,
                    float* c) const {
    DARWIN_KERNEL(slot_product, T, ld, u, n, c);
  }
#undef DARWIN_KERNEL
};

} // namespace
} // namespace darwin::neural::memory::kernels
