#pragma once
// The stirred tank's parts as walls for the DEM particles: the vessel (an analytic
// cylinder with its elliptical head or flat floor; an STL vessel as a distance field),
// the baffles, and the impeller and its shaft, which turn with the impeller. Distance
// fields are built once here (CGAL) and read by the DEM in the time loop.
#include <vector>

#include "dem/walls.hpp"
#include "geometry/tank_builder.hpp"

namespace demvof::geometry {

struct ParticleWallOptions {
  double spacing = 5e-4;        ///< distance-field lattice spacing, m
  double band = 2e-3;           ///< distances stored up to this, m (at least the largest radius)
  double impeller_omega = 0.0;  ///< rad/s about +z, positive anticlockwise from above
  double vessel_omega = 0.0;    ///< a turning vessel's wall speed, rad/s
};

/// The ring about the vertical axis through `axis` that holds the mesh's surface at any
/// angle of a turn about it (Wall::ring).
dem::SurfaceRing surface_ring(const Mesh& mesh, const Vec3& axis);

std::vector<dem::Wall> tank_particle_walls(const TankParts& parts, const ParticleWallOptions& o);

}  // namespace demvof::geometry
