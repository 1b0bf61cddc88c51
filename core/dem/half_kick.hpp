#pragma once
// The velocity Verlet half kicks of spheres without a fluid (half_kick.cpp): v and w from
// the contact forces and torques; in the first, the drift, the dashpots' motion record
// and the check against the neighbour list's skin. In AVX-512 vectors where the
// processor has them, else as plain code: the same operations in the same order, the
// same bits.
#include "dem/periodic_box.hpp"

#include <cstddef>

namespace demvof::dem {

/// What the half kicks read and write: the particle arrays (3 values a slot for x, v, w,
/// f, t), the motion records (motion::kStride a slot) and the list's build positions.
struct HalfKick {
  double* x = nullptr;
  double* v = nullptr;
  double* w = nullptr;
  const double* f = nullptr;
  const double* t = nullptr;
  const double* mass = nullptr;
  const double* inertia = nullptr;
  double* motion = nullptr;             ///< written by the first half kick only
  const double* x_at_build = nullptr;   ///< null: no list to check against
  double moved_limit2 = 0.0;            ///< (skin / 2)^2, as NeighborList::moved_beyond_half_skin
  PeriodicBox box;                      ///< the separations from the build positions
};

/// Of a drift: whether a sphere moved beyond half the skin since the
/// build (only with x_at_build), and the largest speed squared.
struct DriftSums {
  bool moved = false;
  double v2_max = 0.0;
};

enum class KickPart {
  first,   ///< v += h f / m, w += h t / I, x += dt v, the motion record, the sums
  second,  ///< v += h f / m, w += h t / I
};

/// Slots [lo, hi), h = half_dt.
DriftSums half_kick(const HalfKick& k, std::size_t lo, std::size_t hi, double half_dt, double dt, KickPart part);
/// The same without AVX-512, wherever it runs (the reference of the vector code's test).
DriftSums half_kick_portable(const HalfKick& k, std::size_t lo, std::size_t hi, double half_dt, double dt, KickPart part);

}  // namespace demvof::dem
