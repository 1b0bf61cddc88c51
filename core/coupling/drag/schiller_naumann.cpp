// Schiller & Naumann (1933): one sphere in an unbounded fluid, no hindrance by neighbours.
#include <cmath>

#include "coupling/drag/single_sphere.hpp"
#include "coupling/drag_law.hpp"

namespace demvof::coupling::drag {

double schiller_naumann_factor(double re) {
  if (re < 1000.0) return 1.0 + 0.15 * std::pow(re, 0.687);
  return 0.44 * re / 24.0;
}

extern const DragLaw schiller_naumann{.name = "schiller_naumann",
                                      .reference = "Schiller & Naumann (1933)",
                                      .reynolds = DragReynolds::single_particle,
                                      .stokes_ratio = [](double, double re) { return schiller_naumann_factor(re); }};

}  // namespace demvof::coupling::drag
