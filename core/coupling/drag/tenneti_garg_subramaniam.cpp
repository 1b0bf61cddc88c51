// Tenneti, Garg & Subramaniam (2011), Int. J. Multiphase Flow 37, 1072-1092: a fit to
// particle-resolved DNS of flow past fixed random arrays of monodisperse spheres,
// 0.1 <= phi <= 0.5 and 0.01 <= Re_m <= 300 (phi = 1 - eps the solid fraction, Re_m the
// superficial Reynolds number). Their normalised total force (eq. 9 there) is
//   F = F_isol(Re_m) / eps^3 + F_phi(phi) + F_phi,Re(phi, Re_m),
//   F_isol   = 1 + 0.15 Re_m^0.687,
//   F_phi    = 5.81 phi / eps^3 + 0.48 phi^(1/3) / eps^4,
//   F_phi,Re = phi^3 Re_m (0.95 + 0.61 phi^3 / eps^2),
// the force on a sphere divided by 3 pi mu d U_s, U_s = eps |u-v| the superficial slip.
// It includes the mean pressure gradient's share, F_total = F_drag / eps; the coupling
// applies the pressure gradient itself, so the drag is eps F 3 pi mu d U_s and
//   f = beta / (3 pi mu d) = eps^2 F
//     = (F_isol + 5.81 phi) / eps + 0.48 phi^(1/3) / eps^2 + eps^2 phi^3 Re_m (0.95 + 0.61 phi^3 / eps^2).
// This is the normalisation of Beetstra et al. (2007) in beetstra.cpp. F_isol is taken as
// Schiller-Naumann with its Newton branch above Re = 1000, so at eps = 1 the law is the
// single-sphere law exactly.
#include <cmath>

#include "coupling/drag/single_sphere.hpp"
#include "coupling/drag_law.hpp"

namespace demvof::coupling::drag {

namespace {

double tgs_factor(double eps, double re_m) {
  const double phi = 1.0 - eps;
  const double phi3 = phi * phi * phi;
  const double isolated_and_stokes = (schiller_naumann_factor(re_m) + 5.81 * phi) / eps;
  const double crowding = 0.48 * std::cbrt(phi) / (eps * eps);
  const double inertial = phi3 * re_m * (0.95 * eps * eps + 0.61 * phi3);
  return isolated_and_stokes + crowding + inertial;
}

}  // namespace

extern const DragLaw tenneti_garg_subramaniam{.name = "tenneti_garg_subramaniam",
                                              .reference = "Tenneti, Garg & Subramaniam (2011)",
                                              .reynolds = DragReynolds::superficial,
                                              .stokes_ratio = tgs_factor};

}  // namespace demvof::coupling::drag
