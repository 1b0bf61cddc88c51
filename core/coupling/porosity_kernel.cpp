#include "coupling/porosity_kernel.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "common/error.hpp"

namespace demvof::coupling {

PorosityModel parse_porosity_model(const std::string& name) {
  if (name == "central") return PorosityModel::central;
  if (name == "divided") return PorosityModel::divided;
  if (name == "dual_grid") return PorosityModel::dual_grid;
  throw std::invalid_argument("unknown porosity model '" + name + "' (choices: central, divided, dual_grid)");
}

std::string to_string(PorosityModel m) {
  switch (m) {
    case PorosityModel::central: return "central";
    case PorosityModel::divided: return "divided";
    case PorosityModel::dual_grid: return "dual_grid";
  }
  return "unknown";
}

namespace {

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

CellPoint to_cell_units(const Domain& D, const double* x) {
  CellPoint p{};
  const double h = D.g.h();
  for (int d = 0; d < 3; ++d) {
    double t = (x[d] - D.g.origin()[d]) / h;
    if (D.periodic[d]) t -= D.n[d] * std::floor(t / D.n[d]);
    p.t[d] = t;
  }
  return p;
}

long containing_cell(const Domain& D, const CellPoint& p) {
  long c[3];
  for (int d = 0; d < 3; ++d) c[d] = D.axis_cell_clamped(d, floor_index(p.t[d]));
  return D.flat(c[0], c[1], c[2]);
}

// Fallback receiver: the cell containing the centre if it may receive, otherwise the
// receiving cell with the nearest centre in the first Chebyshev shell (up to
// kFallbackReach) that has one. With no fluid cell in reach the containing cell keeps the
// share, so the volume is still conserved (a centre that deep in a wall is a DEM fault).
long nearest_receiving_cell(const Domain& D, const CellPoint& p) {
  long c0[3];
  for (int d = 0; d < 3; ++d) c0[d] = D.axis_cell_clamped(d, floor_index(p.t[d]));
  const long own = D.flat(c0[0], c0[1], c0[2]);
  if (D.receives(own)) return own;
  for (int r = 1; r <= kFallbackReach; ++r) {
    long best = -1;
    double best_d2 = 0.0;
    for (int dk = -r; dk <= r; ++dk)
      for (int dj = -r; dj <= r; ++dj)
        for (int di = -r; di <= r; ++di) {
          if (std::max({std::abs(di), std::abs(dj), std::abs(dk)}) != r) continue;  // shell only
          const long u[3] = {c0[0] + di, c0[1] + dj, c0[2] + dk};
          long a[3];
          double d2 = 0.0;
          for (int d = 0; d < 3; ++d) {
            a[d] = D.axis_cell(d, u[d]);
            const double off = static_cast<double>(u[d]) + 0.5 - p.t[d];
            d2 += off * off;
          }
          if (a[0] < 0 || a[1] < 0 || a[2] < 0) continue;
          const long c = D.flat(a[0], a[1], a[2]);
          if (D.receives(c) && (best < 0 || d2 < best_d2)) {
            best = c;
            best_d2 = d2;
          }
        }
    if (best >= 0) return best;
  }
  return own;
}

// Each visitor calls emit(cell, raw_weight) for the receiving cells of one particle and
// returns how many it emitted; the raw weights are normalised afterwards. Count and fill
// passes run the same visitor, so they agree entry for entry.

template <class Emit>
int visit_central(const Domain& D, const CellPoint& p, Emit& emit) {
  const long c = containing_cell(D, p);
  if (!D.receives(c)) return 0;
  emit(c, 1.0);
  return 1;
}

// Paper eq 16: every cell whose centre (i + 1/2 in cell units) lies within rc = a R / h of
// the particle centre, weight 1 each. The candidates are the bounding box of that ball,
// clipped at walls; testing each is faster than cutting rows with a square root (the
// dependent sqrt per row made build_weights 33 ms instead of 21 ms for 50k particles at
// a R = 2 h). A kernel wider than a periodic axis reaches some cells twice; each entry
// counts, so the weights still sum to 1.
//
// Smooth shape: weight (1 - d^2 / rc^2)^2 instead of 1, so that a cell's share goes to
// zero as its centre leaves the ball. The uniform weights jump when the set of cells
// changes (a particle of 2 mm on 4 mm cells moves a quarter of its volume at once), and
// that jump divided by the fluid step is a divergence source that does not shrink with
// the step: a step of a thousandth of the usual one drove the fluid beside a moving bed
// to ten times the impeller tip speed.
template <class Emit>
int visit_dual_grid(const Domain& D, const CellPoint& p, double rc, bool smooth, Emit& emit) {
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
        double w = 1.0;
        if (smooth) {
          const double q = 1.0 - (r2 - rem + dx * dx) / r2;
          if (!(q > 0.0)) continue;  // on the ball's edge: no share
          w = q * q;
        }
        emit(c, w);
        ++emitted;
      }
    }
  }
  return emitted;
}

// Divided model. Lattice point (i, j, k) of the s^3 lattice over the bounding cube is
// inside the sphere when sum ((m + 1/2) - s/2)^2 <= (s/2)^2, in integers
// sum (2m + 1 - s)^2 <= s^2. That is the same for every particle, so the inside points of
// each lattice row (j, k), an interval [lo, hi] in i, are tabulated once per call.
class LatticeRows {
 public:
  explicit LatticeRows(int s) : s_(s) {
    for (int k = 0; k < s; ++k)
      for (int j = 0; j < s; ++j) {
        const int rem = s * s - q2(j) - q2(k);
        int half = -1;  // largest e >= 0 with e^2 <= rem; -1: empty row
        while ((half + 1) * (half + 1) <= rem) ++half;
        // |2i + 1 - s| <= half  <=>  (s - 1 - half) / 2 <= i <= (s - 1 + half) / 2
        const int lo = half < 0 ? s : (s - half) / 2, hi = half < 0 ? -1 : (s - 1 + half) / 2;
        lo_[row(j, k)] = static_cast<short>(lo);
        hi_[row(j, k)] = static_cast<short>(hi);
      }
  }
  /// Inside points of the box [i0, i1) x [j0, j1) x [k0, k1).
  int count(int i0, int i1, int j0, int j1, int k0, int k1) const {
    int n = 0;
    for (int k = k0; k < k1; ++k)
      for (int j = j0; j < j1; ++j) {
        const int lo = std::max(i0, int{lo_[row(j, k)]}), hi = std::min(i1 - 1, int{hi_[row(j, k)]});
        n += std::max(0, hi - lo + 1);
      }
    return n;
  }

 private:
  int q2(int m) const { return (2 * m + 1 - s_) * (2 * m + 1 - s_); }
  int row(int j, int k) const { return j + kMaxDividedPoints * k; }
  int s_;
  std::array<short, kMaxDividedPoints * kMaxDividedPoints> lo_{}, hi_{};
};

// One axis of the lattice split into runs of points that fall in the same cell: point m
// sits at t - rc + (m + 1/2) step in cell units; its cell is clamped on a wall and left
// unwrapped on a periodic axis, so it is monotone in m.
struct LatticeRuns {
  int count = 0;
  // Not zeroed on purpose: built for every particle, and only runs [0, count) are read.
  std::array<int, kMaxDividedPoints + 1> start;  // run r holds points [start[r], start[r+1])
  std::array<long, kMaxDividedPoints> cell;      // interior index of run r

  LatticeRuns(const Domain& D, int d, double t, double rc, int s) {
    const double step = 2.0 * rc / s, first = t - rc + 0.5 * step;
    long previous = 0;
    for (int m = 0; m < s; ++m) {
      long u = floor_index(first + m * step);
      if (!D.periodic[d]) u = std::clamp(u, 0L, static_cast<long>(D.n[d] - 1));
      if (m == 0 || u != previous) {
        start[count] = m;
        cell[count++] = wrap(u, D.n[d]);
        previous = u;
      }
    }
    start[count] = s;
  }
};

template <class Emit>
int visit_divided(const Domain& D, const CellPoint& p, double rc, const LatticeRows& rows, int s, Emit& emit) {
  const LatticeRuns rx(D, 0, p.t[0], rc, s), ry(D, 1, p.t[1], rc, s), rz(D, 2, p.t[2], rc, s);
  int emitted = 0;
  for (int c = 0; c < rz.count; ++c)
    for (int b = 0; b < ry.count; ++b)
      for (int a = 0; a < rx.count; ++a) {
        const long cell = D.flat(rx.cell[a], ry.cell[b], rz.cell[c]);
        if (!D.receives(cell)) continue;
        const int n =
            rows.count(rx.start[a], rx.start[a + 1], ry.start[b], ry.start[b + 1], rz.start[c], rz.start[c + 1]);
        if (n == 0) continue;
        emit(cell, static_cast<double>(n));
        ++emitted;
      }
  return emitted;
}

template <class Emit>
void visit_particle(const Domain& D, const KernelOptions& o, const LatticeRows& rows, const double* x, double radius,
                    Emit&& emit) {
  const CellPoint p = to_cell_units(D, x);
  const double rc = radius / D.g.h();
  int emitted = 0;
  switch (o.model) {
    case PorosityModel::central: emitted = visit_central(D, p, emit); break;
    case PorosityModel::divided: emitted = visit_divided(D, p, rc, rows, o.divided_points, emit); break;
    case PorosityModel::dual_grid:
      // smooth: a ball of at least one cell, so that every position has cell centres
      // well inside it (a position with none would put the whole sphere into the nearest
      // cell at once)
      emitted = visit_dual_grid(D, p, o.smooth ? std::max(o.a * rc, 1.0) : o.a * rc, o.smooth, emit);
      break;
  }
  if (emitted == 0) emit(nearest_receiving_cell(D, p), 1.0);
}

void check_inputs(const Grid& g, const KernelOptions& o, const double* x, const double* radius, std::size_t n) {
  if (o.model == PorosityModel::dual_grid && !(o.a > 0.0 && std::isfinite(o.a)))
    throw std::invalid_argument("dual_grid kernel: a must be positive, got " + std::to_string(o.a));
  if (o.model == PorosityModel::divided && (o.divided_points < 1 || o.divided_points > kMaxDividedPoints))
    throw std::invalid_argument("divided kernel: divided_points must be in [1, " + std::to_string(kMaxDividedPoints) +
                                "], got " + std::to_string(o.divided_points));
  if (o.fluid_cells && o.fluid_cells->size() != g.padded_size())
    throw std::invalid_argument("porosity kernel: fluid_cells mask does not match the padded grid");
  if (n > 0 && (x == nullptr || radius == nullptr))
    throw std::invalid_argument("porosity kernel: null particle arrays");
  // One cheap serial scan, so that no NaN reaches the index arithmetic in the parallel loops.
  for (std::size_t p = 0; p < n; ++p) {
    const bool ok = std::isfinite(x[3 * p]) && std::isfinite(x[3 * p + 1]) && std::isfinite(x[3 * p + 2]) &&
                    std::isfinite(radius[p]) && radius[p] >= 0.0;
    if (!ok)
      throw NumericalError("porosity kernel: particle " + std::to_string(p) + " has a non-finite position or radius");
  }
}

}  // namespace

void build_weights(const Grid& g, const KernelOptions& o, const double* x, const double* radius, std::size_t n,
                   KernelWeights& out) {
  check_inputs(g, o, x, radius, n);
  const Domain D{g, o.fluid_cells ? o.fluid_cells->data() : nullptr, g.cells(),
                 {g.boundary(0) == BoundaryKind::periodic, g.boundary(1) == BoundaryKind::periodic,
                  g.boundary(2) == BoundaryKind::periodic}};
  const LatticeRows rows(o.model == PorosityModel::divided ? o.divided_points : 1);
  const long np = static_cast<long>(n);
  out.start.resize(n + 1);
  out.start[0] = 0;

  // Pass 1: entries per particle, then offsets.
#pragma omp parallel for schedule(static) if (np > 2000)
  for (long p = 0; p < np; ++p) {
    std::size_t count = 0;
    auto counter = [&count](long, double) { ++count; };
    visit_particle(D, o, rows, x + 3 * p, radius[p], counter);
    out.start[p + 1] = count;
  }
  for (std::size_t p = 0; p < n; ++p) out.start[p + 1] += out.start[p];
  out.cell.resize(out.start[n]);
  out.weight.resize(out.start[n]);

  // Pass 2: fill each particle's row and normalise it to sum 1.
#pragma omp parallel for schedule(static) if (np > 2000)
  for (long p = 0; p < np; ++p) {
    const std::size_t b = out.start[p], e = out.start[p + 1];
    std::size_t m = b;
    auto filler = [&](long c, double w) {
      out.cell[m] = c;
      out.weight[m] = w;
      ++m;
    };
    visit_particle(D, o, rows, x + 3 * p, radius[p], filler);
    assert(m == e && "count and fill passes disagree");
    double sum = 0.0;
    for (std::size_t q = b; q < e; ++q) sum += out.weight[q];
    for (std::size_t q = b; q < e; ++q) out.weight[q] /= sum;
  }
}

namespace {
void check_deposit(const Grid& g, const KernelWeights& w, std::size_t n, std::size_t field_size) {
  if (w.start.size() != n + 1)
    throw std::invalid_argument("deposit: weights were built for a different particle count");
  if (field_size != g.padded_size()) throw std::invalid_argument("deposit: field does not match the padded grid");
}
}  // namespace

// Serial on purpose: scattered += from neighbouring particles would race, and at
// 50k particles x 33 cells the serial loop is a few milliseconds (docs/theory.md).
void deposit_volume(const Grid& g, const KernelWeights& w, const double* radius, std::size_t n,
                    std::vector<double>& solid) {
  check_deposit(g, w, n, solid.size());
  const double inv_cell = 1.0 / g.cell_volume();
  for (std::size_t p = 0; p < n; ++p) {
    const double share = 4.0 / 3.0 * std::numbers::pi * radius[p] * radius[p] * radius[p] * inv_cell;
    for (std::size_t q = w.start[p]; q < w.start[p + 1]; ++q) solid[w.cell[q]] += w.weight[q] * share;
  }
}

void deposit_vector(const Grid& g, const KernelWeights& w, const double* f, std::size_t n,
                    std::array<std::vector<double>, 3>& out) {
  for (const auto& o : out) check_deposit(g, w, n, o.size());
  const double inv_cell = 1.0 / g.cell_volume();
  double* ox = out[0].data();
  double* oy = out[1].data();
  double* oz = out[2].data();
  for (std::size_t p = 0; p < n; ++p) {
    const double fx = f[3 * p] * inv_cell, fy = f[3 * p + 1] * inv_cell, fz = f[3 * p + 2] * inv_cell;
    for (std::size_t q = w.start[p]; q < w.start[p + 1]; ++q) {
      const long c = w.cell[q];
      const double wq = w.weight[q];
      ox[c] += wq * fx;
      oy[c] += wq * fy;
      oz[c] += wq * fz;
    }
  }
}

}  // namespace demvof::coupling
