#include "dem/near_pair_walk.hpp"

#include "dem/avx512_triples.hpp"
#include "dem/cpu_features.hpp"

#include <algorithm>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace demvof::dem {

namespace {
// pairs tested together: a vector of AVX-512 (the scalar walk takes as many, so that both
// stop at the same pair)
constexpr std::size_t kChunk = 8;
constexpr std::size_t kListAhead = 64;  // pairs
constexpr std::size_t kRowsAhead = 16;
}  // namespace

std::size_t walk_near_pairs_scalar(const NearWalk& w, std::size_t m, std::size_t& next_row, PairBatch& b) {
  int q = b.count;
  const bool epsd = w.stride >= 6;
  while (m < w.size && q < PairBatch::kSize) {
    const std::size_t m_end = std::min(w.size, m + kChunk);
    std::size_t lost[kChunk];
    int n_lost = 0;
    for (; m < m_end; ++m) {
      const std::size_t i = w.slot[m], j = w.partner[m];
      w.reach(i);
      while (next_row > i) w.start_row(--next_row);
      double r[3] = {w.x[3 * i] - w.x[3 * j], w.x[3 * i + 1] - w.x[3 * j + 1], w.x[3 * i + 2] - w.x[3 * j + 2]};
      if (w.periodic) w.box.nearest_image(r);
      const double ri = w.radius[i], rj = w.radius[j], rs = ri + rj;
      const double d2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      const bool touching = d2 < rs * rs;
      b.put(q, r, ri, rj, i, j, m, w.springs + w.stride * m, epsd,
            w.types == 1 ? 0 : static_cast<std::size_t>(w.type[i]) * w.types + static_cast<std::size_t>(w.type[j]));
      track_contact(w.holds, m, touching, lost, n_lost);
      q += touching;
    }
    for (int e = 0; e < n_lost; ++e) std::fill_n(w.springs + w.stride * lost[e], w.stride, 0.0);
  }
  b.count = q;
  return m;
}

#if defined(__x86_64__)
// GCC 12's AVX-512 headers leave the unused lanes' source of some intrinsics undefined on
// purpose (_mm512_undefined_*), which -Wmaybe-uninitialized reports at each use
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
namespace {
#define DEMVOF_AVX512 __attribute__((DEMVOF_AVX512_TARGET, always_inline)) inline

// r turned into its nearest image along an axis of period `length`: r - L round(r / L),
// std::round's halves away from zero, as PeriodicBox::nearest_image
DEMVOF_AVX512 __m512d nearest_image(__m512d r, double length) {
  const __m512d l = _mm512_set1_pd(length), t = _mm512_div_pd(r, l);
  __m512d k = _mm512_roundscale_pd(t, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
  const __mmask8 half = _mm512_cmp_pd_mask(_mm512_abs_pd(_mm512_sub_pd(t, k)), _mm512_set1_pd(0.5), _CMP_GE_OQ);
  const __m512d sign_one = _mm512_or_pd(_mm512_and_pd(t, _mm512_set1_pd(-0.0)), _mm512_set1_pd(1.0));
  k = _mm512_mask_add_pd(k, half, k, sign_one);
  return _mm512_sub_pd(r, _mm512_mul_pd(l, k));
}

DEMVOF_AVX512 void pack(double* out, __mmask8 keep, __m512d v) { _mm512_storeu_pd(out, _mm512_maskz_compress_pd(keep, v)); }
DEMVOF_AVX512 void pack(std::size_t* out, __mmask8 keep, __m512i v) {
  _mm512_storeu_si512(out, _mm512_maskz_compress_epi64(keep, v));
}

#undef DEMVOF_AVX512

__attribute__((DEMVOF_AVX512_TARGET)) std::size_t walk_avx512(const NearWalk& w, std::size_t m, std::size_t& next_row,
                                                             PairBatch& b) {
  static_assert(PairBatch::kCapacity >= PairBatch::kSize + 2 * static_cast<int>(kChunk) - 1,
                "the packed stores write a whole vector past the batch's count");
  int q = b.count;
  const bool epsd = w.stride >= 6;
  const __m512i lanes = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
  const __m512i stride = _mm512_set1_epi64(static_cast<long long>(w.stride));
  const __m512i types = _mm512_set1_epi64(static_cast<long long>(w.types));
  const __m512d zero = _mm512_setzero_pd();
  while (m < w.size && q < PairBatch::kSize) {
    const std::size_t n = std::min(kChunk, w.size - m);
    const auto valid = static_cast<__mmask8>(0xFFu >> (kChunk - n));
    // the list's streams some chunks ahead: the springs are read by gathers, which the
    // hardware's prefetchers do not follow, and the others, followed, still waited
    // (a line of 8 values each)
    for (std::size_t line = 0; line < w.stride; ++line) __builtin_prefetch(w.springs + w.stride * (m + kListAhead) + 8 * line, 1);
    __builtin_prefetch(w.partner + m + kListAhead);
    __builtin_prefetch(w.slot + m + kListAhead);
    __builtin_prefetch(w.holds + m + kListAhead, 1);
    w.reach(w.slot[m + n - 1]);
    for (const std::size_t last = w.slot[m + n - 1]; next_row > last;) {
      w.start_row(--next_row);
      // a row's motion record and position some rows ahead (the rows run downwards)
      if (next_row >= kRowsAhead) {
        __builtin_prefetch(w.motion + motion::kStride * (next_row - kRowsAhead));
        __builtin_prefetch(w.x + 3 * (next_row - kRowsAhead));
      }
    }
    // partner j and row i
    const __m512i j = _mm512_cvtepu32_epi64(_mm256_maskz_loadu_epi32(valid, w.partner + m));
    const __m512i i = _mm512_cvtepu32_epi64(_mm256_maskz_loadu_epi32(valid, w.slot + m));
    // (the positions as rows of i's and j's triples, transposed: not gathered; a lane past
    // `valid` reads slot 0's)
    __m512d rows[8], columns[8];
    for (std::size_t l = 0; l < kChunk; ++l) {
      const std::size_t at_i = l < n ? w.slot[m + l] : 0, at_j = l < n ? w.partner[m + l] : 0;
      rows[l] = triples(w.x + 3 * at_i, w.x + 3 * at_j);
    }
    transpose8(rows, columns);
    __m512d r[3];
    for (int e = 0; e < 3; ++e) {
      r[e] = _mm512_maskz_sub_pd(valid, columns[e], columns[4 + e]);
      if (w.periodic && w.box.on[static_cast<std::size_t>(e)]) r[e] = nearest_image(r[e], w.box.length[static_cast<std::size_t>(e)]);
    }
    // (spheres of one radius: the radii not gathered; the lanes past `valid` are not read)
    const bool uniform = w.uniform_radius != 0.0;
    const __m512d ri = uniform ? _mm512_set1_pd(w.uniform_radius) : _mm512_mask_i64gather_pd(zero, valid, i, w.radius, 8);
    const __m512d rj = uniform ? ri : _mm512_mask_i64gather_pd(zero, valid, j, w.radius, 8);
    const __m512d rs = _mm512_add_pd(ri, rj);
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(r[0], r[0]), _mm512_mul_pd(r[1], r[1])), _mm512_mul_pd(r[2], r[2]));
    const __mmask8 touching = _mm512_mask_cmp_pd_mask(valid, d2, _mm512_mul_pd(rs, rs), _CMP_LT_OQ);
    // the flags: those that changed written (rare), a lost contact's springs relaxed
    const __m128i flags = _mm_maskz_loadu_epi8(valid, w.holds + m);
    const auto held = static_cast<unsigned>(_mm_test_epi8_mask(flags, flags)) & 0xFFu;
    for (unsigned changed = held ^ touching; changed != 0; changed &= changed - 1) {
      const auto l = static_cast<std::size_t>(__builtin_ctz(changed));
      w.holds[m + l] = static_cast<unsigned char>((touching >> l) & 1u);
    }
    for (unsigned lost = held & ~static_cast<unsigned>(touching); lost != 0; lost &= lost - 1)
      std::fill_n(w.springs + w.stride * (m + static_cast<std::size_t>(__builtin_ctz(lost))), w.stride, 0.0);
    // the touching pairs packed into the batch's next lanes, in order
    const __m512i place = _mm512_add_epi64(_mm512_set1_epi64(static_cast<long long>(m)), lanes);
    pack(b.rx + q, touching, r[0]), pack(b.ry + q, touching, r[1]), pack(b.rz + q, touching, r[2]);
    pack(b.ri + q, touching, ri), pack(b.rj + q, touching, rj);
    pack(b.slot_i + q, touching, i), pack(b.slot_j + q, touching, j), pack(b.entry + q, touching, place);
    const __m512i spring = _mm512_mullo_epi64(place, stride);
    double* const h = w.springs;
    if (w.stride == 3) {
      // the chunk's springs lie one after the other (the near list's order): three loads
      // (masked at the list's end) and the triples' components, not three gathers
      const double* const at = h + 3 * m;
      const unsigned values = 3 * static_cast<unsigned>(n);
      const auto first = [values](unsigned from) {
        return static_cast<__mmask8>(values <= from ? 0u : values - from >= 8 ? 0xFFu : (1u << (values - from)) - 1u);
      };
      const Components c = components(_mm512_maskz_loadu_pd(first(0), at), _mm512_maskz_loadu_pd(first(8), at + 8),
                                      _mm512_maskz_loadu_pd(first(16), at + 16));
      pack(b.hx + q, touching, c.x), pack(b.hy + q, touching, c.y), pack(b.hz + q, touching, c.z);
    } else {
      pack(b.hx + q, touching, _mm512_mask_i64gather_pd(zero, touching, spring, h, 8));
      pack(b.hy + q, touching, _mm512_mask_i64gather_pd(zero, touching, spring, h + 1, 8));
      pack(b.hz + q, touching, _mm512_mask_i64gather_pd(zero, touching, spring, h + 2, 8));
    }
    if (epsd) {
      pack(b.mrx + q, touching, _mm512_mask_i64gather_pd(zero, touching, spring, h + 3, 8));
      pack(b.mry + q, touching, _mm512_mask_i64gather_pd(zero, touching, spring, h + 4, 8));
      pack(b.mrz + q, touching, _mm512_mask_i64gather_pd(zero, touching, spring, h + 5, 8));
    }
    __m512i pair = _mm512_setzero_si512();
    if (w.types != 1) {
      const __m512i ti = _mm512_cvttpd_epu64(_mm512_mask_i64gather_pd(zero, touching, i, w.type, 8));
      const __m512i tj = _mm512_cvttpd_epu64(_mm512_mask_i64gather_pd(zero, touching, j, w.type, 8));
      pair = _mm512_add_epi64(_mm512_mullo_epi64(ti, types), tj);
    }
    pack(b.pair + q, touching, pair);
    q += __builtin_popcount(touching);
    m += n;
  }
  b.count = q;
  return m;
}
}  // namespace
#pragma GCC diagnostic pop

std::size_t walk_near_pairs(const NearWalk& w, std::size_t m, std::size_t& next_row, PairBatch& batch) {
  return has_avx512() ? walk_avx512(w, m, next_row, batch) : walk_near_pairs_scalar(w, m, next_row, batch);
}
#else
std::size_t walk_near_pairs(const NearWalk& w, std::size_t m, std::size_t& next_row, PairBatch& batch) {
  return walk_near_pairs_scalar(w, m, next_row, batch);
}
#endif

}  // namespace demvof::dem
