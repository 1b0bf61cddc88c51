#pragma once
// Eight slots' triples (x, v, springs: three values a slot, one after the other) as three
// vectors of one component each, for the code compiled for AVX-512 alone (half_kick.cpp,
// near_pair_walk.cpp): two lane permutes a component, on the shuffle port, instead of a
// gather of eight loads. Internal to each file that includes it (an anonymous namespace),
// so that no copy of it can stand in for code that runs without AVX-512.
#if defined(__x86_64__)
#include <immintrin.h>

#include "dem/cpu_features.hpp"

namespace demvof::dem {
namespace {

struct Components {
  __m512d x, y, z;
};

/// a0 a1 a2: x0 y0 z0 x1 ... z7, into one vector per component.
__attribute__((DEMVOF_AVX512_TARGET, always_inline)) inline Components components(__m512d a0, __m512d a1, __m512d a2) {
  const __m512i x01 = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), x2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13);
  const __m512i y01 = _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), y2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14);
  const __m512i z01 = _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), z2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15);
  return {_mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, x01, a1), x2, a2),
          _mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, y01, a1), y2, a2),
          _mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, z01, a1), z2, a2)};
}

/// Eight rows of eight values (one a slot: r[l] holds slot l's values) into eight columns
/// (out[c] holds value c of the eight slots): 8 plain loads and 24 permutes on the shuffle
/// port instead of eight gathers, which are the slower on processors whose gathers split
/// into one load a lane (docs/dem-kernels.md, "The kernels").
__attribute__((DEMVOF_AVX512_TARGET, always_inline)) inline void transpose8(const __m512d (&r)[8], __m512d (&out)[8]) {
  __m512d t[8];  // pairs of rows interleaved: values 0 2 4 6 and 1 3 5 7
  for (int l = 0; l < 8; l += 2) t[l] = _mm512_unpacklo_pd(r[l], r[l + 1]), t[l + 1] = _mm512_unpackhi_pd(r[l], r[l + 1]);
  const __m512i low = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), high = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  __m512d u[8];  // four rows' values c and c + 4, c = 0 1 2 3, for rows 0-3 and 4-7
  for (int h = 0; h < 8; h += 4) {
    u[h + 0] = _mm512_permutex2var_pd(t[h], low, t[h + 2]);
    u[h + 1] = _mm512_permutex2var_pd(t[h + 1], low, t[h + 3]);
    u[h + 2] = _mm512_permutex2var_pd(t[h], high, t[h + 2]);
    u[h + 3] = _mm512_permutex2var_pd(t[h + 1], high, t[h + 3]);
  }
  for (int c = 0; c < 4; ++c) {
    out[c] = _mm512_shuffle_f64x2(u[c], u[4 + c], 0x44);
    out[c + 4] = _mm512_shuffle_f64x2(u[c], u[4 + c], 0xEE);
  }
}

/// A slot's triple as the four values a row of transpose8 takes (the fourth zero): a
/// masked load, which reads nothing past the triple (the last slot's ends the array).
__attribute__((DEMVOF_AVX512_TARGET, always_inline)) inline __m256d triple(const double* a) { return _mm256_maskz_loadu_pd(0x7, a); }

/// Two triples as one row of transpose8: a's values 0-2 and b's 4-6.
__attribute__((DEMVOF_AVX512_TARGET, always_inline)) inline __m512d triples(const double* a, const double* b) {
  return _mm512_insertf64x4(_mm512_castpd256_pd512(triple(a)), triple(b), 1);
}

}  // namespace
}  // namespace demvof::dem
#endif
