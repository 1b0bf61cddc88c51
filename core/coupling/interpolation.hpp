#pragma once
// Grid-to-particle interpolation: what the coupling reads from the fluid at a particle
// centre. Trilinear on the grid where each quantity lives (faces for the velocity
// components, centres for scalars), so a field linear in x, y, z is reproduced exactly.
// The caller fills the ghost layers first (Grid::fill_ghosts / fill_face_ghosts): near a
// wall the stencil reaches into them, which is how the wall condition enters. A point on
// a periodic axis is wrapped into the domain; a point beyond a wall is clamped into the
// padded box.
#include <array>
#include <vector>

#include "grid/grid.hpp"

namespace demvof::coupling {

/// Trilinear interpolation of the MAC face velocities to a point: each component from its
/// own staggered face grid. Points near a wall use the wall ghost values already filled in
/// the fields (the caller fills ghosts first); points are clamped into the padded box.
Vec3 interpolate_velocity(const Grid& g, const std::vector<double>& ux, const std::vector<double>& uy,
                          const std::vector<double>& uz, const Vec3& x);
/// Trilinear interpolation of a cell-centred field (ghosts filled by the caller).
double interpolate_cell(const Grid& g, const std::vector<double>& f, const Vec3& x);
/// Gradient of a cell-centred field at x: trilinear interpolation of the face-centred
/// central differences (f[c] - f[c - stride]) / h, i.e. each component interpolated on its
/// face grid. Exact for a field linear in x, y, z.
Vec3 interpolate_gradient(const Grid& g, const std::vector<double>& f, const Vec3& x);
/// Gradient of the velocity whose cell-centred components are ux, uy, uz (ghosts filled),
/// at x: row c is grad u_c (interpolate_gradient of each). Exact for a linear velocity.
std::array<Vec3, 3> interpolate_velocity_gradient(const Grid& g, const std::vector<double>& ux,
                                                  const std::vector<double>& uy, const std::vector<double>& uz,
                                                  const Vec3& x);
/// The curl of a velocity from its gradient (rows grad u_x, grad u_y, grad u_z).
inline Vec3 curl(const std::array<Vec3, 3>& grad) {
  return Vec3(grad[2][1] - grad[1][2], grad[0][2] - grad[2][0], grad[1][0] - grad[0][1]);
}
/// Curl of the velocity whose cell-centred components are ux, uy, uz (ghosts filled), at
/// x. Exact for a velocity linear in x, y, z.
Vec3 interpolate_curl(const Grid& g, const std::vector<double>& ux, const std::vector<double>& uy,
                      const std::vector<double>& uz, const Vec3& x);

}  // namespace demvof::coupling
