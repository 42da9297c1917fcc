#include "neural/memory/episodic_memory.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <random>
#include <stdexcept>

#ifdef __AVX2__
#include <immintrin.h>
#endif

namespace darwin::neural::memory {

namespace {

// The recall's kernels: those of the build (`narrow`: AVX2 with -march
// x86-64-v3, else portable loops) and, in an AVX2 build, AVX-512 ones
// (`wide`) chosen at run time on a CPU that has them. All give the same
// results: the float sums are laid out the same way (lanes are units or
// slots, summed in the same order), so a recall does not depend on the
// machine.
namespace narrow {

// Bit-column helpers of the recall: a column of T is n 64-bit words, bit k
// of word w = unit 64 w + k. With AVX2 they expand 8 or 32 bits at a time
// into lanes; without it they loop over the set bits.
#ifdef __AVX2__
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
#endif

// A slot's bit `flag` in dst (one byte per unit): cleared where the column
// was_col (the unit that had the slot, or null) has a set bit, then set
// where col has one. One pass over the bytes.
void replace_marks(unsigned char* dst, unsigned char flag,
                   const uint64_t* was_col, const uint64_t* col,
                   std::size_t n) {
#ifdef __AVX2__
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
#else
  for (std::size_t w = 0; w < n; ++w) {
    if (was_col)
      for (uint64_t x = was_col[w]; x != 0; x &= x - 1)
        dst[64 * w + static_cast<std::size_t>(__builtin_ctzll(x))] &=
          static_cast<unsigned char>(~flag);
    for (uint64_t x = col[w]; x != 0; x &= x - 1)
      dst[64 * w + static_cast<std::size_t>(__builtin_ctzll(x))] |= flag;
  }
#endif
}

#ifdef __AVX2__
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
#endif

// v[k] += x for every set bit k of col (v has 64 n floats).
void add_where(float* v, const uint64_t* col, std::size_t n, float x) {
#ifdef __AVX2__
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

// One pass over the slots' u (8 at a time, slots padded with u = 0): the
// sums of V over all, the sheet's and the cue's slots, and the largest V
// of a context slot and of a cue slot (u >= 0 on every slot at a step's
// start: a slot whose u fell to 0 or below was left).
struct step_sums {
  float all = 0, sheet = 0, cue = 0, context_max = 0, cue_max = 0;
};
step_sums sum_slots(const float* u, const float* sheet, const float* cue,
                    long groups) {
  step_sums r;
#ifdef __AVX2__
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
#else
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
#endif
  return r;
}

// The step of the slots, 8 at a time: Ah += inv_next u, then u = live (a u
// + dt (c - inh - d sheet)); bit l of fell[g] set when live slot 8 g + l's
// u fell to 0 or below; whether any did.
bool step_slots(float* u, float* Ah, const float* c, const float* sheet,
                const float* live, unsigned char* fell, long groups, float a,
                float dt, float inv_next, float inh, float d) {
#ifdef __AVX2__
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
#else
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
#endif
}

// c = T u for the first n rows and columns of a column-major matrix T with
// leading dimension ld (a multiple of 8, at least n rounded up to 8): up to
// 96 rows at a time held in registers while the columns stream by, a
// column with u = 0 (a free slot) skipped. Eigen's general product re-reads
// and re-writes c every few columns (15 % more time in the product).
#ifdef __AVX2__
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
#endif

#ifdef __AVX2__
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
#endif

void slot_product(const float* T, long ld, const float* u, long n, float* c) {
#ifdef __AVX2__
  static constexpr product_kernel kernels[12] = {
    product_rows<1>, product_rows<2>,  product_rows<3>,  product_rows<4>,
    product_rows<5>, product_rows<6>,  product_rows<7>,  product_rows<8>,
    product_rows<9>, product_rows<10>, product_rows<11>, product_rows<12>};
  by_row_blocks(kernels, 8, T, ld, u, n, c);
#else
  Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>> M(
    T, n, n, Eigen::OuterStride<>(ld));
  Eigen::Map<Eigen::VectorXf>(c, n).noalias() =
    M * Eigen::Map<const Eigen::VectorXf>(u, n);
#endif
}

// The sum of Ah over the slots whose bit is set in the `groups` bytes (one
// per 8 slots, `stride` apart), in eight lanes: lane l sums every eighth
// slot, the even and the odd groups of eight in two chains of adds, then
// the two lane by lane.
void reach_sum(const unsigned char* bytes, long stride, const float* Ah,
               long groups, float part[8]) {
#ifdef __AVX2__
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
#else
  float odd[8];
  for (int l = 0; l < 8; ++l)
    part[l] = odd[l] = 0;
  for (long g = 0; g < groups; ++g)
    for (int l = 0; l < 8; ++l)
      if ((bytes[g * stride] >> l) & 1u)
        (g % 2 ? odd : part)[l] += Ah[8 * g + l];
  for (int l = 0; l < 8; ++l)
    part[l] += odd[l];
#endif
}

// out[8 g + l] = bit l of byte g (1 or 0) for the groups from .. to - 1,
// the bytes `stride` apart.
void lanes_of_bytes(float* out, const unsigned char* bytes, long stride,
                    long from, long to) {
  for (long g = from; g < to; ++g) {
    const unsigned m = bytes[g * stride];
#ifdef __AVX2__
    _mm256_storeu_ps(out + 8 * g,
                     _mm256_and_ps(lane_mask(m), _mm256_set1_ps(1.0f)));
#else
    for (long l = 0; l < 8; ++l)
      out[8 * g + l] = static_cast<float>((m >> l) & 1u);
#endif
  }
}

} // namespace narrow

#ifdef __AVX2__
#define DARWIN_RECALL_WIDE 1
#define DARWIN_WIDE                                                            \
  __attribute__((target("avx512f,avx512bw,avx512vl,avx512dq")))
// The AVX-512 kernels: 16 lanes where the narrow ones have 8, masks from
// the bits themselves; each mirrors its narrow twin's sums (see there).
namespace wide {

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
    narrow::add_where(v + 8 * g, bytes + g, 1, x);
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
    narrow::lanes_of_bytes(out, bytes, stride, g, to);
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
    any |=
      narrow::step_slots(u + 8 * g, Ah + 8 * g, c + 8 * g, sheet + 8 * g,
                         live + 8 * g, fell + g, 1, a, dt, inv_next, inh, d);
  return any != 0;
}

// c = T u as narrow::slot_product, 16 rows to a register (T's leading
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
  static constexpr narrow::product_kernel kernels[12] = {
    product_rows<1>, product_rows<2>,  product_rows<3>,  product_rows<4>,
    product_rows<5>, product_rows<6>,  product_rows<7>,  product_rows<8>,
    product_rows<9>, product_rows<10>, product_rows<11>, product_rows<12>};
  narrow::by_row_blocks(kernels, 16, T, ld, u, n, c);
}

} // namespace wide
#endif

std::atomic<int>& kernels_chosen() {
  static std::atomic<int> k{static_cast<int>(best_recall_kernels())};
  return k;
}

// The kernels one recall runs.
struct kernel_set {
  bool wide = false;
#ifdef DARWIN_RECALL_WIDE
#define DARWIN_KERNEL(name, ...)                                               \
  return wide ? wide::name(__VA_ARGS__) : narrow::name(__VA_ARGS__)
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

// Lanes of due queues per pool in a recall, by the number of cue units a
// unit is linked to (0 .. 14, then 15 or more).
constexpr int max_cue_classes = 16;

// Every unit's key and list link, shared by the due queues of a recall (a
// unit waits in one queue at a time).
struct due_links {
  explicit due_links(int units)
    : key(static_cast<std::size_t>(units))
    , next(static_cast<std::size_t>(units)) {}
  std::vector<float> key;
  std::vector<int> next;
};

// The units waiting to be evaluated, by key, for one lane of the recall:
// its summed growth bound G only grows, and a unit is due once G reaches
// its key. Buckets of 1 / per_unit in a ring of `buckets` (beyond it, one
// overflow list), each a list threaded through next, so a push is O(1)
// and a drain visits the buckets G passed; the least key of G's bucket is
// kept, so a drain with nothing due costs a comparison (a lane whose G
// grows slowly keeps its bucket for many steps).
class due_queue {
public:
  /// Buckets of 1 / per_unit of key; `buckets` a power of two.
  due_queue(due_links& links, float per_unit, long buckets)
    : per_unit_(per_unit)
    , ring_(buckets)
    , key_(links.key.data())
    , next_(links.next.data())
    , head_(static_cast<std::size_t>(buckets), -1) {}

  void push(int i, float key) {
    key_[static_cast<std::size_t>(i)] = key;
    const float b = key * per_unit_; // keys are >= 0: truncation = floor
    if (b >= static_cast<float>(base_ + ring_)) {
      link(over_, i);
      over_min_ = std::min(over_min_, key);
      return;
    }
    const long at = std::max(base_, static_cast<long>(b));
    if (at == base_)
      base_min_ = std::min(base_min_, key);
    link(head_[slot(at)], i);
  }

  /// Whether a drain at G may find a unit due (false: none is).
  bool may_be_due(float G) const {
    return G * per_unit_ >= static_cast<float>(base_ + 1) || G >= base_min_;
  }

  /// Moves every unit whose key <= G to `out` (in a fixed order).
  void drain(float G, std::vector<int>& out) {
    // G's bucket, at most a ring ahead (a G that is not finite, from
    // parameters that let u grow without bound, ends the drain too).
    const float b = G * per_unit_;
    const long last = b < static_cast<float>(base_ + ring_)
                        ? static_cast<long>(b)
                        : base_ + ring_;
    for (;; ++base_) {
      // Refilled once the overflow's least key is half a ring ahead, and
      // then everything that fits the ring: at least half a ring of
      // buckets passes before the next refill (refilling whenever that key
      // entered the ring re-pushed the whole overflow at every bucket when
      // many keys lay just beyond it: plan requests 12 -> 38 ms).
      if (over_ >= 0
          && over_min_ * per_unit_ < static_cast<float>(base_ + ring_ / 2))
        refill();
      int& h = head_[slot(base_)];
      int keep = -1;
      float kept_min = std::numeric_limits<float>::infinity();
      for (int i = h; i >= 0;) {
        const int n = next_[static_cast<std::size_t>(i)];
        const float k = key_[static_cast<std::size_t>(i)];
        if (k <= G) {
          out.push_back(i);
        } else {
          link(keep, i);
          kept_min = std::min(kept_min, k);
        }
        i = n;
      }
      h = -1;
      if (base_ >= last) {
        h = keep;
        base_min_ = kept_min;
        return;
      }
      // The next bucket is scanned before its least key is used.
      base_min_ = std::numeric_limits<float>::infinity();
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
  float* key_;
  int* next_;
  std::vector<int> head_;
  int over_ = -1;
  float over_min_ = std::numeric_limits<float>::infinity();
  float base_min_ = -1; // least key in bucket base_ (-1: not scanned yet)
};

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

// What a recall keeps by slot, kept by each thread from one recall to the
// next: T between the slots grows to a few MB in the 1-row cues' burst (500
// slots), and allocating, copying and first touching it anew in every
// recall cost about 5 % of the recall. Between recalls the reach bytes are all
// zero (cleared as a recall ends, wholly if one ended by an exception) and
// the per-slot vectors are zeroed as one starts; T between the slots needs
// no clearing (no entry is read before it was written in the recall).
struct recall_scratch {
  lines<float> uS, sheetS, cueS, liveS, cS, AhS; // capacity = size
  lines<float> TSS; // column-major, ld rows by uS.size() columns
  long ld = 0;
  lines<unsigned char> reach;
  bool reach_clean = true;
};
recall_scratch& scratch_of_thread() {
  thread_local recall_scratch s;
  return s;
}

} // namespace

recall_kernels best_recall_kernels() {
#ifdef DARWIN_RECALL_WIDE
  static const bool wide = [] {
    __builtin_cpu_init(); // also when called before the constructors ran
    return __builtin_cpu_supports("avx512f")
           && __builtin_cpu_supports("avx512bw")
           && __builtin_cpu_supports("avx512vl")
           && __builtin_cpu_supports("avx512dq");
  }();
  return wide ? recall_kernels::avx512 : recall_kernels::avx2;
#elif defined(__AVX2__)
  return recall_kernels::avx2;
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
  const kernel_set kern{recall_kernels_in_use() == recall_kernels::avx512};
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
  // on that key. Units no active unit ever reached had no input: they are
  // not watched, and their u is a^t (u(0) - dt Bh).
  //   The bound is kept per lane: a pool's units by how many cue units
  // they are linked to, w. A unit's input from the active cue units is at
  // most min(w Vc, sum_cue) (Vc the largest V among them, sum_cue their
  // sum), from the others at most their sum, so lane w's g is dt max(0,
  // sum V - sum_cue + min(w Vc, sum_cue) - inh_pool); the context pool's
  // lanes bound the context part further (see links). The cue units hold
  // most of V for many steps, so a unit linked to few of them waits longer
  // (2-row cues at 235 episodes: 7100 -> 1100 evaluations per recall).
  const float a = 1.0f - dt * leak;
  const float shrink =
    std::pow(a, static_cast<float>(std::max(1, p.steps))) * 0.999f;
  recall_result res;
  struct pool {
    float Bh = 0; // scaled summed inhibition
  };
  pool sheet, context;
  auto pool_of = [&](int i) -> pool& { return i < neurons ? sheet : context; };
  // Lanes: w = 0 .. classes - 1 cue units linked, the last lane for w >=
  // classes - 1 bounded with w = the cue's size; the sheet's, then the
  // context's.
  std::vector<char> is_cue(static_cast<std::size_t>(N), 0);
  int cue_units = 0;
  for (int n : cue)
    if (!is_cue[static_cast<std::size_t>(n)]) {
      is_cue[static_cast<std::size_t>(n)] = 1;
      ++cue_units;
    }
  const int classes = std::min(cue_units, max_cue_classes - 1) + 1;
  std::vector<int> lane_of_unit(static_cast<std::size_t>(N), 0);
  for (int n = 0; n < neurons; ++n) { // first: w, the cue units linked
    if (!is_cue[static_cast<std::size_t>(n)])
      continue;
    const uint64_t* col = bits_.data() + static_cast<std::size_t>(n) * words_;
    for (std::size_t w = 0; w < words_; ++w)
      for (uint64_t b = col[w]; b != 0; b &= b - 1)
        ++lane_of_unit[64 * w + static_cast<std::size_t>(__builtin_ctzll(b))];
  }
  for (int i = 0; i < N; ++i) {
    int& l = lane_of_unit[static_cast<std::size_t>(i)];
    l = std::min(l, classes - 1) + (i < neurons ? 0 : classes);
  }
  struct lane {
    due_queue due;
    float G = 0; // summed growth bound
  };
  due_links links_of_due(N);
  std::vector<lane> lanes;
  lanes.reserve(static_cast<std::size_t>(2 * classes));
  for (int l = 0; l < 2 * classes; ++l)
    lanes.push_back(lane{due_queue(links_of_due, 256, 1024)});
  auto lane_of = [&](int i) -> lane& {
    return lanes[lane_of_unit[static_cast<std::size_t>(i)]];
  };
  float pow_a = 1;        // a^t
  float inv_next = 1 / a; // a^-(t+1)
  Eigen::VectorXf Ah = Eigen::VectorXf::Zero(N);
  // sum_k T_ik Ah_k over the units k that were active and are not now: their
  // Ah no longer changes, so this input is kept up to date as they leave
  // and rejoin, and the closed form costs |S| terms.
  const long stride = static_cast<long>(words_) * 64; // N, padded
  lines<float> frozen(static_cast<std::size_t>(stride), 0.0f);
  std::vector<char> is_ever(static_cast<std::size_t>(N), 0);
  std::vector<uint64_t> watched(words_, 0); // bits: reached, or the cue
  auto set_watched = [&](int i) {
    watched[static_cast<std::size_t>(i >> 6)] |= uint64_t{1} << (i & 63);
  };
  // The active set by slot: a unit joins a free slot and leaves it free
  // (u = 0 there, so it adds nothing to the step; the closed form only sums
  // over active units); TSS is T between the slots' units.
  std::vector<int> unit_of, free_slots;
  recall_scratch& scratch = scratch_of_thread();
  // The slots' u, sheet and cue flags, live flags, input and Ah (their
  // units').
  lines<float>& uS = scratch.uS;
  lines<float>& sheetS = scratch.sheetS;
  lines<float>& cueS = scratch.cueS;
  lines<float>& liveS = scratch.liveS;
  lines<float>& cS = scratch.cS;
  lines<float>& AhS = scratch.AhS;
  for (lines<float>* v : {&uS, &sheetS, &cueS, &liveS, &AhS, &cS})
    std::fill(v->begin(), v->end(), 0.0f);
  lines<float>& TSS = scratch.TSS;
  long& ld = scratch.ld;
  // reach: for every 8 slots a row of one byte per unit, bit c % 8 of
  // byte (c / 8, i) set when slot c's unit is linked to unit i (for a free
  // slot, its last unit: see marked_of). A join marks its slot's bit in the
  // bytes of its column of T, 64 units at a time; an evaluation sums AhS
  // under unit i's bytes, 8 slots at a time.
  lines<unsigned char>& reach = scratch.reach;
  if (!scratch.reach_clean)
    std::fill(reach.begin(), reach.end(), 0);
  scratch.reach_clean = false;
  // This memory's rows (another memory's units may number otherwise).
  reach.resize(uS.size() / 8 * static_cast<std::size_t>(stride), 0);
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
  lines<int32_t> links(8 * ctx_groups, -busy);
  std::fill_n(links.begin(), H, 0);
  int top = 0;
  bool top_stale = false;
  auto relink = [&](int j, int32_t by) { // context unit j joins or leaves
    links[static_cast<std::size_t>(j - neurons)] -= by * busy;
    kern.add_where(links.data(),
                   reinterpret_cast<const unsigned char*>(column(j))
                     + neurons / 8,
                   ctx_groups, by);
    top_stale = true;
  };
  // The unit whose column slot c's bits in reach are (-1: none). A unit
  // leaving keeps them there (its AhS is set to 0, so they add nothing to
  // an evaluation, and the product skips the slot): they are replaced by
  // the next unit's in one pass, or stay past the slots in use after a
  // compaction; the rows of every slot once used are cleared as the recall
  // ends.
  std::vector<int> marked_of;
  auto mark_for = [&](long c, int j) {
    if (static_cast<long>(marked_of.size()) <= c)
      marked_of.resize(static_cast<std::size_t>(c + 1), -1);
    int& was = marked_of[static_cast<std::size_t>(c)];
    kern.replace_marks(reach_of(c), static_cast<unsigned char>(1u << (c & 7)),
                       was >= 0 ? column(was) : nullptr, column(j), words_);
    was = j;
  };

  auto closed_form = [&](int i) {
    ++res.evaluations;
    // The active units linked to i: its reach bits over the slots, in eight
    // lanes, then the lanes in order.
    float part[8];
    kern.reach_sum(reach.data() + i, stride, AhS.data(), (slots + 7) / 8, part);
    float c = frozen[i];
    for (float l : part)
      c += l;
    return pow_a * (u0[i] + dt * (c - pool_of(i).Bh));
  };
  auto watch_in = [&](lane& q, int i, float ui) {
    q.due.push(i, std::max(q.G + shrink * -ui, narrow::next_up(q.G)));
  };
  auto watch = [&](int i, float ui) { watch_in(lane_of(i), i, ui); };
  auto reserve = [&](long want) {
    if (want <= static_cast<long>(uS.size()))
      return;
    // A quarter more than asked for: the capacity stays for the thread's
    // later recalls, and a tighter T between the slots spans fewer pages.
    const long words = std::max<long>(2, (5 * want / 4 + 63) / 64);
    const long cap = 64 * words;
    const long had = static_cast<long>(uS.size());
    for (lines<float>* v : {&uS, &sheetS, &cueS, &liveS, &AhS, &cS})
      v->resize(static_cast<std::size_t>(cap), 0.0f);
    // Rows padded by a cache line: a power-of-two column stride would put
    // a row of TSS in one cache set. New entries zero: the product reads
    // whole groups of 8 rows (past the last slot into unset memory, whose
    // bits might be slow denormals).
    const long new_ld = cap + 16;
    lines<float> grown(static_cast<std::size_t>(new_ld * cap), 0.0f);
    for (long c = 0; c < had; ++c)
      std::copy_n(TSS.data() + c * ld, had, grown.data() + c * new_ld);
    TSS.swap(grown);
    ld = new_ld;
    reach.resize(static_cast<std::size_t>(cap / 8 * stride), 0);
  };
  // Column c of TSS (rows 8 from .. slots-1) from the reach bytes of its
  // unit: the live slots linked to it.
  auto slot_column = [&](long c, long from = 0) {
    kern.lanes_of_bytes(TSS.data() + c * ld,
                        reach.data() + unit_of[static_cast<std::size_t>(c)],
                        stride, from, (slots + 7) / 8);
  };
  // Few live slots among many: the live slots past the first `active` move
  // into the free ones before them, with their reach bits, their row and
  // column of TSS and their values, and the rest is cut off. Moving only
  // those costs a fraction of re-marking and rebuilding every slot.
  std::vector<std::pair<long, long>> moves; // (from, to)
  std::vector<char> moved;
  auto compact = [&] {
    const long n = slots;
    moves.clear();
    long hole = 0; // as many free slots below `active` as live ones above
    for (long c = active; c < n; ++c)
      if (liveS[c] > 0) {
        while (liveS[hole] > 0)
          ++hole;
        moves.emplace_back(c, hole++);
      }
    float* T = TSS.data();
    moved.assign(static_cast<std::size_t>(active), 0);
    for (auto [from, to] : moves) {
      const int j = unit_of[static_cast<std::size_t>(from)];
      unit_of[static_cast<std::size_t>(to)] = j;
      mark_for(to, j); // `from` keeps its marks: past the slots in use
      uS[to] = uS[from];
      sheetS[to] = sheetS[from];
      cueS[to] = cueS[from];
      AhS[to] = AhS[from];
      liveS[to] = 1;
      std::copy_n(T + from * ld, active, T + to * ld); // its column
      moved[static_cast<std::size_t>(to)] = 1;
    }
    // Rows: T is symmetric, so row `to` of a slot's column is the slot's
    // row of column `to` (slot by slot, so each column is written in one
    // place), and between two moved slots it is the old entry.
    for (long x = 0; x < active; ++x)
      if (!moved[static_cast<std::size_t>(x)])
        for (auto [from, to] : moves)
          T[x * ld + to] = T[to * ld + x];
    for (auto [from, to] : moves)
      for (auto [from2, to2] : moves)
        T[to * ld + to2] = T[from * ld + from2]; // 0 for the slot itself
    for (lines<float>* v : {&uS, &sheetS, &cueS, &AhS, &liveS})
      std::fill_n(v->begin() + active, n - active, 0.0f); // read 8 at a time
    slots = active;
    unit_of.resize(static_cast<std::size_t>(slots));
    free_slots.clear();
  };
  // T between the slots after a step's joins (`before`: the slots there
  // were before them): the new slots' columns from reach, and their rows
  // copied from them (T is symmetric) - or, when many joined, every column
  // from reach (cheaper than rows scattered over the columns); when all
  // new slots were added past the old ones (the 1-row cues' burst: 155
  // joins to 331 slots), the old columns' rows from there on only.
  std::vector<long> fresh_slots;
  auto update_TSS = [&](long before) {
    const bool past_old = std::all_of(fresh_slots.begin(), fresh_slots.end(),
                                      [&](long c) { return c >= before; });
    if (8 * static_cast<long>(fresh_slots.size()) > slots) {
      // Free slots too: the product reads them (times u = 0), never unset.
      for (long c = 0; c < slots; ++c)
        slot_column(c, past_old && c < before ? before / 8 : 0);
    } else {
      for (long c : fresh_slots)
        slot_column(c); // its own slot is not among them: T_jj = 0
      for (long c : fresh_slots)
        for (long r = 0; r < slots; ++r)
          TSS[static_cast<std::size_t>(r * ld + c)] =
            TSS[static_cast<std::size_t>(c * ld + r)];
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
    mark_for(c, j);
    const uint64_t* col = column(j);
    if (was)
      kern.add_where(frozen.data(), col, words_, -Aj);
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
    cueS[c] = is_cue[static_cast<std::size_t>(j)] ? 1.0f : 0.0f;
    liveS[c] = 1;
    ++active;
  };
  auto leave = [&](long c) {
    const int k = unit_of[static_cast<std::size_t>(c)];
    const float Ak = AhS[c];
    Ah[k] = Ak;
    const bool ctx_k = k >= neurons;
    kern.add_where(frozen.data(), column(k), words_, Ak);
    if (ctx_k)
      relink(k, -1);
    watch(k, uS[c]);
    uS[c] = sheetS[c] = cueS[c] = liveS[c] = AhS[c] = 0; // marks stay
    free_slots.push_back(static_cast<int>(c));
    --active;
  };
  for (int i = 0; i < neurons; ++i) // the cue: none of it is watched
    if (u0[i] > 0)
      set_watched(i);
  for (int i = 0; i < neurons; ++i)
    if (u0[i] > 0)
      join(i, u0[i]);
  update_TSS(0);
  std::vector<std::pair<int, float>> joined;
  std::vector<int> due;
  std::vector<unsigned char> fell; // per 8 slots: which left at this step
  for (int k = 0; k < p.steps && active > 0; ++k) {
    const narrow::step_sums sums =
      narrow::sum_slots(uS.data(), sheetS.data(), cueS.data(), (slots + 7) / 8);
    const float sum_sheet = sums.sheet, sum = sums.all;
    const float sum_context = sum - sum_sheet;
    const float inh_sheet = std::max(
      0.0f,
      static_cast<float>(-p.alpha + p.beta * static_cast<double>(sum_sheet)));
    const float inh_context = std::max(
      0.0f,
      static_cast<float>(-p.context_alpha
                         + p.context_beta * static_cast<double>(sum_context)));
    kern.slot_product(TSS.data(), ld, uS.data(), slots, cS.data());
    // inh per slot: the context's, plus the difference on sheet slots; AhS
    // of free slots gains nothing (u = 0 there).
    const long groups = (slots + 7) / 8;
    fell.resize(static_cast<std::size_t>(groups));
    const bool any_leaves =
      kern.step_slots(uS.data(), AhS.data(), cS.data(), sheetS.data(),
                      liveS.data(), fell.data(), groups, a, dt, inv_next,
                      inh_context, inh_sheet - inh_context);
    sheet.Bh += inv_next * inh_sheet;
    context.Bh += inv_next * inh_context;
    pow_a *= a;
    inv_next /= a;
    const float ctx_max = sums.context_max, sum_cue = sums.cue,
                cue_max = sums.cue_max;
    if (top_stale) {
      int32_t m = 0;
      for (const int32_t l : links) // vectorised
        m = std::max(m, l);
      top = m;
      top_stale = false;
    }
    // The lanes' bounds, each raised by a 1e-5 of sum V against the
    // rounding of the subtraction.
    const float slack = 1e-5f * sum;
    const float ctx_part =
      std::min(sum_context, static_cast<float>(top) * ctx_max);
    for (int w = 0; w < classes; ++w) {
      const float linked_cue = std::min(
        static_cast<float>(w < classes - 1 ? w : cue_units) * cue_max, sum_cue);
      lanes[static_cast<std::size_t>(w)].G +=
        dt
        * std::max(0.0f, std::min(sum, sum - sum_cue + linked_cue + slack)
                           - inh_sheet);
      lanes[static_cast<std::size_t>(classes + w)].G +=
        dt
        * std::max(0.0f, std::min(sum, sum_sheet - sum_cue + linked_cue
                                         + ctx_part + slack)
                           - inh_context);
    }
    res.steps = k + 1;
    joined.clear();
    for (lane& q : lanes) {
      if (!q.due.may_be_due(q.G))
        continue;
      due.clear();
      q.due.drain(q.G, due);
      for (int i : due) {
        const float ui = closed_form(i);
        if (ui > 0)
          joined.emplace_back(i, ui);
        else
          watch_in(q, i, ui); // later than now, also for a unit at zero
      }
    }
    bool changed = !joined.empty();
    if (any_leaves) {
      changed = true;
      for (long g = 0; g < groups; ++g)
        for (unsigned f = fell[static_cast<std::size_t>(g)]; f != 0; f &= f - 1)
          leave(8 * g + __builtin_ctz(f));
    }
    const long before = slots;
    for (auto [i, ui] : joined)
      join(i, ui);
    update_TSS(before);
    res.activity += active;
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
    Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>> T(
      TSS.data(), slots, slots, Eigen::OuterStride<>(ld));
    Eigen::Map<Eigen::VectorXf>(cS.data(), slots).noalias() =
      T * Eigen::Map<const Eigen::VectorXf>(uS.data(), slots);
    for (long c = 0; c < slots; ++c) {
      const int i = unit_of[static_cast<std::size_t>(c)];
      if (liveS[c] > 0 && i < neurons && uS[c] > 0 && cS[c] > 0)
        res.active.push_back(i);
    }
    std::sort(res.active.begin(), res.active.end());
  }
  // The rows of every slot once used hold marks; past them all are clear.
  std::fill_n(reach.begin(),
              (static_cast<long>(marked_of.size()) + 7) / 8 * stride, 0);
  scratch.reach_clean = true;
  return res;
}

} // namespace darwin::neural::memory
