#pragma once
// Fluid-particle drag laws of the unresolved CFD-DEM coupling: the drag on one sphere as
// a coefficient beta (kg/s) times the slip velocity (docs/theory.md, "Drag correlations").
// The pressure-gradient (buoyancy) and viscous-stress forces are not part of beta; the
// coupling applies them separately (Zhou et al. 2010, set II, CFDEMcoupling modelType A).
//
// Each law is one file in coupling/drag/ that defines a `const DragLaw` and one line in
// coupling/drag_laws.def that registers it. The registry gives the case schema its
// choices, the docs their list and the tests their parameter lists. A run resolves its
// law once; the hot loop calls one function pointer per particle.
#include <numbers>
#include <span>
#include <string>
#include <string_view>

namespace demvof::coupling {

/// Inputs of one particle: fluid density and dynamic viscosity at the particle (mixture
/// values across a free surface), diameter, slip speed |u_f - v_p| (>= 0), and the fluid
/// volume fraction eps around it (0 < eps <= 1). Preconditions, not checked (hot path):
/// rho_f > 0, mu_f > 0, diameter > 0, slip >= 0, 0 < eps <= 1.
struct DragInput {
  double rho_f;     ///< kg/m^3
  double mu_f;      ///< Pa s
  double diameter;  ///< m
  double slip;      ///< |u_f - v_p|, m/s, interstitial
  double eps;       ///< fluid volume fraction
};

/// The Reynolds number a correlation is written in: the single-particle
/// Re = rho |u-v| d / mu, or the superficial Re_s = eps rho |u-v| d / mu.
enum class DragReynolds { single_particle, superficial };

/// One drag law. `stokes_ratio(eps, re)` is f = beta / (3 pi mu d) at the law's Reynolds
/// number: finite and positive for 0 < eps <= 1 and every re >= 0 (the Re -> 0 limits
/// taken analytically, so slip = 0 needs no special case).
struct DragLaw {
  std::string_view name;       ///< the case's `coupling.drag` value
  std::string_view reference;  ///< the publication, for the docs and the run's header
  DragReynolds reynolds;
  double (*stokes_ratio)(double eps, double re);
};

/// Every registered law, in the order of coupling/drag_laws.def.
std::span<const DragLaw* const> drag_laws();

/// The law named `name`; throws std::invalid_argument naming the choices otherwise.
const DragLaw& find_drag_law(std::string_view name);

/// The registered names, "a, b, c".
std::string drag_law_names();

/// Particle Reynolds number the law's correlation is written in.
inline double drag_reynolds(const DragLaw& law, const DragInput& in) {
  const double re = in.rho_f * in.slip * in.diameter / in.mu_f;
  return law.reynolds == DragReynolds::single_particle ? re : in.eps * re;
}

/// Drag coefficient beta in kg/s of ONE sphere: the drag force on the particle is
/// F_d = beta (u_f - v_p), u_f the interstitial fluid velocity at the particle.
inline double drag_coefficient(const DragLaw& law, const DragInput& in) {
  return 3.0 * std::numbers::pi * in.mu_f * in.diameter * law.stokes_ratio(in.eps, drag_reynolds(law, in));
}

}  // namespace demvof::coupling
