// Beetstra, van der Hoef & Kuipers (2007): lattice-Boltzmann simulations of random arrays
// of monodisperse spheres.
#include <cmath>

#include "coupling/drag_law.hpp"

namespace demvof::coupling::drag {

namespace {

/// The normalised drag F_B(eps, Re_s), with the particle fraction phi = 1 - eps:
///   F_B = 10 phi/eps^2 + eps^2 (1 + 1.5 sqrt(phi))
///       + 0.413 Re/(24 eps^2) (1/eps + 3 eps phi + 8.4 Re^-0.343) / (1 + 10^(3 phi) Re^-p),
/// p = (1 + 4 phi)/2. The inertial term is multiplied above and below by Re^p so that
/// every power of Re is positive: it is then exactly 0 at Re = 0, with no inf/inf.
double beetstra_force(double eps, double re_s) {
  const double phi = 1.0 - eps;
  const double viscous = 10.0 * phi / (eps * eps) + eps * eps * (1.0 + 1.5 * std::sqrt(phi));
  const double p = 0.5 * (1.0 + 4.0 * phi);
  const double re_p = std::pow(re_s, p);
  const double num = re_s * re_p * (1.0 / eps + 3.0 * eps * phi) + 8.4 * std::pow(re_s, 1.0 - 0.343 + p);
  const double den = re_p + std::pow(10.0, 3.0 * phi);
  return viscous + 0.413 / (24.0 * eps * eps) * num / den;
}

}  // namespace

// F = 3 pi mu d U_s F_B with the superficial slip U_s = eps |u-v|
extern const DragLaw beetstra{.name = "beetstra",
                              .reference = "Beetstra, van der Hoef & Kuipers (2007)",
                              .reynolds = DragReynolds::superficial,
                              .stokes_ratio = [](double eps, double re_s) { return eps * beetstra_force(eps, re_s); }};

}  // namespace demvof::coupling::drag
