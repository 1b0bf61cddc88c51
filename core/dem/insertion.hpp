#pragma once
// Where particles start: a regular lattice (the paper's 20 x 20 x 24 block) or a random
// non-overlapping fill of a box to a solid fraction. Each particle gets its id and its
// initial height band (bottom, middle, top third of the set) for colouring.
#include <cstdint>
#include <functional>
#include <vector>

#include "common/vec3.hpp"

namespace demvof::dem {

struct LatticeSpec {
  Index3 count{1, 1, 1};
  double spacing = 0.0;     ///< centre-to-centre distance
  Vec3 first = Vec3::Zero();  ///< centre of the sphere at the lower corner
};

struct RandomFillSpec {
  Vec3 lower = Vec3::Zero(), upper = Vec3::Zero();  ///< box the sphere centres fill
  long count = 0;
  double radius = 0.0;
  std::uint64_t seed = 1;
  /// Where set, a centre it refuses is not used (a solid in the region: baffles, shaft).
  std::function<bool(const Vec3&)> accept;
};

std::vector<Vec3> lattice_positions(const LatticeSpec& s);
/// Random sequential insertion without overlap (a cell grid keeps it linear in count);
/// returns fewer positions than asked when the box is too full (the caller reports it).
std::vector<Vec3> random_fill_positions(const RandomFillSpec& s, long max_attempts_per_particle = 1000);
/// 0, 1, 2 for the bottom, middle and top third of the set's initial heights.
std::vector<double> height_bands(const std::vector<Vec3>& x);

}  // namespace demvof::dem
