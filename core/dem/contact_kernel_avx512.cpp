// Compiled for AVX-512 (x86-64-v4) on its own, and called only where the processor runs
// it (has_avx512, compiled for every x86-64 elsewhere: no function here may run first).
// What it instantiates has internal linkage (Avx512Math is in an anonymous namespace), so
// that no AVX-512 copy of a shared inline function can stand in for the portable one.
#include "dem/contact_kernel_avx512.hpp"

#if defined(__x86_64__) && defined(__AVX512F__) && defined(__AVX512DQ__)
#include <immintrin.h>

// GCC 12's AVX-512 headers leave the unused lanes' source of some intrinsics undefined on
// purpose (_mm512_undefined_*), which -Wmaybe-uninitialized reports at each use
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace demvof::dem {

namespace {
typedef double v8d __attribute__((vector_size(64)));
typedef long long v8l __attribute__((vector_size(64)));

/// Eight lanes of AVX-512. sqrt and recip: the processor's 14-bit estimates and Newton's
/// method (the error squares each step): two steps for 1/x; one for 1/sqrt(x), then one
/// on the root itself, s + (x - s^2) / (2 s) with 1/(2 s) from the estimate.
struct Avx512Math {
  using V = v8d;
  using M = v8l;
  static constexpr int kLanes = 8;
  static V splat(double x) { return V{} + x; }
  static V load(const double* a) { return reinterpret_cast<V>(_mm512_load_pd(a)); }  // the batch's lanes: 64-byte aligned
  static void store(double* a, V v) { _mm512_store_pd(a, reinterpret_cast<__m512d>(v)); }
  static V sqrt(V x) {
    V y = reinterpret_cast<V>(_mm512_rsqrt14_pd(reinterpret_cast<__m512d>(x)));
    y = y + (0.5 * y) * (1.0 - (x * y) * y);  // 1/sqrt(x) to 28 bits ((x y) y: no overflow for tiny x)
    const V s = x * y;
    const V root = s + (0.5 * y) * (x - s * s);
    return x > 0.0 ? root : V{};  // the estimate of 1/sqrt(0) is infinite: sqrt(0) = 0
  }
  static V recip(V x) {
    V y = reinterpret_cast<V>(_mm512_rcp14_pd(reinterpret_cast<__m512d>(x)));
    y = y + y * (1.0 - x * y);
    return y + y * (1.0 - x * y);
  }
  // as std::max and std::min: (a < b) ? b : a and (b < a) ? b : a
  static V max(V a, V b) { return reinterpret_cast<V>(_mm512_max_pd(reinterpret_cast<__m512d>(b), reinterpret_cast<__m512d>(a))); }
  static V min(V a, V b) { return reinterpret_cast<V>(_mm512_min_pd(reinterpret_cast<__m512d>(b), reinterpret_cast<__m512d>(a))); }
  static V select(M m, V a, V b) { return m ? a : b; }
  static M both(M a, M b) { return a & b; }
  static double largest(V v) { return _mm512_reduce_max_pd(reinterpret_cast<__m512d>(v)); }
  /// The lanes' spheres' values (motion::kV ...) gathered from the particle arrays and
  /// the motion records: the load ports take them, where the transposes of the other
  /// kernel (transpose_motion) were shuffles on the port the arithmetic also needs.
  /// Mass and inertia are computed from the radii instead where the engine says they are
  /// the radii's (SphereState::mass_per_cubed_radius): four gathers of 28 fewer.
  struct Spheres {
    const SphereState* s;
    __m512i at3, at8;  // the slots times 3 (v, w) and times motion::kStride
    const double* radius;  // the lanes' radii in the batch
    V mass() const { return ((s->mass_per_cubed_radius * load(radius)) * load(radius)) * load(radius); }
    V operator()(std::size_t c) const {
      using namespace motion;
      if (s->mass_per_cubed_radius != 0.0 && c == kMass) return mass();
      if (s->mass_per_cubed_radius != 0.0 && c == kInertia) return ((0.4 * mass()) * load(radius)) * load(radius);
      const double* base = c < kW ? s->v + c : c < kRecord ? s->w + (c - kW) : s->motion + (c - kRecord);
      return reinterpret_cast<V>(_mm512_i64gather_pd(c < kRecord ? at3 : at8, base, 8));
    }
  };
  static Spheres sphere_values(const SphereState& s, const std::size_t* slots, const double* radii) {
    static_assert(motion::kStride == 8);
    const __m512i i = _mm512_load_si512(slots);  // the batch's lanes: 64-byte aligned
    return {&s, _mm512_add_epi64(_mm512_slli_epi64(i, 1), i), _mm512_slli_epi64(i, 3), radii};
  }
};

template <RollingModel Model>
double batch(PairBatch& b, const SphereState& s, double dt, double inv_dt) {
  if (s.uniform_radius != 0.0) return hertz_mindlin_batch<Model, true, Avx512Math, true>(b, s, dt, inv_dt);
  return hertz_mindlin_batch<Model, true, Avx512Math>(b, s, dt, inv_dt);
}
}  // namespace

const bool avx512_contact_kernel_built = true;

double hertz_mindlin_batch_avx512(PairBatch& b, const SphereState& s, double dt, double inv_dt, RollingModel model) {
  switch (model) {
    case RollingModel::none: return batch<RollingModel::none>(b, s, dt, inv_dt);
    case RollingModel::cdt: return batch<RollingModel::cdt>(b, s, dt, inv_dt);
    case RollingModel::epsd: return batch<RollingModel::epsd>(b, s, dt, inv_dt);
  }
  return 0.0;
}

}  // namespace demvof::dem
#pragma GCC diagnostic pop
#else
// compiled without AVX-512 (not x86-64): the engine keeps to the portable kernel
namespace demvof::dem {
const bool avx512_contact_kernel_built = false;
double hertz_mindlin_batch_avx512(PairBatch&, const SphereState&, double, double, RollingModel) { return 0.0; }
}  // namespace demvof::dem
#endif
