#pragma once
/// @file
/// The recall's AVX2 kernels (a build with -march x86-64-v3, the default):
/// bit columns expanded 8 or 32 bits at a time into lanes of 8. See
/// common.hpp.

#ifndef __AVX2__
#error "kernels/avx2.hpp needs an AVX2 build"
#endif

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <immintrin.h>

#include "neural/memory/kernels/common.hpp"

namespace darwin::neural::memory::kernels {
namespace {
namespace avx2 {

// A column of T is n 64-bit words, bit k of word w = unit 64 w + k.

// Byte k of half h's result is 0xff when bit 32 h + k of *w is set: the
// word broadcast once from memory, each half's bytes spread by a shuffle.
struct byte_masks {
  __m256i half[2];
};
byte_masks byte_mask(const uint64_t* w) {
  const __m256i select =
    _mm256_set1_epi64x(static_cast<long long>(0x8040201008040201ull));
  const __m256i x = _mm256_set1_epi64x(static_cast<long long>(*w));
  const __m256i lo =
    _mm256_setr_epi8(0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2,
                     2, 2, 2, 2, 3, 3, 3, 3, 3, 3, 3, 3);
  const __m256i hi = _mm256_add_epi8(lo, _mm256_set1_epi8(4));
  byte_masks r;
  r.half[0] = _mm256_cmpeq_epi8(
    _mm256_and_si256(_mm256_shuffle_epi8(x, lo), select), select);
  r.half[1] = _mm256_cmpeq_epi8(
    _mm256_and_si256(_mm256_shuffle_epi8(x, hi), select), select);
  return r;
}
// Float lane k of the result is all ones when bit k of the byte v is set:
// one load from a table of the 256 masks (8 KiB; expanding the byte in
// registers takes five instructions).
struct lane_masks {
  alignas(32) uint32_t mask[256][8];
  lane_masks() {
    for (unsigned v = 0; v < 256; ++v)
      for (unsigned k = 0; k < 8; ++k)
        mask[v][k] = (v >> k) & 1u ? 0xffffffffu : 0u;
  }
};
const lane_masks masks_of_bytes;
__m256 lane_mask(unsigned v) {
  return _mm256_load_ps(
    reinterpret_cast<const float*>(masks_of_bytes.mask[v & 255u]));
}

// A slot's bit `flag` in dst (one byte per unit): cleared where the column
// was_col (the unit that had the slot, or null) has a set bit, then set
// where col has one. One pass over the bytes.
void replace_marks(unsigned char* dst, unsigned char flag,
                   const uint64_t* was_col, const uint64_t* col,
                   std::size_t n) {
  // Every word, also an empty one (its mask is 0): context units' sparse
  // columns made the test a mispredicted branch.
  const __m256i f = _mm256_set1_epi8(static_cast<char>(flag));
  for (std::size_t w = 0; w < n; ++w) {
    const byte_masks now = byte_mask(col + w);
    if (was_col) {
      const byte_masks was = byte_mask(was_col + w);
      for (int h = 0; h < 2; ++h) {
        auto* at = reinterpret_cast<__m256i*>(dst + 64 * w + 32 * h);
        const __m256i v = _mm256_andnot_si256(_mm256_and_si256(was.half[h], f),
                                              _mm256_loadu_si256(at));
        _mm256_storeu_si256(
          at, _mm256_or_si256(v, _mm256_and_si256(now.half[h], f)));
      }
    } else {
      for (int h = 0; h < 2; ++h) {
        auto* at = reinterpret_cast<__m256i*>(dst + 64 * w + 32 * h);
        _mm256_storeu_si256(at,
                            _mm256_or_si256(_mm256_loadu_si256(at),
                                            _mm256_and_si256(now.half[h], f)));
      }
    }
  }
}

// Lane l of quarter q's mask is all ones when bit 8 q + l of the 32-bit
// word broadcast in b is set: shifted to the sign bit and spread. Four of
// them cost one broadcast, where four table masks cost four byte loads.
struct quarter_masks {
  __m256i to_sign[4];
  quarter_masks() {
    for (int q = 0; q < 4; ++q)
      to_sign[q] =
        _mm256_setr_epi32(31 - 8 * q, 30 - 8 * q, 29 - 8 * q, 28 - 8 * q,
                          27 - 8 * q, 26 - 8 * q, 25 - 8 * q, 24 - 8 * q);
  }
  __m256i operator()(__m256i b, int q) const {
    return _mm256_srai_epi32(_mm256_sllv_epi32(b, to_sign[q]), 31);
  }
};

// v[k] += x for every set bit k of col (v has 64 n floats).
void add_where(float* v, const uint64_t* col, std::size_t n, float x) {
  // Every group, not only those with a set bit: adding +0 changes nothing,
  // and a branch per group would be mispredicted half of the time.
  const __m256 add = _mm256_set1_ps(x);
  const quarter_masks quarter_mask;
  const auto* halves = reinterpret_cast<const uint32_t*>(col); // little end
  for (std::size_t h = 0; h < 2 * n; ++h) { // 32 bits at a time
    const __m256i b = _mm256_set1_epi32(static_cast<int>(halves[h]));
    for (int q = 0; q < 4; ++q) {
      float* at = v + 32 * h + 8 * q;
      const __m256 m = _mm256_castsi256_ps(quarter_mask(b, q));
      _mm256_storeu_ps(
        at, _mm256_add_ps(_mm256_loadu_ps(at), _mm256_and_ps(m, add)));
    }
  }
}

// v[k] += x for every set bit k of the `groups` bytes (v has 8 groups ints).
void add_where(int32_t* v, const unsigned char* bytes, std::size_t groups,
               int32_t x) {
  const __m256i add = _mm256_set1_epi32(x);
  const quarter_masks quarter_mask;
  auto group = [&](std::size_t g, __m256i m) {
    auto* at = reinterpret_cast<__m256i*>(v + 8 * g);
    _mm256_storeu_si256(
      at, _mm256_add_epi32(_mm256_loadu_si256(at), _mm256_and_si256(m, add)));
  };
  std::size_t g = 0;
  for (; g + 4 <= groups; g += 4) { // 32 bits at a time
    uint32_t word;
    std::memcpy(&word, bytes + g, sizeof word);
    const __m256i b = _mm256_set1_epi32(static_cast<int>(word));
    for (int q = 0; q < 4; ++q)
      group(g + static_cast<std::size_t>(q), quarter_mask(b, q));
  }
  for (; g < groups; ++g)
    group(g, _mm256_castps_si256(lane_mask(bytes[g])));
}

// The step's sums of V (see step_sums).
step_sums sum_slots(const float* u, const float* sheet, const float* cue,
                    long groups) {
  step_sums r;
  __m256 all = _mm256_setzero_ps(), sh = all, cu = all, cmax = all, qmax = all;
  const __m256 one = _mm256_set1_ps(1.0f);
  for (long g = 0; g < groups; ++g) {
    const __m256 x = _mm256_loadu_ps(u + 8 * g);
    const __m256 s = _mm256_loadu_ps(sheet + 8 * g);
    const __m256 q = _mm256_mul_ps(x, _mm256_loadu_ps(cue + 8 * g));
    all = _mm256_add_ps(all, x);
    sh = _mm256_add_ps(sh, _mm256_mul_ps(x, s));
    cu = _mm256_add_ps(cu, q);
    cmax = _mm256_max_ps(cmax, _mm256_mul_ps(x, _mm256_sub_ps(one, s)));
    qmax = _mm256_max_ps(qmax, q);
  }
  float l[5][8];
  _mm256_storeu_ps(l[0], all);
  _mm256_storeu_ps(l[1], sh);
  _mm256_storeu_ps(l[2], cu);
  _mm256_storeu_ps(l[3], cmax);
  _mm256_storeu_ps(l[4], qmax);
  for (int k = 0; k < 8; ++k) {
    r.all += l[0][k];
    r.sheet += l[1][k];
    r.cue += l[2][k];
    r.context_max = std::max(r.context_max, l[3][k]);
    r.cue_max = std::max(r.cue_max, l[4][k]);
  }
  return r;
}

// The step of the slots, 8 at a time: Ah += inv_next u, then u = live (a u
// + dt (c - inh - d sheet)); bit l of fell[g] set when live slot 8 g + l's
// u fell to 0 or below; whether any did.
bool step_slots(float* u, float* Ah, const float* c, const float* sheet,
                const float* live, unsigned char* fell, long groups, float a,
                float dt, float inv_next, float inh, float d) {
  const __m256 va = _mm256_set1_ps(a), vdt = _mm256_set1_ps(dt),
               vn = _mm256_set1_ps(inv_next), vi = _mm256_set1_ps(inh),
               vd = _mm256_set1_ps(d), zero = _mm256_setzero_ps();
  int any = 0;
  for (long g = 0; g < groups; ++g) {
    const __m256 x = _mm256_loadu_ps(u + 8 * g);
    const __m256 lv = _mm256_loadu_ps(live + 8 * g);
    _mm256_storeu_ps(Ah + 8 * g, _mm256_add_ps(_mm256_loadu_ps(Ah + 8 * g),
                                               _mm256_mul_ps(vn, x)));
    const __m256 in =
      _mm256_sub_ps(_mm256_sub_ps(_mm256_loadu_ps(c + 8 * g), vi),
                    _mm256_mul_ps(vd, _mm256_loadu_ps(sheet + 8 * g)));
    const __m256 y = _mm256_mul_ps(
      lv, _mm256_add_ps(_mm256_mul_ps(va, x), _mm256_mul_ps(vdt, in)));
    _mm256_storeu_ps(u + 8 * g, y);
    const int f = _mm256_movemask_ps(_mm256_and_ps(
      _mm256_cmp_ps(lv, zero, _CMP_GT_OQ), _mm256_cmp_ps(y, zero, _CMP_LE_OQ)));
    fell[g] = static_cast<unsigned char>(f);
    any |= f;
  }
  return any != 0;
}

// c = T u for the first n rows and columns of a column-major matrix T with
// leading dimension ld (a multiple of 8, at least n rounded up to 8): up to
// 96 rows at a time held in registers while the columns stream by, a
// column with u = 0 (a free slot) skipped. Eigen's general product re-reads
// and re-writes c every few columns (15 % more time in the product).
template <int R> // R groups of 8 rows
void product_rows(const float* T, long ld, const float* u, long n, float* c,
                  long rows) {
  __m256 acc[R];
  for (int r = 0; r < R; ++r)
    acc[r] = _mm256_setzero_ps();
  for (long j = 0; j < n; ++j) {
    if (u[j] == 0)
      continue;
    const __m256 x = _mm256_set1_ps(u[j]);
    const float* col = T + j * ld;
    for (int r = 0; r < R; ++r)
#ifdef __FMA__
      acc[r] = _mm256_fmadd_ps(_mm256_loadu_ps(col + 8 * r), x, acc[r]);
#else
      acc[r] =
        _mm256_add_ps(acc[r], _mm256_mul_ps(_mm256_loadu_ps(col + 8 * r), x));
#endif
  }
  for (int r = 0; r < R; ++r) {
    const long left = rows - 8 * r; // the last group may be partial
    if (left >= 8) {
      _mm256_storeu_ps(c + 8 * r, acc[r]);
    } else {
      float part[8];
      _mm256_storeu_ps(part, acc[r]);
      std::copy_n(part, left, c + 8 * r);
    }
  }
}

// The product's row blocks: n rows in groups of `width` (8 or 16, one
// register each), the groups in blocks of at most 12 (12 independent sums
// hide an add's latency), as even as they come; kernels[k - 1] does k.
using product_kernel = void (*)(const float*, long, const float*, long, float*,
                                long);
void by_row_blocks(const product_kernel (&kernels)[12], long width,
                   const float* T, long ld, const float* u, long n, float* c) {
  const long groups = (n + width - 1) / width;
  const long blocks = (groups + 11) / 12;
  for (long b = 0, g0 = 0; b < blocks; ++b) {
    const long g1 = groups * (b + 1) / blocks;
    const long r0 = width * g0;
    const long rows = std::min(n, width * g1) - r0;
    kernels[g1 - g0 - 1](T + r0, ld, u, n, c + r0, rows);
    g0 = g1;
  }
}

void slot_product(const float* T, long ld, const float* u, long n, float* c) {
  static constexpr product_kernel kernels[12] = {
    product_rows<1>, product_rows<2>,  product_rows<3>,  product_rows<4>,
    product_rows<5>, product_rows<6>,  product_rows<7>,  product_rows<8>,
    product_rows<9>, product_rows<10>, product_rows<11>, product_rows<12>};
  by_row_blocks(kernels, 8, T, ld, u, n, c);
}

// The sum of Ah over the slots whose bit is set in the `groups` bytes (one
// per 8 slots, `stride` apart), in eight lanes: lane l sums every eighth
// slot, the even and the odd groups of eight in two chains of adds, then
// the two lane by lane.
void reach_sum(const unsigned char* bytes, long stride, const float* Ah,
               long groups, float part[8]) {
  // No branch: adding +0 is exact.
  auto group = [&](long g) {
    return _mm256_and_ps(lane_mask(bytes[g * stride]),
                         _mm256_loadu_ps(Ah + 8 * g));
  };
  __m256 even = _mm256_setzero_ps(), odd = _mm256_setzero_ps();
  long g = 0;
  for (; g + 1 < groups; g += 2) {
    even = _mm256_add_ps(even, group(g));
    odd = _mm256_add_ps(odd, group(g + 1));
  }
  if (g < groups)
    even = _mm256_add_ps(even, group(g));
  _mm256_storeu_ps(part, _mm256_add_ps(even, odd));
}

// out[8 g + l] = bit l of byte g (1 or 0) for the groups from .. to - 1,
// the bytes `stride` apart.
void lanes_of_bytes(float* out, const unsigned char* bytes, long stride,
                    long from, long to) {
  for (long g = from; g < to; ++g) {
    const unsigned m = bytes[g * stride];
    _mm256_storeu_ps(out + 8 * g,
                     _mm256_and_ps(lane_mask(m), _mm256_set1_ps(1.0f)));
  }
}

} // namespace avx2
} // namespace
} // namespace darwin::neural::memory::kernels
