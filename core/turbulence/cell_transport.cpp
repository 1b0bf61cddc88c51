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
  if (!WithValues && in.gamma_cross[0]) {
    // the cross terms add no weight to the cell itself, but their neighbour weights
    // (|Gamma_dl| / (4 h^2) on each of 8 values per pair) count towards the step bound
    // (the update ignores the rate, so only stable_rate pays for it)
    for (int d = 0; d < 3; ++d)
      for (int l = 0; l < 3; ++l)
        if (l != d) rate += 2.0 * std::abs(in.gamma_cross[static_cast<std::size_t>(cross_index(d, l))][c]) * ih2;
  }
  return rate;
}

// dphi/dx_l at cell c: central where both l-faces pass, one-sided where one does.
inline double tangential_derivative(const TransportInputs& in, long c, int l, const double* phi) {
  const long sl = in.grid->stride(l);
  const std::uint8_t* pass = in.walls->passable[static_cast<std::size_t>(l)].data();
  const bool lo = pass[c] != 0, hi = pass[c + sl] != 0;
  const double ih = 1.0 / in.grid->h();
  if (lo && hi) return 0.5 * (phi[c + sl] - phi[c - sl]) * ih;
  if (hi) return (phi[c + sl] - phi[c]) * ih;
  if (lo) return (phi[c] - phi[c - sl]) * ih;
  return 0.0;
}

// d/dx_d (Gamma_dl dphi/dx_l), l != d, at cell c: the fluxes through its two d-faces,
// from the cells' derivatives dphi/dx_l (grad[l]).
inline double cross_divergence(const TransportInputs& in, long c, const std::array<std::vector<double>, 3>& grad) {
  const Grid& g = *in.grid;
  const double ih = 1.0 / g.h();
  double div = 0.0;
  for (int d = 0; d < 3; ++d) {
    const long sd = g.stride(d);
    const std::uint8_t* pass = in.walls->passable[static_cast<std::size_t>(d)].data();
    for (int l = 0; l < 3; ++l) {
      if (l == d) continue;
      const double* gx = in.gamma_cross[static_cast<std::size_t>(cross_index(d, l))];
      const double* dl = grad[static_cast<std::size_t>(l)].data();
      if (pass[c]) div -= 0.25 * (gx[c] + gx[c - sd]) * (dl[c] + dl[c - sd]) * ih;
      if (pass[c + sd]) div += 0.25 * (gx[c] + gx[c + sd]) * (dl[c] + dl[c + sd]) * ih;
    }
  }
  return div;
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
  const bool cross = in.gamma_cross[0] != nullptr;
  if (cross) {
    // every cell's tangential derivatives once, ghosts included (a face next to a
    // periodic side reads the one across it); cells without fluid get zero
    auto& grad = *in.cross_work;
    const long n = static_cast<long>(g.padded_size());
    const long lo = g.stride(2), hi = n - g.stride(2);  // one ghost layer of slack for the +-stride reads
    for (int l = 0; l < 3; ++l) {
      auto& dl = grad[static_cast<std::size_t>(l)];
      if (dl.size() != g.padded_size()) dl.assign(g.padded_size(), 0.0);
      double* out_l = dl.data();
#pragma omp parallel for
      for (long c = lo; c < hi; ++c) out_l[c] = fluid[c] ? tangential_derivative(in, c, l, p) : 0.0;
    }
  }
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
        if (cross) flux += cross_divergence(in, c, *in.cross_work);
        o[c] = p[c] + dt * flux;
      }
}

}  // namespace demvof
