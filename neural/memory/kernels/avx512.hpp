#pragma once
/// @file
/// The recall's AVX-512 kernels (F, BW, VL, DQ), compiled into an AVX2
/// build for CPUs that have them and chosen at run time (kernel_set.hpp).
/// See common.hpp.

#include "neural/memory/kernels/avx2.hpp"

namespace darwin::neural::memory::kernels {
namespace {

#define DARWIN_WIDE                                                            \
  __attribute__((target("avx512f,avx512bw,avx512vl,avx512dq")))
// 16 lanes where the AVX2 kernels have 8, masks from
// the bits themselves; each mirrors its AVX2 twin's sums (see there).
namespace avx512 {

DARWIN_WIDE void replace_marks(unsigned char* dst, unsigned char flag,
                               const uint64_t* was_col, const uint64_t* col,
                               std::size_t n) {
  // (and with ~flag: GCC 12 warns about _mm512_andnot_si512's undefined
  // operand)
  const __m512i f = _mm512_set1_epi8(static_cast<char>(flag)),
                not_f = _mm512_set1_epi8(static_cast<char>(~flag));
  for (std::size_t w = 0; w < n; ++w) {
    auto* at = dst + 64 * w;
    __m512i v = _mm512_loadu_si512(at);
    if (was_col)
      v = _mm512_mask_mov_epi8(v, _cvtu64_mask64(was_col[w]),
                               _mm512_and_si512(v, not_f));
    v = _mm512_mask_mov_epi8(v, _cvtu64_mask64(col[w]), _mm512_or_si512(v, f));
    _mm512_storeu_si512(at, v);
  }
}

DARWIN_WIDE void add_where(float* v, const uint64_t* col, std::size_t n,
                           float x) {
  const __m512 add = _mm512_set1_ps(x);
  for (std::size_t w = 0; w < n; ++w)
    for (int q = 0; q < 4; ++q) {
      float* at = v + 64 * w + 16 * q;
      const __m512 y = _mm512_loadu_ps(at);
      const auto m = static_cast<unsigned>(col[w] >> (16 * q)) & 0xffffu;
      _mm512_storeu_ps(at, _mm512_mask_add_ps(y, _cvtu32_mask16(m), y, add));
    }
}

DARWIN_WIDE void add_where(int32_t* v, const unsigned char* bytes,
                           std::size_t groups, int32_t x) {
  const __m512i add = _mm512_set1_epi32(x);
  std::size_t g = 0;
  for (; g + 2 <= groups; g += 2) {
    uint16_t m;
    std::memcpy(&m, bytes + g, sizeof m);
    auto* at = v + 8 * g;
    const __m512i y = _mm512_loadu_si512(at);
    _mm512_storeu_si512(at,
                        _mm512_mask_add_epi32(y, _cvtu32_mask16(m), y, add));
  }
  if (g < groups)
    avx2::add_where(v + 8 * g, bytes + g, 1, x);
}

DARWIN_WIDE void reach_sum(const unsigned char* bytes, long stride,
                           const float* Ah, long groups, float part[8]) {
  __m512 sum = _mm512_setzero_ps(); // lanes 0-7 the even groups, 8-15 odd
  long g = 0;
  for (; g + 1 < groups; g += 2) {
    const unsigned m =
      bytes[g * stride] | unsigned{bytes[(g + 1) * stride]} << 8;
    sum =
      _mm512_add_ps(sum, _mm512_maskz_loadu_ps(_cvtu32_mask16(m), Ah + 8 * g));
  }
  if (g < groups) // +0 to the odd lanes
    sum = _mm512_add_ps(sum, _mm512_maskz_loadu_ps(
                               _cvtu32_mask16(bytes[g * stride]), Ah + 8 * g));
  _mm256_storeu_ps(part, _mm256_add_ps(_mm512_extractf32x8_ps(sum, 0),
                                       _mm512_extractf32x8_ps(sum, 1)));
}

DARWIN_WIDE void lanes_of_bytes(float* out, const unsigned char* bytes,
                                long stride, long from, long to) {
  const __m512 one = _mm512_set1_ps(1.0f);
  long g = from;
  for (; g + 1 < to; g += 2) {
    const unsigned m =
      bytes[g * stride] | unsigned{bytes[(g + 1) * stride]} << 8;
    _mm512_storeu_ps(out + 8 * g, _mm512_maskz_mov_ps(_cvtu32_mask16(m), one));
  }
  if (g < to)
    avx2::lanes_of_bytes(out, bytes, stride, g, to);
}

DARWIN_WIDE bool step_slots(float* u, float* Ah, const float* c,
                            const float* sheet, const float* live,
                            unsigned char* fell, long groups, float a, float dt,
                            float inv_next, float inh, float d) {
  const __m512 va = _mm512_set1_ps(a), vdt = _mm512_set1_ps(dt),
               vn = _mm512_set1_ps(inv_next), vi = _mm512_set1_ps(inh),
               vd = _mm512_set1_ps(d), zero = _mm512_setzero_ps();
  unsigned any = 0;
  long g = 0;
  for (; g + 1 < groups; g += 2) {
    const long k = 8 * g;
    const __m512 x = _mm512_loadu_ps(u + k);
    const __m512 lv = _mm512_loadu_ps(live + k);
    _mm512_storeu_ps(
      Ah + k, _mm512_add_ps(_mm512_loadu_ps(Ah + k), _mm512_mul_ps(vn, x)));
    const __m512 in =
      _mm512_sub_ps(_mm512_sub_ps(_mm512_loadu_ps(c + k), vi),
                    _mm512_mul_ps(vd, _mm512_loadu_ps(sheet + k)));
    const __m512 y = _mm512_mul_ps(
      lv, _mm512_add_ps(_mm512_mul_ps(va, x), _mm512_mul_ps(vdt, in)));
    _mm512_storeu_ps(u + k, y);
    const unsigned f = _cvtmask16_u32(_mm512_mask_cmp_ps_mask(
      _mm512_cmp_ps_mask(lv, zero, _CMP_GT_OQ), y, zero, _CMP_LE_OQ));
    fell[g] = static_cast<unsigned char>(f);
    fell[g + 1] = static_cast<unsigned char>(f >> 8);
    any |= f;
  }
  if (g < groups)
    any |= avx2::step_slots(u + 8 * g, Ah + 8 * g, c + 8 * g, sheet + 8 * g,
                            live + 8 * g, fell + g, 1, a, dt, inv_next, inh, d);
  return any != 0;
}

// c = T u as avx2::slot_product, 16 rows to a register (T's leading
// dimension at least n rounded up to 16).
template <int R> // R groups of 16 rows
DARWIN_WIDE void product_rows(const float* T, long ld, const float* u, long n,
                              float* c, long rows) {
  __m512 acc[R];
  for (int r = 0; r < R; ++r)
    acc[r] = _mm512_setzero_ps();
  for (long j = 0; j < n; ++j) {
    if (u[j] == 0)
      continue;
    const __m512 x = _mm512_set1_ps(u[j]);
    const float* col = T + j * ld;
    for (int r = 0; r < R; ++r)
      acc[r] = _mm512_fmadd_ps(_mm512_loadu_ps(col + 16 * r), x, acc[r]);
  }
  for (int r = 0; r < R; ++r) {
    const long left = rows - 16 * r; // the last group may be partial
    if (left >= 16)
      _mm512_storeu_ps(c + 16 * r, acc[r]);
    else
      _mm512_mask_storeu_ps(c + 16 * r, _cvtu32_mask16((1u << left) - 1u),
                            acc[r]);
  }
}

DARWIN_WIDE void slot_product(const float* T, long ld, const float* u, long n,
                              float* c) {
  // Blocks of at most 12 groups of 16 rows (8 or 16: 1-8 % slower).
  static constexpr avx2::product_kernel kernels[12] = {
    product_rows<1>, product_rows<2>,  product_rows<3>,  product_rows<4>,
    product_rows<5>, product_rows<6>,  product_rows<7>,  product_rows<8>,
    product_rows<9>, product_rows<10>, product_rows<11>, product_rows<12>};
  avx2::by_row_blocks(kernels, 16, T, ld, u, n, c);
}

} // namespace avx512
#undef DARWIN_WIDE

} // namespace
} // namespace darwin::neural::memory::kernels
