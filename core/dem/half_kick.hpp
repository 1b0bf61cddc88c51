#pragma once
// The velocity Verlet half kicks of spheres without a fluid (half_kick.cpp): v and w from
// the contact forces and torques; in the first, the drift, the dashpots' motion record
// and the check against the neighbour list's skin; after the second, optionally, the
// largest speed of the next step's first (with the same forces), from which the engine
// bounds that drift, so that the next step can do its first half kick inside the force
// loop (DriftAhead, Engine::step). In AVX-512 vectors where the processor has them, else
// as plain code: the same operations in the same order, the same bits.
#include "dem/periodic_box.hpp"

#include <cstddef>
#include <vector>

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
  /// Non-zero where every sphere has this mass and inertia (Engine: spheres of one
  /// radius): the vector code then reads neither array and divides once.
  double uniform_mass = 0.0, uniform_inertia = 0.0;
  double* motion = nullptr;             ///< written by the first half kick only
  const double* x_at_build = nullptr;   ///< null: no list to check against
  double moved_limit2 = 0.0;            ///< (skin / 2)^2, as NeighborList::moved_beyond_half_skin
  PeriodicBox box;                      ///< the separations from the build positions
};

/// Of a drift (done or forecast): whether a sphere moved beyond half the skin since the
/// build and the largest distance from it squared (only with x_at_build), and the largest
/// speed squared.
struct DriftSums {
  bool moved = false;
  double v2_max = 0.0, r2_max = 0.0;
};

enum class KickPart {
  first,            ///< v += h f / m, w += h t / I, x += dt v, the motion record, the sums
  second,           ///< v += h f / m, w += h t / I
  second_forecast,  ///< the second, and v2_max of the next first with these forces
  /// the last step's second and this step's first with the same forces, in one pass
  /// (Engine::run): the operations of second then first, the same bits
  both,
};

/// Slots [lo, hi), h = half_dt. With the same forces the next first half kick has the
/// very v2_max forecast here, bit for bit.
DriftSums half_kick(const HalfKick& k, std::size_t lo, std::size_t hi, double half_dt, double dt, KickPart part);
/// The same without AVX-512, wherever it runs (the reference of the vector code's test).
DriftSums half_kick_portable(const HalfKick& k, std::size_t lo, std::size_t hi, double half_dt, double dt, KickPart part);

/// The first half kick done inside the force loop, ahead of its rows (Engine::step): the
/// loop's rows run downwards, and a row reads its sphere and the partners above it, so
/// slot i must have moved before row i starts (and its old forces, which the kick reads,
/// are then cleared). reach(i) kicks and drifts the slots from `done` down to i's block
/// of kBlock, no lower than `floor`, but for the slots listed in `early`: those that other
/// threads' rows read, moved before the loop. No check against the skin: the engine's
/// bound on the spheres' distances from the build says none leaves it.
struct DriftAhead {
  static constexpr std::size_t kBlock = 16;
  HalfKick kick;  ///< without x_at_build
  double half_dt = 0.0, dt = 0.0;
  KickPart part = KickPart::first;      ///< first, or both (the last step's second too)
  double v2_max = 0.0;                  ///< the largest speed squared of the drift so far
  std::size_t floor = 0, done = 0;      ///< [floor, done) is left to move
  const std::size_t* early = nullptr;   ///< ascending, in [floor, done)
  std::size_t early_left = 0;           ///< how many of them lie below `done`
  bool wrap = false;                    ///< periodic sides: positions back into the box
  PeriodicBox box;

  /// For the chunk [lo, hi): its early slots (ascending) moved now, in runs of
  /// consecutive slots, and the rest left to reach().
  void begin(const std::vector<std::size_t>& early_slots, std::size_t lo, std::size_t hi);
  void reach(std::size_t i) {
    if (i < done && i >= floor) move_down_to(i);
  }
  /// Kick and drift [lo, hi) now (also the early slots, one by one), wrapped.
  void move(std::size_t lo, std::size_t hi);

 private:
  void move_down_to(std::size_t i);
};

}  // namespace demvof::dem
