// Compiled for AVX-512 (x86-64-v4) on its own, and called only where the processor runs
// it (has_avx512, compiled for every x86-64 elsewhere: no function here may run first).
// What it instantiates has internal linkage (Avx512Math is in an anonymous namespace), so
// that no AVX-512 copy of a shared inline function can stand in for the portable one.
#include "dem/contact_kernel_avx512.hpp"

#include "dem/avx512_triples.hpp"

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
  /// The lanes' spheres' values (motion::kV ...): per sphere its v and w (a row of
  /// four and four) and its motion record (a row of eight) loaded whole and transposed
  /// in registers (transpose8) instead of 28 gathers for the two spheres, which were the
  /// slower (docs/dem-kernels.md, "The kernels").
  /// Mass and inertia are computed from the radii instead where the engine says they are
  /// the radii's (SphereState::mass_per_cubed_radius), and the records' columns unused.
  struct Spheres {
    const SphereState* s;
    const double* radius;  // the lanes' radii in the batch
    __m512d vw[8];   // v x y z, 0, w x y z, 0 of the lanes
    __m512d rec[8];  // the records' values
    V mass() const { return ((s->mass_per_cubed_radius * load(radius)) * load(radius)) * load(radius); }
    V operator()(std::size_t c) const {
      using namespace motion;
      if (s->mass_per_cubed_radius != 0.0 && c == kMass) return mass();
      if (s->mass_per_cubed_radius != 0.0 && c == kInertia) return ((0.4 * mass()) * load(radius)) * load(radius);
      if (c >= kRecord) return reinterpret_cast<V>(rec[c - kRecord]);
      return reinterpret_cast<V>(vw[c < kW ? c : c - kW + 4]);
    }
  };
  static Spheres sphere_values(const SphereState& s, const std::size_t* slots, const double* radii) {
    static_assert(motion::kStride == 8);
    Spheres out{&s, radii, {}, {}};
    __m512d r[8];
    for (int l = 0; l < 8; ++l) {
      const std::size_t i = slots[l];
      r[l] = triples(s.v + 3 * i, s.w + 3 * i);
    }
    transpose8(r, out.vw);
    for (int l = 0; l < 8; ++l) r[l] = _mm512_loadu_pd(s.motion + motion::kStride * slots[l]);
    transpose8(r, out.rec);
    return out;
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
