#pragma once
// Closed triangle meshes (baffles, impeller blades, the outside of a vessel) turned into
// what the fluid and DEM solvers read on the MAC grid: cell solid fractions, face open
// fractions and a signed distance at cell centres. Runs once at set-up, never per step.
//
// Cell solid fractions are exact: the triangles clipped to the cells (exact_volume.hpp).
// Face open fractions: for each direction d and each of s x s sub-sample lines per cell
// cross-section, the full line parallel to d is intersected with the mesh once (CGAL AABB
// tree), and the solid intervals follow from the winding number (the sign of each crossed
// triangle's d-normal), so overlapping closed components give their union. Line-triangle tests use
// exact orientation predicates with a consistent tie-break (a symbolic perturbation of the
// line), so a line through an edge or a vertex is counted exactly once: no epsilon.
//
// Layout: every field is over the whole padded Grid box (ghosts included, filled from the
// geometry itself, not mirrored; call Grid::fill_ghosts afterwards for periodic axes).
#include <array>
#include <limits>
#include <vector>

#include "dem/distance_field.hpp"
#include "geometry/mesh_types.hpp"
#include "grid/grid.hpp"

namespace demvof::geometry {

struct VoxelOptions {
  /// Sub-sample lines per cell edge: s x s lines per face and direction (face fractions).
  int subsamples = 4;
  /// Half-width of the band of exact signed distance, in cells (see signed_distance).
  double sdf_band_cells = 4;
  /// Also close a face completely when the line between the two cell CENTRES meets solid.
  /// The sub-line rule alone lets a chain of partly open faces pass a thin plate that is
  /// tilted to the grid (measured: 2 mm plate, 4 mm cells, 15-60 degrees); with this seal
  /// no chain of open faces can cross a solid that separates the domain, at the price of
  /// closing some partly open faces next to thick solids. Off = exactly the sub-line rule.
  bool seal_centre_line = false;
};

/// Padded Grid layout. solid: volume share of each cell inside the solid, [0,1].
/// open_face[d] at index(i,j,k): the face on the LOW side of cell (i,j,k) in direction d,
/// 1 = open, 0 = blocked. The blocked share of a face is the share of its s x s sub-lines,
/// each running parallel to d from the centre of cell below to the centre of cell above
/// (length h), that meet solid anywhere on that segment: a plate thinner than a cell
/// anywhere between two cell centres blocks the face between them.
struct VoxelFractions {
  std::vector<double> solid;
  std::array<std::vector<double>, 3> open_face;
};

/// All fluid: solid 0, every face open. The neutral start for accumulate().
VoxelFractions empty_fractions(const Grid& g);

/// Fractions of a closed, outward-oriented mesh (several disjoint or overlapping closed
/// components are fine for the faces; for the exact cell fractions an overlap counts with
/// its winding, so voxelise overlapping parts one at a time and accumulate()).
/// Throws InputError for an open, non-triangle or inward (negative-volume) mesh or
/// subsamples outside [1, 64].
VoxelFractions voxelize(const Mesh& solid, const Grid& g, const VoxelOptions& o = {});

/// The solid is everything OUTSIDE the closed mesh `interior` (a vessel's liquid space):
/// solid = 1 - inside share, and a face is blocked where its sub-line meets the outside.
VoxelFractions voxelize_outside(const Mesh& interior, const Grid& g, const VoxelOptions& o = {});

/// Union of parts: solid = min(1, solid_a + solid_b) (exact for disjoint parts, an upper
/// bound where they overlap inside a cell), open = min(open_a, open_b) (a sub-line blocked
/// by either part may be blocked by both, so this is the least blocking consistent value).
/// Throws InputError when the two were made on different grids.
void accumulate(VoxelFractions& into, const VoxelFractions& part);

/// Signed distance from each cell centre (padded layout) to the mesh surface, negative
/// inside (inside by the same winding rule as voxelize). Exact (AABB closest point) where
/// |distance| <= band_cells * h; beyond it clamped to +-band_cells * h. For overlapping components the
/// magnitude is the distance to the nearest triangle, buried ones included.
/// Pass std::numeric_limits<double>::infinity() for the exact distance everywhere (slow
/// far from the surface: a query deep inside a round body visits most triangles).
std::vector<double> signed_distance(const Mesh& solid, const Grid& g, double band_cells);

/// The signed distance for particle-wall contacts (dem::DistanceField): positive on the
/// particles' side, exact (CGAL closest point) within `band` of the surface and in the
/// solid near it, on a lattice
/// of `spacing`, stored only in the blocks near the surface. `outside`: the mesh bounds
/// the particles' space (a vessel), so its outside is the solid.
dem::DistanceField particle_distance_field(const Mesh& mesh, double spacing, double band, bool outside = false);

}  // namespace demvof::geometry
