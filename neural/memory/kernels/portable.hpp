#pragma once
/// @file
/// The recall's kernels without vector instructions (a build without
/// -march): loops over the set bits, Eigen's product. See common.hpp.

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "neural/memory/kernels/common.hpp"

namespace darwin::neural::memory::kernels {
namespace {
namespace portable {

// A column of T is n 64-bit words, bit k of word w = unit 64 w + k.

// A slot's bit `flag` in dst (one byte per unit): cleared where the column
// was_col (the unit that had the slot, or null) has a set bit, then set
// where col has one. One pass over the bytes.
void replace_marks(unsigned char* dst, unsigned char flag,
                   const uint64_t* was_col, const uint64_t* col,
                   std::size_t n) {
  for (std::size_t w = 0; w < n; ++w) {
    if (was_col)
      for (uint64_t x = was_col[w]; x != 0; x &= x - 1)
        dst[64 * w + static_cast<std::size_t>(__builtin_ctzll(x))] &=
          static_cast<unsigned char>(~flag);
    for (uint64_t x = col[w]; x != 0; x &= x - 1)
      dst[64 * w + static_cast<std::size_t>(__builtin_ctzll(x))] |= flag;
  }
}

// v[k] += x for every set bit k of col (v has 64 n floats).
void add_where(float* v, const uint64_t* col, std::size_t n, float x) {
  for (std::size_t w = 0; w < n; ++w)
    for (uint64_t b = col[w]; b != 0; b &= b - 1)
      v[64 * w + static_cast<std::size_t>(__builtin_ctzll(b))] += x;
}

// v[k] += x for every set bit k of the `groups` bytes (v has 8 groups ints).
void add_where(int32_t* v, const unsigned char* bytes, std::size_t groups,
               int32_t x) {
  for (std::size_t g = 0; g < groups; ++g)
    for (int l = 0; l < 8; ++l)
      if ((bytes[g] >> l) & 1u)
        v[8 * g + static_cast<std::size_t>(l)] += x;
}

// The step's sums of V (see step_sums).
step_sums sum_slots(const float* u, const float* sheet, const float* cue,
                    long groups) {
  step_sums r;
  float l[3][8] = {};
  for (long g = 0; g < groups; ++g)
    for (int k = 0; k < 8; ++k) {
      const long c = 8 * g + k;
      l[0][k] += u[c];
      l[1][k] += u[c] * sheet[c];
      l[2][k] += u[c] * cue[c];
      r.context_max = std::max(r.context_max, u[c] * (1.0f - sheet[c]));
      r.cue_max = std::max(r.cue_max, u[c] * cue[c]);
    }
  for (int k = 0; k < 8; ++k) {
    r.all += l[0][k];
    r.sheet += l[1][k];
    r.cue += l[2][k];
  }
  return r;
}

// The step of the slots, 8 at a time: Ah += inv_next u, then u = live (a u
// + dt (c - inh - d sheet)); bit l of fell[g] set when live slot 8 g + l's
// u fell to 0 or below; whether any did.
bool step_slots(float* u, float* Ah, const float* c, const float* sheet,
                const float* live, unsigned char* fell, long groups, float a,
                float dt, float inv_next, float inh, float d) {
  bool any = false;
  for (long g = 0; g < groups; ++g) {
    fell[g] = 0;
    for (long l = 0; l < 8; ++l) {
      const long k = 8 * g + l;
      Ah[k] += inv_next * u[k];
      u[k] = live[k] * (a * u[k] + dt * (c[k] - inh - d * sheet[k]));
      if (live[k] > 0 && u[k] <= 0)
        fell[g] = static_cast<unsigned char>(fell[g] | (1u << l));
    }
    any = any || fell[g] != 0;
  }
  return any;
}

// c = T u for the first n rows and columns of a column-major matrix T with
// leading dimension ld (a multiple of 8, at least n rounded up to 8): up to
// 96 rows at a time held in registers while the columns stream by, a
// column with u = 0 (a free slot) skipped. Eigen's general product re-reads
// and re-writes c every few columns (15 % more time in the product).

void slot_product(const float* T, long ld, const float* u, long n, float* c) {
  Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>> M(
    T, n, n, Eigen::OuterStride<>(ld));
  Eigen::Map<Eigen::VectorXf>(c, n).noalias() =
    M * Eigen::Map<const Eigen::VectorXf>(u, n);
}

// The sum of Ah over the slots whose bit is set in the `groups` bytes (one
// per 8 slots, `stride` apart), in eight lanes: lane l sums every eighth
// slot, the even and the odd groups of eight in two chains of adds, then
// the two lane by lane.
void reach_sum(const unsigned char* bytes, long stride, const float* Ah,
               long groups, float part[8]) {
  float odd[8];
  for (int l = 0; l < 8; ++l)
    part[l] = odd[l] = 0;
  for (long g = 0; g < groups; ++g)
    for (int l = 0; l < 8; ++l)
      if ((bytes[g * stride] >> l) & 1u)
        (g % 2 ? odd : part)[l] += Ah[8 * g + l];
  for (int l = 0; l < 8; ++l)
    part[l] += odd[l];
}

// out[8 g + l] = bit l of byte g (1 or 0) for the groups from .. to - 1,
// the bytes `stride` apart.
void lanes_of_bytes(float* out, const unsigned char* bytes, long stride,
                    long from, long to) {
  for (long g = from; g < to; ++g) {
    const unsigned m = bytes[g * stride];
    for (long l = 0; l < 8; ++l)
      out[8 * g + l] = static_cast<float>((m >> l) & 1u);
  }
}

} // namespace portable
} // namespace
} // namespace darwin::neural::memory::kernels
