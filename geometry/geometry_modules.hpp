#pragma once
// The modules a case's geometry section asks for, as `demvof run`, the benchmarks and the
// tests build them: one place, so that they cannot differ.
#include "case/case_loader.hpp"
#include "solver/simulation.hpp"

namespace demvof::geometry {

/// The tank parts of a case (the geometry library sits above core): the fixed solid and,
/// when it turns, the impeller as an immersed boundary. Nothing for geometry.vessel = "none".
void add_geometry_modules(Simulation& sim, const CaseParameters& p);

}  // namespace demvof::geometry
