#include "fluid/fluid_diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fluid/two_phase_flow.hpp"

namespace demvof {

namespace {
constexpr double kPi = 3.14159265358979323846;
bool wants(const std::vector<std::string>& r, const char* what) { return std::find(r.begin(), r.end(), what) != r.end(); }
}  // namespace

double contour_length_2d(const Grid& g, const std::vector<double>& alpha) {
  // Marching squares on the alpha = 1/2 contour of the cell-centre values (x-z plane,
  // j = 0): a closed polygon through the cells' centres (+0.4 % on a circle of 10 cells
  // radius). Summing PLIC segments instead loses 3.3 % there, because a straight segment cannot follow the
  // interface in the cells where it runs tangent to a grid line.
  double len = 0.0;
  const double h = g.h();
  for (int k = 0; k + 1 < g.nz(); ++k)
    for (int i = 0; i + 1 < g.nx(); ++i) {
      const double v[4] = {alpha[g.index(i, 0, k)] - 0.5, alpha[g.index(i + 1, 0, k)] - 0.5,
                           alpha[g.index(i + 1, 0, k + 1)] - 0.5, alpha[g.index(i, 0, k + 1)] - 0.5};
      const double px[4] = {0, 1, 1, 0}, pz[4] = {0, 0, 1, 1};
      double cx[4], cz[4];
      int n = 0;
      for (int e = 0; e < 4; ++e) {
        const int a = e, b = (e + 1) % 4;
        if ((v[a] < 0.0) != (v[b] < 0.0)) {
          const double t = v[a] / (v[a] - v[b]);
          cx[n] = px[a] + t * (px[b] - px[a]);
          cz[n] = pz[a] + t * (pz[b] - pz[a]);
          ++n;
        }
      }
      if (n == 2) len += std::hypot(cx[1] - cx[0], cz[1] - cz[0]);
      if (n == 4) {
        // saddle: pair the crossings so the segments do not cross (by the centre value)
        const double centre = 0.25 * (v[0] + v[1] + v[2] + v[3]);
        const bool pair01 = (centre < 0.0) == (v[0] < 0.0);
        if (pair01)
          len += std::hypot(cx[1] - cx[0], cz[1] - cz[0]) + std::hypot(cx[3] - cx[2], cz[3] - cz[2]);
        else
          len += std::hypot(cx[3] - cx[0], cz[3] - cz[0]) + std::hypot(cx[2] - cx[1], cz[2] - cz[1]);
      }
    }
  return len * h;
}

double surface_height(const Grid& g, const std::vector<double>& alpha, int i, int j, bool& wet) {
  // the top of the highest cell at least half full, plus the liquid of the cell above:
  // a sub-cell height for a surface that crosses the column once near there
  int top = -1;
  for (int k = g.nz() - 1; k >= 0; --k)
    if (alpha[static_cast<std::size_t>(g.index(i, j, k))] >= 0.5) {
      top = k;
      break;
    }
  wet = top >= 0;
  if (!wet) return 0.0;
  const double a_top = alpha[static_cast<std::size_t>(g.index(i, j, top))];
  const double a_up = top + 1 < g.nz() ? std::clamp(alpha[static_cast<std::size_t>(g.index(i, j, top + 1))], 0.0, 1.0) : 0.0;
  return g.origin()[2] + (top + std::min(a_top, 1.0) + a_up) * g.h();
}

double vortex_depth(const Grid& g, const std::vector<double>& alpha) {
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
#pragma omp parallel for collapse(2) reduction(min : zmin) reduction(max : zmax)
  for (int j = 0; j < g.ny(); ++j)
    for (int i = 0; i < g.nx(); ++i) {
      bool wet = false;
      const double z = surface_height(g, alpha, i, j, wet);
      if (!wet) continue;  // no liquid (outside a vessel, or a dry column)
      zmin = std::min(zmin, z);
      zmax = std::max(zmax, z);
    }
  return zmax >= zmin ? zmax - zmin : 0.0;
}

namespace {

// The level, the largest speeds and where they are, the kinetic energy and the vortex
// depth, reported for every case; returns the level.
double add_flow_summary(const FluidDiagnosticsInput& in, Diagnostics& out) {
  const State& s = *in.state;
  const Grid& g = s.grid;
  const FluidProperties& pr = *in.props;
  const auto& alpha = s.fields.get("alpha");
  const double dv = g.cell_volume();
  const double* u[3] = {s.fields.get("u_x").data(), s.fields.get("u_y").data(), s.fields.get("u_z").data()};

  // level: column integral of alpha (not eps alpha) over the cross-section, so liquid
  // displaced by a porous body shows as a rise
  double sum_alpha = 0.0, ke = 0.0, umax = 0.0;
#pragma omp parallel for collapse(2) reduction(+ : sum_alpha, ke) reduction(max : umax)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        sum_alpha += alpha[c];
        for (int d = 0; d < 3; ++d) {
          const long sd = g.stride(d);
          const double rho_f = 0.5 * (pr.rho(alpha[c - sd]) + pr.rho(alpha[c]));
          ke += 0.5 * rho_f * u[d][c] * u[d][c] * dv;
          umax = std::max(umax, std::abs(u[d][c]));
        }
      }
  // where the largest speed is: the face's alpha (the mean of its two cells), and the
  // largest speed on faces that are mostly liquid
  double a_at_max = 0.0, ul_max = 0.0;
#pragma omp parallel for collapse(2) reduction(max : a_at_max, ul_max)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        for (int d = 0; d < 3; ++d) {
          const double a_f = 0.5 * (std::clamp(alpha[c - g.stride(d)], 0.0, 1.0) + std::clamp(alpha[c], 0.0, 1.0));
          const double speed = std::abs(u[d][c]);
          if (speed == umax) a_at_max = std::max(a_at_max, a_f);
          if (a_f >= 0.5) ul_max = std::max(ul_max, speed);
        }
      }
  const double area = g.extent()[0] * g.extent()[1];
  const double level = g.origin()[2] + sum_alpha * dv / area;
  out.emplace_back("level", level);
  out.emplace_back("max_velocity", umax);
  out.emplace_back("max_liquid_velocity", ul_max);
  out.emplace_back("max_velocity_alpha", a_at_max);
  out.emplace_back("kinetic_energy", ke);
  out.emplace_back("surface_height_range", vortex_depth(g, alpha));
  return level;
}

void add_surge_front(const FluidDiagnosticsInput& in, Diagnostics& out) {
  const State& s = *in.state;
  const Grid& g = s.grid;
  const auto& alpha = s.fields.get("alpha");
  const double h = g.h();
  // Surge front on the floor, defined as the interFoam peer does: in the bottom cell
  // layer at mid-width, the alpha = 1/2 crossing interpolated linearly beyond the last
  // cell centre with alpha > 1/2, measured from the low-x wall.
  const int j = g.ny() / 2;
  int last = -1;
  for (int i = 0; i < g.nx(); ++i)
    if (alpha[g.index(i, j, 0)] > 0.5) last = i;
  double front = 0.0;
  if (last >= 0) {
    front = (last + 0.5) * h;
    if (last + 1 < g.nx()) {
      const double a0 = alpha[g.index(last, j, 0)], a1 = alpha[g.index(last + 1, j, 0)];
      front += h * (a0 - 0.5) / (a0 - a1);
    }
  }
  out.emplace_back("front_x", front);
}

void add_bubble(const FluidDiagnosticsInput& in, Diagnostics& out) {
  const State& s = *in.state;
  const Grid& g = s.grid;
  const auto& alpha = s.fields.get("alpha");
  const double h = g.h();
  const double* u[3] = {s.fields.get("u_x").data(), s.fields.get("u_y").data(), s.fields.get("u_z").data()};
  double vg = 0.0, zg = 0.0, wg = 0.0, perimeter = 0.0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        const double gas = 1.0 - alpha[c];
        vg += gas;
        zg += gas * g.cell_centre(i, j, k)[2];
        wg += gas * 0.5 * (u[2][c] + u[2][c + g.stride(2)]);
      }
  if (g.ny() == 1) perimeter = contour_length_2d(g, alpha);
  out.emplace_back("centroid_height", vg > 0 ? zg / vg : 0.0);
  out.emplace_back("rise_velocity", vg > 0 ? wg / vg : 0.0);
  if (g.ny() == 1 && perimeter > 0.0) {
    const double gas_area = vg * h * h;
    out.emplace_back("circularity", 2.0 * std::sqrt(kPi * gas_area) / perimeter);
  }
}

void add_drop(const FluidDiagnosticsInput& in, Diagnostics& out) {
  const State& s = *in.state;
  const Grid& g = s.grid;
  const auto& alpha = s.fields.get("alpha");
  // Laplace jump: mean pressure of the cells whose 3x3x3 block is all liquid minus the
  // mean of those whose block is all gas (the interface band excluded)
  const auto& pf = s.fields.get("pressure");
  double pin = 0, nin = 0, pout = 0, nout = 0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        double lo = 1.0, hi = 0.0;
        for (int c = -1; c <= 1; ++c)
          for (int b = -1; b <= 1; ++b)
            for (int a = -1; a <= 1; ++a) {
              const double v = alpha[g.index(i + a, j + b, k + c)];
              lo = std::min(lo, v), hi = std::max(hi, v);
            }
        if (lo >= 1.0 - 1e-12) pin += pf[g.index(i, j, k)], nin += 1;
        if (hi <= 1e-12) pout += pf[g.index(i, j, k)], nout += 1;
      }
  if (nin > 0 && nout > 0) out.emplace_back("pressure_jump", pin / nin - pout / nout);
}

void add_hydrostatic_error(const FluidDiagnosticsInput& in, double level, Diagnostics& out) {
  const State& s = *in.state;
  const Grid& g = s.grid;
  const FluidProperties& pr = *in.props;
  const double h = g.h();
  // largest relative deviation from p = rho_l g (H - z) + rho_g g (top - H) in the
  // liquid below the interface cells, H = the level
  const auto& pf = s.fields.get("pressure");
  const double gz = in.gravity, H = level, top = g.origin()[2] + g.extent()[2];
  double worst = 0.0;
  for (int k = 0; k < g.nz(); ++k) {
    const double z = g.cell_centre(0, 0, k)[2];
    if (z > H - h) continue;
    const double exact = pr.rho_liquid * gz * (H - z) + pr.rho_gas * gz * (top - H);
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) worst = std::max(worst, std::abs(pf[g.index(i, j, k)] - exact) / exact);
  }
  out.emplace_back("hydrostatic_pressure_error", worst);
}

void add_wave_amplitude(const FluidDiagnosticsInput& in, Diagnostics& out) {
  const State& s = *in.state;
  const Grid& g = s.grid;
  const auto& alpha = s.fields.get("alpha");
  const double h = g.h();
  // first cosine mode of the column height along x; the column height is the cell
  // average of the surface height, whose mode is damped by sinc(k h / 2)
  const double L = g.extent()[0], k = 2.0 * kPi / L;
  std::vector<double> H(static_cast<std::size_t>(g.nx()), 0.0);
  double mean = 0.0;
  for (int i = 0; i < g.nx(); ++i) {
    double col = 0.0;
    for (int kk = 0; kk < g.nz(); ++kk)
      for (int j = 0; j < g.ny(); ++j) col += alpha[g.index(i, j, kk)];
    H[static_cast<std::size_t>(i)] = col * h / g.ny();
    mean += H[static_cast<std::size_t>(i)] / g.nx();
  }
  double a = 0.0;
  for (int i = 0; i < g.nx(); ++i) a += (H[static_cast<std::size_t>(i)] - mean) * std::cos(k * (g.origin()[0] + (i + 0.5) * h - g.origin()[0]));
  a *= 2.0 / g.nx();
  const double x = 0.5 * k * h;
  out.emplace_back("amplitude", a / (std::sin(x) / x));
}

}  // namespace

void add_fluid_diagnostics(const FluidDiagnosticsInput& in, Diagnostics& out) {
  const double level = add_flow_summary(in, out);
  if (wants(in.report, "front_x")) add_surge_front(in, out);
  if (wants(in.report, "bubble")) add_bubble(in, out);
  if (wants(in.report, "drop")) add_drop(in, out);
  if (wants(in.report, "hydrostatic")) add_hydrostatic_error(in, level, out);
  if (wants(in.report, "wave")) add_wave_amplitude(in, out);
}

}  // namespace demvof
