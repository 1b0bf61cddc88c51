// Gidaspow (1994): Ergun's packed-bed law below eps = 0.8, Wen & Yu's above.
#include <cmath>

#include "coupling/drag/single_sphere.hpp"
#include "coupling/drag_law.hpp"

namespace demvof::coupling::drag {

namespace {

/// Gidaspow (1994) switches from Ergun to Wen & Yu at this fluid fraction.
constexpr double kGidaspowSwitch = 0.8;

/// Ergun, per particle: K V_p / (1 - eps) with
/// K = 150 (1-eps)^2 mu / (eps d^2) + 1.75 (1-eps) rho |u-v| / d; the (1 - eps) cancels
/// analytically, so f = (150 (1-eps) + 1.75 Re_s) / (18 eps) is finite up to eps = 1.
double ergun_factor(double eps, double re_s) { return (150.0 * (1.0 - eps) + 1.75 * re_s) / (18.0 * eps); }

/// Wen & Yu, per particle: K = (3/4) Cd eps (1-eps) rho |u-v| / d eps^-2.65 with the
/// Schiller-Naumann Cd at Re_s; the (1 - eps) cancels, f = (Cd Re_s / 24) eps^-2.65.
/// At eps = 1 this is Schiller-Naumann exactly: the single-particle limit needs no cut-off.
double wen_yu_factor(double eps, double re_s) { return schiller_naumann_factor(re_s) * std::pow(eps, -2.65); }

double gidaspow_factor(double eps, double re_s) {
  return eps < kGidaspowSwitch ? ergun_factor(eps, re_s) : wen_yu_factor(eps, re_s);
}

}  // namespace

extern const DragLaw gidaspow{.name = "gidaspow",
                              .reference = "Gidaspow (1994): Ergun (1952) and Wen & Yu (1966)",
                              .reynolds = DragReynolds::superficial,
                              .stokes_ratio = gidaspow_factor};

}  // namespace demvof::coupling::drag
