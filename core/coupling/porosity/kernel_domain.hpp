#pragma once
// What every porosity kernel sees of one particle and the grid: the grid's axis sizes and
// kinds with the optional fluid mask, the particle centre in cell units, and the sink its
// shares go to. Shared by the kernels in coupling/porosity/ and by build_weights.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "grid/grid.hpp"

namespace demvof::coupling {
struct KernelOptions;
}

namespace demvof::coupling::porosity {

/// Throws std::invalid_argument naming `kernel` unless the reach a of the options is
/// positive and finite (the kernels that spread over a ball of a R).
void check_positive_reach(const char* kernel, const KernelOptions& o);

// floor/ceil to an integer cell index. The positions were checked finite; the clamp only
// keeps a far-away point from overflowing the conversion.
inline long floor_index(double t) { return static_cast<long>(std::floor(std::clamp(t, -1e9, 1e9))); }
inline long ceil_index(double t) { return static_cast<long>(std::ceil(std::clamp(t, -1e9, 1e9))); }

// Periodic image of an axis index in [0, n). The centre is wrapped before the kernel is
// laid out, so the modulo runs only for the few cells that cross the boundary.
inline long wrap(long u, int n) {
  if (u >= 0 && u < n) return u;
  const long r = u % n;
  return r < 0 ? r + n : r;
}

// The grid as the kernels see it: axis sizes and kinds, and the optional fluid mask.
struct Domain {
  const Grid& g;
  const char* mask;  // nullptr: every interior cell is fluid
  std::array<int, 3> n;
  std::array<bool, 3> periodic;

  // Interior index along axis d of an unwrapped cell index u, or -1 beyond a wall.
  long axis_cell(int d, long u) const {
    if (periodic[d]) return wrap(u, n[d]);
    return u >= 0 && u < n[d] ? u : -1;
  }
  // The same, but a cell beyond a wall is clamped onto the boundary cell (central and
  // divided models: the share stays with the nearest interior cell).
  long axis_cell_clamped(int d, long u) const {
    if (periodic[d]) return wrap(u, n[d]);
    return std::clamp(u, 0L, static_cast<long>(n[d] - 1));
  }
  long flat(long i, long j, long k) const {
    return g.index(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k));
  }
  bool receives(long c) const { return mask == nullptr || mask[c] != 0; }
};

// Particle centre in cell units from the origin, wrapped into [0, n) on periodic axes so
// that every kernel index stays within one period of the interior.
struct CellPoint {
  double t[3];
};

CellPoint to_cell_units(const Domain& D, const double* x);

/// The cell that contains the centre (clamped onto the boundary cell beyond a wall).
long containing_cell(const Domain& D, const CellPoint& p);

/// Fallback receiver: the cell containing the centre if it may receive, otherwise the
/// receiving cell with the nearest centre in the first Chebyshev shell (up to
/// kFallbackReach) that has one, otherwise the containing cell.
long nearest_receiving_cell(const Domain& D, const CellPoint& p);

/// Where a kernel puts one particle's raw shares: counted only (cell == nullptr, the
/// first pass of build_weights) or written (the second pass). The raw shares are
/// normalised to sum 1 afterwards.
struct ShareSink {
  long* cell = nullptr;
  double* weight = nullptr;
  std::size_t count = 0;
  void operator()(long c, double w) {
    if (cell != nullptr) {
      cell[count] = c;
      weight[count] = w;
    }
    ++count;
  }
};

/// Cells whose centre lies within rc (cell units) of the centre, dropped beyond walls and
/// in masked cells, each passed with its squared distance d2 (cell units) to
/// share(d2) -> raw weight >= 0, or < 0 for a cell that takes no share. The candidates are the
/// bounding box of the ball; testing each is faster than cutting rows with a square root.
/// A kernel wider than a periodic axis reaches some cells twice; each entry counts, so the
/// weights still sum to 1. Returns the number of shares emitted.
template <class Share>
int visit_ball(const Domain& D, const CellPoint& p, double rc, Share&& share, ShareSink& emit) {
  long lo[3], hi[3];
  for (int d = 0; d < 3; ++d) {
    lo[d] = ceil_index(p.t[d] - rc - 0.5);
    hi[d] = floor_index(p.t[d] + rc - 0.5);
    if (!D.periodic[d]) {  // cells beyond a wall are dropped
      lo[d] = std::max(lo[d], 0L);
      hi[d] = std::min(hi[d], static_cast<long>(D.n[d] - 1));
    }
  }
  const double r2 = rc * rc;
  int emitted = 0;
  for (long k = lo[2]; k <= hi[2]; ++k) {
    const double dz = static_cast<double>(k) + 0.5 - p.t[2];
    const long kk = wrap(k, D.n[2]);
    for (long j = lo[1]; j <= hi[1]; ++j) {
      const double dy = static_cast<double>(j) + 0.5 - p.t[1];
      const double rem = r2 - dz * dz - dy * dy;
      if (rem < 0.0) continue;
      const long row = D.flat(0, wrap(j, D.n[1]), kk);
      for (long i = lo[0]; i <= hi[0]; ++i) {
        const double dx = static_cast<double>(i) + 0.5 - p.t[0];
        if (dx * dx > rem) continue;
        const long c = row + wrap(i, D.n[0]);
        if (!D.receives(c)) continue;
        const double w = share(r2 - rem + dx * dx);
        if (w < 0.0) continue;
        emit(c, w);
        ++emitted;
      }
    }
  }
  return emitted;
}

}  // namespace demvof::coupling::porosity
