#include "coupling/porosity/kernel_domain.hpp"

#include <stdexcept>
#include <string>

#include "coupling/porosity_kernel.hpp"

namespace demvof::coupling::porosity {

void check_positive_reach(const char* kernel, const KernelOptions& o) {
  if (!(o.a > 0.0 && std::isfinite(o.a)))
    throw std::invalid_argument(std::string(kernel) + " kernel: a must be positive, got " + std::to_string(o.a));
}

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

// With no fluid cell in reach the containing cell keeps the share, so the volume is still
// conserved (a centre that deep in a wall is a DEM fault).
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

}  // namespace demvof::coupling::porosity
