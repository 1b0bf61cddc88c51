#pragma once
// Names, floors and cell loops shared by the turbulence module and its closures.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grid/grid.hpp"

namespace demvof::turbulence {

inline constexpr const char* kK = "turbulent_kinetic_energy";
inline constexpr const char* kEps = "turbulent_dissipation";
inline constexpr const char* kNut = "turbulent_viscosity";
inline constexpr double kKFloor = 1e-14;    // m^2/s^2: "no turbulence"
inline constexpr double kEpsFloor = 1e-14;  // m^2/s^3
// (i, j) of the six stress components xx yy zz xy xz yz
inline constexpr int kI[6] = {0, 1, 2, 0, 0, 1}, kJ[6] = {0, 1, 2, 1, 2, 2};

/// "reynolds_stress_xx", ... (xx yy zz xy xz yz)
const char* stress_name(int component);

/// Copy the ghosts of periodic axes from the cells they wrap, ghosts of the other axes
/// included (so the values set beyond a wall reach the corner ghosts an edge mean reads).
void wrap_periodic(const Grid& g, std::vector<double>& f);

template <class F>
void for_cells(const Grid& g, F&& f) {
#pragma omp parallel for collapse(2)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) f(g.index(i, j, k));
}

/// The strain rate S = (G + G^T) / 2 at c from the gradient G (3 i + j).
inline void strain(const std::array<std::vector<double>, 9>& G, long c, double S[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) S[i][j] = 0.5 * (G[static_cast<std::size_t>(3 * i + j)][static_cast<std::size_t>(c)] + G[static_cast<std::size_t>(3 * j + i)][static_cast<std::size_t>(c)]);
}
inline double contract(const double A[3][3], const double B[3][3]) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += A[i][j] * B[i][j];
  return s;
}

/// The eddy viscosity of every fluid cell, nut = model(c, u, S, S:S, limited), capped at
/// max_ratio nu; zero outside the fluid. Counts the caps and the model's own limits.
template <class Model>
void fill_eddy_viscosity(const Grid& g, const std::vector<std::uint8_t>& fluid, const std::vector<double>& nu, double max_ratio,
                         const std::array<std::vector<double>, 9>& grad, std::vector<double>& nut, long& capped_out,
                         long& limited_out, Model&& model) {
  long capped = 0, limited = 0;
#pragma omp parallel for collapse(2) reduction(+ : capped, limited)
  for (int kk = 0; kk < g.nz(); ++kk)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, kk);
        const std::size_t u = static_cast<std::size_t>(c);
        if (!fluid[u]) {
          nut[u] = 0.0;
          continue;
        }
        double S[3][3];
        strain(grad, c, S);
        const double ss = contract(S, S);
        bool limit = false;
        double value = model(c, u, S, ss, limit);
        limited += limit;
        const double cap = max_ratio * nu[u];
        if (value > cap) value = cap, ++capped;
        nut[u] = value;
      }
  capped_out += capped;
  limited_out += limited;
}

}  // namespace demvof::turbulence
