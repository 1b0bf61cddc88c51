// Divided model: the sphere cut into sub-volumes on an s x s x s lattice over its
// bounding cube, each sub-volume to the cell that contains its lattice point.
#include <algorithm>
#include <array>
#include <memory>
#include <stdexcept>
#include <string>

#include "coupling/porosity/kernel_domain.hpp"
#include "coupling/porosity_kernel.hpp"

namespace demvof::coupling::porosity {

namespace {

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

int visit_divided(const Domain& D, const CellPoint& p, double rc, const KernelOptions& o, const void* tables,
                  ShareSink& emit) {
  const int s = o.divided_points;
  const LatticeRows& rows = *static_cast<const LatticeRows*>(tables);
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

void check_points(const KernelOptions& o) {
  if (o.divided_points < 1 || o.divided_points > kMaxDividedPoints)
    throw std::invalid_argument("divided kernel: divided_points must be in [1, " + std::to_string(kMaxDividedPoints) +
                                "], got " + std::to_string(o.divided_points));
}

}  // namespace

extern const PorosityKernel divided{
    .name = "divided",
    .summary = "the sphere cut into s^3 lattice sub-volumes, each to the cell that contains it",
    .check = check_points,
    .prepare = [](const KernelOptions& o) -> std::shared_ptr<const void> {
      return std::make_shared<const LatticeRows>(o.divided_points);
    },
    .visit = visit_divided,
    .spread_squared = [](const KernelOptions&, double radius) { return radius * radius; }};

}  // namespace demvof::coupling::porosity
