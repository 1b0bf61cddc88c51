#include "turbulence/cell_transport.hpp"

#include <algorithm>
#include <cmath>

namespace demvof {

namespace {
// The update's coefficients of cell c: sum of the neighbour weights (1/s), and the
// weighted sum of the neighbour values when phi is given.
template <bool WithValues>
inline double cell_rate(const TransportInputs& in, long c, const double* phi, double& flux) {
  const Grid& g = *in.grid;
  const double ih = 1.0 / g.h(), ih2 = ih * ih;
  double rate = 0.0;
  flux = 0.0;
  for (int d = 0; d < 3; ++d) {
    const long sd = g.stride(d);
    const std::uint8_t* pass = in.walls->passable[static_cast<std::size_t>(d)].data();
    const double* u = in.u[static_cast<std::size_t>(d)];
    const double* gm = in.gamma[static_cast<std::size_t>(d)];
    // low face: inflow when u > 0
    if (pass[c]) {
      const double w = std::max(u[c], 0.0) * ih + 0.5 * (gm[c] + gm[c - sd]) * ih2;
      rate += w;
      if constexpr (WithValues) flux += w * (phi[c - sd] - phi[c]);
    }
    // high face: inflow when u < 0
    if (pass[c + sd]) {
      const double w = std::max(-u[c + sd], 0.0) * ih + 0.5 * (gm[c] + gm[c + sd]) * ih2;
      rate += w;
      if constexpr (WithValues) flux += w * (phi[c + sd] - phi[c]);
    }
  }
  return rate;
}
}  // namespace

double stable_rate(const TransportInputs& in) {
  const Grid& g = *in.grid;
  const std::uint8_t* fluid = in.walls->fluid.data();
  double m = 0.0;
#pragma omp parallel for collapse(2) reduction(max : m)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        if (!fluid[c]) continue;
        double unused;
        m = std::max(m, cell_rate<false>(in, c, nullptr, unused));
      }
  return m;
}

void transport_cells(const TransportInputs& in, const std::vector<double>& phi, double dt, std::vector<double>& out) {
  const Grid& g = *in.grid;
  const std::uint8_t* fluid = in.walls->fluid.data();
  const double* p = phi.data();
  double* o = out.data();
#pragma omp parallel for collapse(2)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        if (!fluid[c]) {
          o[c] = p[c];
          continue;
        }
        double flux;
        cell_rate<true>(in, c, p, flux);
        o[c] = p[c] + dt * flux;
      }
}

}  // namespace demvof
