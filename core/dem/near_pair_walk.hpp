#pragma once
// The force loop's walk over a near list (Engine::near_, theory 5.6): of its pairs, in
// the loop's order, those that touch go into the pair batch (contact_batch.hpp) with
// their springs; a contact lost since the last step has its springs relaxed and its flag
// cleared. The rows' sums (gravity, no torque) are started as the walk reaches them.
//
// The walk reads the list as one stream, eight pairs at a time, not row by row: a row
// of a settled bed has 3.4 near pairs, too few for a vector, and the walk row by row
// was scalar, a third of the force loop's samples, mostly waiting on its own copies into
// the batch. With AVX-512 the eight pairs' positions and radii are gathered, tested at
// once and the touching ones packed into the batch (vcompress); elsewhere a scalar walk
// does the same. Both give the batch the same contacts with the same values, bit for
// bit (the file is compiled without contraction into FMA, so that the separations and
// distances are the scalar loop's to the last bit).
#include <cstddef>
#include <cstdint>

#include "dem/contact_batch.hpp"
#include "dem/half_kick.hpp"
#include "dem/periodic_box.hpp"

namespace demvof::dem {

/// What the walk reads and writes (raw pointers into the engine's arrays).
struct NearWalk {
  // the near list: per pair its partner (the higher slot j of the pair (i, j)), the row's
  // sphere i (slots descend along the list), its springs (`stride` values: the
  // tangential spring, and the rolling one with EPSD) and its contact flag
  const std::uint32_t* partner = nullptr;
  const std::uint32_t* slot = nullptr;
  double* springs = nullptr;
  unsigned char* holds = nullptr;
  std::size_t size = 0, stride = 3;
  // the spheres
  const double* x = nullptr;       ///< 3 per slot
  const double* radius = nullptr;
  double uniform_radius = 0.0;     ///< non-zero: every sphere's (then not read per pair)
  const double* type = nullptr;    ///< read only with more than one type
  std::size_t types = 1;
  const double* motion = nullptr;  ///< the motion records (the mass for gravity)
  bool periodic = false;
  PeriodicBox box;
  // the sums the rows start: force m g and no torque, 3 per slot
  double* force = nullptr;
  double* torque = nullptr;
  double gravity[3] = {0.0, 0.0, 0.0};
  /// The step's first half kick, done ahead of the rows (null: done before the loop).
  DriftAhead* drift = nullptr;

  /// Before rows down to i start (and their spheres and partners are read): with drift,
  /// their spheres kicked and drifted (the kick reads the last step's forces, which the
  /// rows' start then clears).
  void reach(std::size_t i) const {
    if (drift) drift->reach(i);
  }
  /// Start the sums of row i (before anything adds to them: a pair's reaction goes to
  /// its higher slot, whose row has then started); reach(i) first.
  void start_row(std::size_t i) const {
    const double mass = motion[motion::kStride * i + motion::kRecordMass];
    for (int q = 0; q < 3; ++q) force[3 * i + q] = mass * gravity[q], torque[3 * i + q] = 0.0;
  }
};

/// A tested pair's contact flag at `at`: a contact lost since the last step goes to
/// lost[n_lost] (its springs relax once the piece is tested; lost must have room for every
/// pair of the piece), and a flag that changed is written (rare: the list stays clean).
/// No branch on touching, which is about even in a settled bed.
inline void track_contact(unsigned char* holds, std::size_t at, bool touching, std::size_t* lost, int& n_lost) {
  const bool held = holds[at] != 0;
  lost[n_lost] = at;
  n_lost += (!touching) & held;
  if (held != touching) holds[at] = touching;
}

/// Walk the pairs from m on into the batch until it holds PairBatch::kSize contacts or
/// more (at most kSize + 7) or the list ends; returns where it stopped. next_row: the
/// lowest row whose sums have started; the walk starts each row down to the last pair's
/// it tested (the caller starts those below the list's last pair).
std::size_t walk_near_pairs(const NearWalk& w, std::size_t m, std::size_t& next_row, PairBatch& batch);
/// The scalar walk, wherever the vectors are (tests hold the two together). walk_near_pairs
/// takes the vector walk where has_avx512() (cpu_features.hpp).
std::size_t walk_near_pairs_scalar(const NearWalk& w, std::size_t m, std::size_t& next_row, PairBatch& batch);

}  // namespace demvof::dem
