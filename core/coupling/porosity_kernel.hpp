#pragma once
// Particle-to-grid kernels (paper eqs 16-17): how the volume of each DEM sphere, and the
// force it exerts on the fluid, is shared among the fluid cells. The weights are built
// once per coupling step and then used for every deposited quantity, so the porosity
// and the reaction force see the same distribution.
//
//   central    all of it in the cell that contains the centre (the classic PCM);
//   divided    the sphere cut into sub-volumes on an s x s x s lattice, each sub-volume
//              to the cell that contains its lattice point;
//   dual_grid  spread evenly over every cell whose centre lies within a R of the
//              particle centre (the "porous sphere" of Jing et al. 2016, a = 4), so a
//              particle crossing a face changes each cell by a small step only;
//              optionally smooth, with weights (1 - d^2/(a R)^2)^2 of the distance d of
//              the cell centre, so that eps is continuous in the particle positions;
//   gaussian   a Gaussian of sigma = a R / 3 over the cells whose centres lie within a R,
//              shifted to zero at that radius (continuous in the particle positions).
//
// Shares that would land outside a wall boundary or in a masked solid cell are dropped
// and the rest renormalised, so the weights of a particle always sum to 1 and the
// particle volume and force are conserved to rounding. On a periodic axis the kernel
// wraps. docs/theory.md (section "Particle-to-grid kernels") has the details.
#include <array>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "grid/grid.hpp"

namespace demvof::coupling {

namespace porosity {
struct Domain;
struct CellPoint;
struct ShareSink;
}  // namespace porosity

struct KernelOptions;

/// One particle-to-grid kernel: a file in coupling/porosity/ that defines a
/// `const PorosityKernel` and one line in coupling/porosity_kernels.def that registers
/// it. build_weights resolves it once per call and calls `visit` once per particle.
struct PorosityKernel {
  std::string_view name;     ///< the case's `coupling.porosity` value
  std::string_view summary;  ///< one line for the schema and the docs
  /// Throws std::invalid_argument for options the kernel cannot use; nullptr: any.
  void (*check)(const KernelOptions&);
  /// Tables shared by every particle of one build_weights call; nullptr: none.
  std::shared_ptr<const void> (*prepare)(const KernelOptions&);
  /// Emits the raw shares (>= 0) of one particle of radius rc (cell units) and returns how
  /// many; the count and fill passes call it alike, so they agree entry for entry.
  int (*visit)(const porosity::Domain&, const porosity::CellPoint&, double rc, const KernelOptions&,
               const void* tables, porosity::ShareSink&);
  /// Squared width of the kernel's spread beyond the cell it lands in, m^2, for the
  /// self-induced correction (self_induced_velocity.hpp); nullptr: not calibrated for it.
  double (*spread_squared)(const KernelOptions&, double radius);
};

namespace porosity {
extern const PorosityKernel dual_grid;  // the paper's kernel, the default
}  // namespace porosity

/// Every registered kernel, in the order of coupling/porosity_kernels.def.
std::span<const PorosityKernel* const> porosity_kernels();
/// The kernel named `name`; std::invalid_argument naming the choices otherwise.
const PorosityKernel& find_porosity_kernel(std::string_view name);
/// The registered names, "a, b, c".
std::string porosity_kernel_names();

struct KernelOptions {
  const PorosityKernel* model = &porosity::dual_grid;
  double a = 4.0;          ///< dual grid and gaussian: cells whose centres lie within a * R of the particle centre (paper eq 16, a = 4 after Jing et al.)
  bool smooth = false;     ///< dual grid: weights (1 - d^2/(a R)^2)^2 of the distance d of the cell centre instead of equal ones (continuous in the particle's position)
  int divided_points = 5;  ///< divided: sub-volumes on an s x s x s lattice over the sphere's bounding cube, those inside the sphere kept, equal shares
  const std::vector<char>* fluid_cells = nullptr;  ///< optional padded-layout mask: 0 = solid cell (tank wall), never receives a share
};

/// Per-particle list of (cell, weight): compressed rows. Weights of a particle are >= 0
/// and sum to 1 up to rounding (renormalised over the cells that may receive: inside the
/// domain and fluid), so particle volume and force are conserved exactly.
struct KernelWeights {
  std::vector<std::size_t> start;  ///< size n+1; particle p owns entries [start[p], start[p+1])
  std::vector<long> cell;          ///< padded flat index of an INTERIOR cell (periodic axes wrapped, never a ghost)
  std::vector<double> weight;
};

/// Largest divided_points: s^3 = 262144 sub-volumes per particle is far beyond any use, and
/// the bound lets the per-particle lattice tables live on the stack.
constexpr int kMaxDividedPoints = 64;

/// Chebyshev reach, in cells, of the nearest-fluid-cell search of the fallback.
constexpr int kFallbackReach = 3;

/// x: 3n positions (xyz interleaved, as the DEM stores them), radius: n radii. Rebuilds
/// `out` (reuses its capacity: no allocation once warmed up). Throws std::invalid_argument
/// for a <= 0 (dual grid), divided_points outside [1, kMaxDividedPoints] (divided) or a
/// mask of the wrong size, and NumericalError for a non-finite position or radius.
///
/// Fallbacks (each keeps the weights summing to 1): a dual-grid or gaussian particle with no cell
/// centre within a R (small, between centres), or any particle whose candidate cells are
/// all dropped, goes to the nearest cell that may receive, searched outwards from the
/// cell containing the centre (which is that cell itself unless it is masked). If no
/// fluid cell lies within kFallbackReach cells, the containing cell takes it regardless.
void build_weights(const Grid& g, const KernelOptions& o, const double* x, const double* radius, std::size_t n,
                   KernelWeights& out);

/// solid[c] += sum_p w_pc V_p / V_cell over interior cells (caller zeroes it; padded
/// layout). V_p = 4/3 pi R^3.
void deposit_volume(const Grid& g, const KernelWeights& w, const double* radius, std::size_t n,
                    std::vector<double>& solid);

/// Force density (N/m^3) of per-particle forces f (3n, xyz interleaved):
/// out[d][c] += sum_p w_pc f_p[d] / V_cell; the sum over cells of out * V_cell equals the
/// sum of the forces (momentum conserved to rounding).
void deposit_vector(const Grid& g, const KernelWeights& w, const double* f, std::size_t n,
                    std::array<std::vector<double>, 3>& out);

}  // namespace demvof::coupling
