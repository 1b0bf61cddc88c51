#pragma once
// Explicit transport of a cell-centred turbulence scalar over one (sub-)step:
//   phi' = phi + dt [ sum_in |u_f| (phi_nb - phi) / h + sum_f Gamma_f (phi_nb - phi) / h^2 ]
// with first-order upwind advection in advective form (the face velocities are the
// MAC ones) and a diffusivity Gamma_f per face direction (the mean of the two cells'),
// over the faces WallLayout marks passable: no flux through walls (zero gradient, the
// wall functions set what the wall does). The update is a convex combination of
// neighbours when dt * rate <= 1 (stable_rate), so it keeps k, epsilon and the normal
// stresses positive; the caller sub-cycles to stay there. An optional cross diffusivity
// Gamma_dl (d != l: the off-diagonal of a diffusivity tensor, e.g. Daly & Harlow's
// C_s (k / eps) R_dl) adds the flux Gamma_dl dphi/dx_l through the faces normal to d, the
// tangential derivative being the mean of the two cells' central differences (one-sided
// next to a wall, zero where both sides are walls). It is conservative but not monotone;
// for a realisable R it keeps the tensor positive semi-definite, so it only ever
// diffuses. See docs/theory.md, "Turbulence: numerics".
#include <array>
#include <vector>

#include "grid/grid.hpp"
#include "turbulence/wall_layout.hpp"

namespace demvof {

struct TransportInputs {
  const Grid* grid = nullptr;
  const WallLayout* walls = nullptr;
  std::array<const double*, 3> u{};      ///< face velocities
  std::array<const double*, 3> gamma{};  ///< cell diffusivity per face direction, m^2/s
  /// cell cross diffusivities Gamma_xy, Gamma_xz, Gamma_yz (m^2/s); null: none
  std::array<const double*, 3> gamma_cross{};
  /// with gamma_cross: three padded work fields for the cells' tangential derivatives
  std::array<std::vector<double>, 3>* cross_work = nullptr;
};

/// Index into gamma_cross of the pair (d, l), d != l.
inline int cross_index(int d, int l) { return d + l - 1; }

/// Largest dt-rate (1/s) of the update over the fluid cells: dt <= 1 / rate keeps it monotone.
double stable_rate(const TransportInputs& in);
/// One explicit update of `phi` (ghosts filled by the caller) into `out`, fluid cells only.
void transport_cells(const TransportInputs& in, const std::vector<double>& phi, double dt, std::vector<double>& out);

}  // namespace demvof
