#include "dem/half_kick.hpp"

#include "dem/avx512_triples.hpp"
#include "dem/contact_batch.hpp"
#include "dem/cpu_features.hpp"

#include <algorithm>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace demvof::dem {

namespace {

// One loop for both builds, vectorised over the slots (omp simd) where the compiler can.
// The file is compiled with -ffp-contract=off: a multiply and an add stay two roundings,
// as in the plain build, so that both give the same bits. Drift: the first half kick;
// Forecast: the second, then the next first's velocities and their largest speed; Both:
// the last step's second before the first (KickPart::both).
template <bool Drift, bool Check, bool Periodic, bool Forecast, bool Both = false>
[[gnu::always_inline]] inline DriftSums kick_slots(const HalfKick& k, std::size_t lo, std::size_t hi, double half_dt, double dt) {
  static_assert(!(Drift && Forecast) && (Drift || !Check) && (Drift || !Both));
  double* __restrict const x = k.x;
  double* __restrict const v = k.v;
  double* __restrict const w = k.w;
  const double* __restrict const f = k.f;
  const double* __restrict const t = k.t;
  const double* __restrict const mass = k.mass;
  const double* __restrict const inertia = k.inertia;
  double* __restrict const rec = k.motion;
  const double* __restrict const x0 = k.x_at_build;
  const double limit2 = k.moved_limit2;
  const PeriodicBox box = k.box;
  int moved = 0;
  double v2_max = 0.0, r2_max = 0.0;
#pragma omp simd reduction(| : moved) reduction(max : v2_max, r2_max)
  for (std::size_t i = lo; i < hi; ++i) {
    const double im = half_dt / mass[i], iI = half_dt / inertia[i];
    const std::size_t b = 3 * i;
    const double dv0 = im * f[b], dv1 = im * f[b + 1], dv2 = im * f[b + 2];
    const double dw0 = iI * t[b], dw1 = iI * t[b + 1], dw2 = iI * t[b + 2];
    // (with Both, the last step's second half kick first: the velocities at its end)
    const double s0 = Both ? v[b] + dv0 : v[b], s1 = Both ? v[b + 1] + dv1 : v[b + 1], s2 = Both ? v[b + 2] + dv2 : v[b + 2];
    const double a0 = Both ? w[b] + dw0 : w[b], a1 = Both ? w[b + 1] + dw1 : w[b + 1], a2 = Both ? w[b + 2] + dw2 : w[b + 2];
    const double v0 = s0 + dv0, v1 = s1 + dv1, v2 = s2 + dv2;
    v[b] = v0, v[b + 1] = v1, v[b + 2] = v2;
    w[b] = a0 + dw0, w[b + 1] = a1 + dw1, w[b + 2] = a2 + dw2;
    if constexpr (Forecast) {  // the same forces again
      const double u0 = v0 + dv0, u1 = v1 + dv1, u2 = v2 + dv2;
      v2_max = std::max(v2_max, u0 * u0 + u1 * u1 + u2 * u2);
    }
    if constexpr (Drift) {
      const double x1 = x[b] + dt * v0, x2 = x[b + 1] + dt * v1, x3 = x[b + 2] + dt * v2;
      x[b] = x1, x[b + 1] = x2, x[b + 2] = x3;
      const double speed2 = v0 * v0 + v1 * v1 + v2 * v2;
      v2_max = std::max(v2_max, speed2);
      // the same half step of these forces predicts the step's end for the dashpots
      double* const m = rec + motion::kStride * i;
      m[motion::kRecordDvEnd] = dv0, m[motion::kRecordDvEnd + 1] = dv1, m[motion::kRecordDvEnd + 2] = dv2;
      m[motion::kRecordDwEnd] = dw0, m[motion::kRecordDwEnd + 1] = dw1, m[motion::kRecordDwEnd + 2] = dw2;
      m[motion::kRecordMass] = mass[i], m[motion::kRecordInertia] = inertia[i];
      if constexpr (Check) {
        double r[3] = {x1 - x0[b], x2 - x0[b + 1], x3 - x0[b + 2]};
        if constexpr (Periodic) box.nearest_image(r);
        const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        moved |= r2 > limit2 ? 1 : 0;
        r2_max = std::max(r2_max, r2);
      }
    }
  }
  return {moved != 0, v2_max, r2_max};
}

#if defined(__x86_64__)
// GCC 12's AVX-512 headers leave the unused lanes' source of some intrinsics undefined on
// purpose (_mm512_undefined_*), which -Wmaybe-uninitialized reports at each use
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define DEMVOF_AVX512 __attribute__((DEMVOF_AVX512_TARGET, always_inline)) inline

// (a x^2 + a y^2) + a z^2 of eight slots whose components lie as in components()
DEMVOF_AVX512 __m512d squared_norms(__m512d a0, __m512d a1, __m512d a2) {
  const Components c = components(a0, a1, a2);
  return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(c.x, c.x), _mm512_mul_pd(c.y, c.y)), _mm512_mul_pd(c.z, c.z));
}

// lanes shift .. 7 of lo, then lanes 0 .. shift - 1 of hi
template <int Shift>
DEMVOF_AVX512 __m512d join(__m512d hi, __m512d lo) {
  return _mm512_castsi512_pd(_mm512_alignr_epi64(_mm512_castpd_si512(hi), _mm512_castpd_si512(lo), Shift));
}

// The records of eight slots: slot l's dv and dw are the triples at 3 l of the two
// streams (dv0 dv1 dv2: as in components()), moved side by side (from one vector, or the
// triple across two joined by valign), then its mass and inertia (unpacked in pairs)
// into lanes 6 and 7; one aligned line each.
DEMVOF_AVX512 void store_records(double* rec, __m512d dv0, __m512d dv1, __m512d dv2, __m512d dw0, __m512d dw1, __m512d dw2,
                                 __m512d mass, __m512d inertia) {
  const __m512d mi_even = _mm512_unpacklo_pd(mass, inertia), mi_odd = _mm512_unpackhi_pd(mass, inertia);
  const __m512d dv05 = join<6>(dv1, dv0), dw05 = join<6>(dw1, dw0), dv15 = join<7>(dv2, dv1), dw15 = join<7>(dw2, dw1);
  // per slot: the vectors holding its triples, and the triple's first lane there
  const __m512d dv_src[8] = {dv0, dv0, dv05, dv1, dv1, dv15, dv2, dv2};
  const __m512d dw_src[8] = {dw0, dw0, dw05, dw1, dw1, dw15, dw2, dw2};
  constexpr int first[8] = {0, 3, 0, 1, 4, 0, 2, 5};
  for (int l = 0; l < 8; ++l) {
    const long long a = first[l];
    const __m512i pick = _mm512_setr_epi64(a, a + 1, a + 2, 8 + a, 9 + a, 10 + a, 0, 0);
    __m512d r = _mm512_permutex2var_pd(dv_src[l], pick, dw_src[l]);
    // lanes 6, 7 from the pair (m, I) of slot l: lanes 2 (l / 2), 2 (l / 2) + 1
    const long long p = 2 * (l / 2);
    r = _mm512_mask_permutexvar_pd(r, 0xC0, _mm512_setr_epi64(0, 0, 0, 0, 0, 0, p, p + 1), l % 2 ? mi_odd : mi_even);
    _mm512_store_pd(rec + motion::kStride * l, r);
  }
}

// The half kick eight slots at a time, from lo (the rest in plain code): the same
// operations as kick_slots, written out, since GCC's own vectorisation of that loop
// stored the records one value at a time through the stack (slower than scalar code).
template <bool Drift, bool Check, bool Forecast, bool Both = false>
__attribute__((DEMVOF_AVX512_TARGET)) DriftSums kick_avx512(const HalfKick& k, std::size_t lo, std::size_t hi, double half_dt,
                                                           double dt) {
  // the arrays as locals: the intrinsics' stores may alias anything, the struct's
  // pointers included, which were otherwise loaded anew after each store
  double* const a_x = k.x;
  double* const a_v = k.v;
  double* const a_w = k.w;
  const double* const a_f = k.f;
  const double* const a_t = k.t;
  const double* const a_mass = k.mass;
  const double* const a_inertia = k.inertia;
  double* const a_motion = k.motion;
  const double* const a_x0 = k.x_at_build;
  // each slot's factor for its three components: lanes 0 0 0 1 1 1 2 2 | 2 3 3 3 ...
  const __m512i spread0 = _mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2);
  const __m512i spread1 = _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5);
  const __m512i spread2 = _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7);
  const __m512d h = _mm512_set1_pd(half_dt), step = _mm512_set1_pd(dt), limit2 = _mm512_set1_pd(k.moved_limit2);
  // spheres of one mass and inertia: those and their factors once (the same values and
  // quotients as per slot, so the same bits)
  const bool uniform = k.uniform_mass != 0.0;
  const __m512d mass_u = _mm512_set1_pd(k.uniform_mass), inertia_u = _mm512_set1_pd(k.uniform_inertia);
  const __m512d im_u = _mm512_div_pd(h, mass_u), iI_u = _mm512_div_pd(h, inertia_u);
  __m512d v2_max = _mm512_setzero_pd(), r2_max = _mm512_setzero_pd();
  __mmask8 moved = 0;
  std::size_t i = lo;
  for (; i + 8 <= hi; i += 8) {
    const std::size_t b = 3 * i;
    const __m512d mass = uniform ? mass_u : _mm512_loadu_pd(a_mass + i);
    const __m512d inertia = uniform ? inertia_u : _mm512_loadu_pd(a_inertia + i);
    const __m512d im = uniform ? im_u : _mm512_div_pd(h, mass), iI = uniform ? iI_u : _mm512_div_pd(h, inertia);
    const __m512d im0 = _mm512_permutexvar_pd(spread0, im), im1 = _mm512_permutexvar_pd(spread1, im);
    const __m512d im2 = _mm512_permutexvar_pd(spread2, im);
    const __m512d iI0 = _mm512_permutexvar_pd(spread0, iI), iI1 = _mm512_permutexvar_pd(spread1, iI);
    const __m512d iI2 = _mm512_permutexvar_pd(spread2, iI);
    const __m512d dv0 = _mm512_mul_pd(im0, _mm512_loadu_pd(a_f + b)), dv1 = _mm512_mul_pd(im1, _mm512_loadu_pd(a_f + b + 8));
    const __m512d dv2 = _mm512_mul_pd(im2, _mm512_loadu_pd(a_f + b + 16));
    const __m512d dw0 = _mm512_mul_pd(iI0, _mm512_loadu_pd(a_t + b)), dw1 = _mm512_mul_pd(iI1, _mm512_loadu_pd(a_t + b + 8));
    const __m512d dw2 = _mm512_mul_pd(iI2, _mm512_loadu_pd(a_t + b + 16));
    // (with Both, the last step's second half kick first)
    __m512d s0 = _mm512_loadu_pd(a_v + b), s1 = _mm512_loadu_pd(a_v + b + 8), s2 = _mm512_loadu_pd(a_v + b + 16);
    __m512d q0 = _mm512_loadu_pd(a_w + b), q1 = _mm512_loadu_pd(a_w + b + 8), q2 = _mm512_loadu_pd(a_w + b + 16);
    if constexpr (Both) {
      s0 = _mm512_add_pd(s0, dv0), s1 = _mm512_add_pd(s1, dv1), s2 = _mm512_add_pd(s2, dv2);
      q0 = _mm512_add_pd(q0, dw0), q1 = _mm512_add_pd(q1, dw1), q2 = _mm512_add_pd(q2, dw2);
    }
    const __m512d v0 = _mm512_add_pd(s0, dv0), v1 = _mm512_add_pd(s1, dv1), v2 = _mm512_add_pd(s2, dv2);
    _mm512_storeu_pd(a_v + b, v0), _mm512_storeu_pd(a_v + b + 8, v1), _mm512_storeu_pd(a_v + b + 16, v2);
    _mm512_storeu_pd(a_w + b, _mm512_add_pd(q0, dw0)), _mm512_storeu_pd(a_w + b + 8, _mm512_add_pd(q1, dw1));
    _mm512_storeu_pd(a_w + b + 16, _mm512_add_pd(q2, dw2));
    if constexpr (Forecast)  // the same forces again
      v2_max = _mm512_max_pd(squared_norms(_mm512_add_pd(v0, dv0), _mm512_add_pd(v1, dv1), _mm512_add_pd(v2, dv2)), v2_max);
    if constexpr (Drift) {
      const __m512d x0 = _mm512_add_pd(_mm512_loadu_pd(a_x + b), _mm512_mul_pd(step, v0));
      const __m512d x1 = _mm512_add_pd(_mm512_loadu_pd(a_x + b + 8), _mm512_mul_pd(step, v1));
      const __m512d x2 = _mm512_add_pd(_mm512_loadu_pd(a_x + b + 16), _mm512_mul_pd(step, v2));
      _mm512_storeu_pd(a_x + b, x0), _mm512_storeu_pd(a_x + b + 8, x1), _mm512_storeu_pd(a_x + b + 16, x2);
      // std::max(v2_max, speed2): a NaN speed leaves the maximum, as vmaxpd's second operand
      v2_max = _mm512_max_pd(squared_norms(v0, v1, v2), v2_max);
      store_records(a_motion + motion::kStride * i, dv0, dv1, dv2, dw0, dw1, dw2, mass, inertia);
      if constexpr (Check) {
        const __m512d r0 = _mm512_sub_pd(x0, _mm512_loadu_pd(a_x0 + b));
        const __m512d r1 = _mm512_sub_pd(x1, _mm512_loadu_pd(a_x0 + b + 8));
        const __m512d r2 = _mm512_sub_pd(x2, _mm512_loadu_pd(a_x0 + b + 16));
        const __m512d d2 = squared_norms(r0, r1, r2);
        moved |= _mm512_cmp_pd_mask(d2, limit2, _CMP_GT_OQ);
        r2_max = _mm512_max_pd(d2, r2_max);
      }
    }
  }
  DriftSums sums = kick_slots<Drift, Check, false, Forecast, Both>(k, i, hi, half_dt, dt);
  alignas(64) double lanes[16];
  _mm512_store_pd(lanes, v2_max), _mm512_store_pd(lanes + 8, r2_max);
  for (int l = 0; l < 8; ++l) sums.v2_max = std::max(sums.v2_max, lanes[l]), sums.r2_max = std::max(sums.r2_max, lanes[8 + l]);
  sums.moved = sums.moved || moved != 0;
  return sums;
}

// the variants (no periodic sides where the skin is checked: their nearest images stay
// in plain code)
DriftSums half_kick_avx512(const HalfKick& k, std::size_t lo, std::size_t hi, double half_dt, double dt, KickPart part) {
  switch (part) {
    case KickPart::second:
      return kick_avx512<false, false, false>(k, lo, hi, half_dt, dt);
    case KickPart::second_forecast:
      return kick_avx512<false, false, true>(k, lo, hi, half_dt, dt);
    case KickPart::both:  // (in the force loop: no check)
      return kick_avx512<true, false, false, true>(k, lo, hi, half_dt, dt);
    case KickPart::first:
      break;
  }
  return k.x_at_build ? kick_avx512<true, true, false>(k, lo, hi, half_dt, dt) : kick_avx512<true, false, false>(k, lo, hi, half_dt, dt);
}
#undef DEMVOF_AVX512
#pragma GCC diagnostic pop
#endif

}  // namespace

DriftSums half_kick_portable(const HalfKick& k, std::size_t lo, std::size_t hi, double half_dt, double dt, KickPart part) {
  const bool periodic = k.box.any();
  switch (part) {
    case KickPart::second:
      return kick_slots<false, false, false, false>(k, lo, hi, half_dt, dt);
    case KickPart::second_forecast:
      return kick_slots<false, false, false, true>(k, lo, hi, half_dt, dt);
    case KickPart::both:  // (in the force loop: no check)
      return kick_slots<true, false, false, false, true>(k, lo, hi, half_dt, dt);
    case KickPart::first:
      break;
  }
  if (!k.x_at_build) return kick_slots<true, false, false, false>(k, lo, hi, half_dt, dt);
  return periodic ? kick_slots<true, true, true, false>(k, lo, hi, half_dt, dt) : kick_slots<true, true, false, false>(k, lo, hi, half_dt, dt);
}


DriftSums half_kick(const HalfKick& k, std::size_t lo, std::size_t hi, double half_dt, double dt, KickPart part) {
#if defined(__x86_64__)
  const bool checked = part == KickPart::first && k.x_at_build;
  if (has_avx512() && !(checked && k.box.any())) return half_kick_avx512(k, lo, hi, half_dt, dt, part);
#endif
  return half_kick_portable(k, lo, hi, half_dt, dt, part);
}

void DriftAhead::move(std::size_t lo, std::size_t hi) {
  if (lo >= hi) return;
  v2_max = std::max(v2_max, half_kick(kick, lo, hi, half_dt, dt, part).v2_max);
  if (wrap)
    for (std::size_t i = lo; i < hi; ++i) box.wrap(kick.x + 3 * i);
}

void DriftAhead::begin(const std::vector<std::size_t>& early_slots, std::size_t lo, std::size_t hi) {
  for (std::size_t e = 0; e < early_slots.size();) {
    std::size_t run = e + 1;
    while (run < early_slots.size() && early_slots[run] == early_slots[run - 1] + 1) ++run;
    move(early_slots[e], early_slots[run - 1] + 1);
    e = run;
  }
  early = early_slots.data(), early_left = early_slots.size();
  floor = lo, done = hi;
}

void DriftAhead::move_down_to(std::size_t i) {
  const std::size_t lo = std::max(floor, i / kBlock * kBlock);
  std::size_t hi = done;
  for (; early_left > 0 && early[early_left - 1] >= lo; --early_left) {  // around the early slots
    const std::size_t e = early[early_left - 1];
    move(e + 1, hi);
    hi = e;
  }
  move(lo, hi);
  done = lo;
  // The block below, asked for now: the loop reaches it in a few rows, and its old forces
  // and torques (and its positions and velocities) then came from memory while the kick
  // waited (the blocks run downwards, each upwards, a stream the prefetchers of AMD's
  // Zen 5 did not follow: the kick took 10.5 % of the bed's time there, then 4.5 %)
  if (lo >= floor + kBlock) {
    const std::size_t b = 3 * (lo - kBlock);
    for (std::size_t o = 0; o < 3 * kBlock; o += 8) {
      __builtin_prefetch(kick.f + b + o);
      __builtin_prefetch(kick.t + b + o);
      __builtin_prefetch(kick.v + b + o, 1);
      __builtin_prefetch(kick.w + b + o, 1);
      __builtin_prefetch(kick.x + b + o, 1);
    }
  }
}

}  // namespace demvof::dem
