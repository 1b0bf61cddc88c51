#pragma once
// A case's [geometry] section turned into parts (meshes) and their voxelisation on the
// case's grid: the vessel's outside, baffles, shaft and impeller as one solid.
#include <string>

#include "case/schema.hpp"
#include "geometry/tank_parts.hpp"
#include "geometry/voxelize.hpp"

namespace demvof::geometry {

struct TankParts {
  VesselSpec vessel;
  BaffleSpec baffles;
  ImpellerSpec impeller;
  bool has_baffles = false, has_impeller = false;
  bool has_shaft = false;        ///< a parametric impeller's shaft (an STL impeller carries its own)
  bool vessel_from_stl = false;  ///< vessel sizes were measured from the mesh (no smooth reference)
  double level_z = 0.0;  ///< absolute height of the liquid level H
  Mesh interior, baffle_mesh, impeller_mesh, shaft_mesh;
};

/// Build the parts of the case (geometry.vessel must not be "none").
TankParts build_tank(const CaseParameters& p, const Grid& g);

/// A speed key (geometry.speed, geometry.vessel_speed) as an angular velocity about +z:
/// positive for geometry.rotation = "anticlockwise" (seen from above).
double signed_speed(const CaseParameters& p, const char* speed_key);

/// Cell solid fractions and face open fractions of everything solid: the outside of the
/// vessel, the baffles, the shaft and the impeller (in its initial position). Thin
/// parts keep their blocking effect (VoxelOptions::seal_centre_line).
VoxelFractions voxelize_tank(const TankParts& parts, const Grid& g, int subsamples, bool with_impeller = true);

/// One line for the run header.
std::string describe(const TankParts& parts);

}  // namespace demvof::geometry
