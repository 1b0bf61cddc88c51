// Di Felice (1994): F = (1/2) Cd rho (pi d^2/4) eps^2 |u-v| (u-v) eps^-chi with
// Cd = (0.63 + 4.8/sqrt(Re_s))^2; Cd Re_s = (0.63 sqrt(Re_s) + 4.8)^2 and
// eps rho |u-v| = Re_s mu / d give f = (Cd Re_s / 24) eps^(1 - chi).
#include <cmath>

#include "coupling/drag_law.hpp"

namespace demvof::coupling::drag {

namespace {

/// Di Felice's exponent chi(Re); log10 Re -> -inf as Re -> 0, where chi -> 3.7 exactly
/// (taken directly, so that Re = 0 raises no floating-point exception).
double di_felice_exponent(double re_s) {
  if (!(re_s > 0.0)) return 3.7;
  const double a = 1.5 - std::log10(re_s);
  return 3.7 - 0.65 * std::exp(-0.5 * a * a);
}

double di_felice_factor(double eps, double re_s) {
  const double s = 0.63 * std::sqrt(re_s) + 4.8;
  return s * s / 24.0 * std::pow(eps, 1.0 - di_felice_exponent(re_s));
}

}  // namespace

extern const DragLaw di_felice{.name = "di_felice",
                               .reference = "Di Felice (1994)",
                               .reynolds = DragReynolds::superficial,
                               .stokes_ratio = di_felice_factor};

}  // namespace demvof::coupling::drag
