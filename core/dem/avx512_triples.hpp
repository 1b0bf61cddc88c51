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

}  // namespace
}  // namespace demvof::dem
#endif
