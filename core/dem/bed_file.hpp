#pragma once
// Particle positions read from a file: a particles output of a run (particles/*.h5,
// dataset /position, n x 3 in m), so that a case can start from a bed another run poured
// and let settle (the stirred tanks start from their own poured beds).
#include <string>
#include <vector>

#include "case/case_loader.hpp"
#include "common/vec3.hpp"

namespace demvof::dem {

/// The positions in the file named by `key` (relative to the case file if relative).
/// Errors name the key: no such file, no /position dataset, not n x 3, a position outside
/// the domain or not finite.
std::vector<Vec3> read_bed_positions(const CaseParameters& p, const std::string& key);

}  // namespace demvof::dem
