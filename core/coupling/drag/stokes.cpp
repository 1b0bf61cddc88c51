// Stokes drag, beta = 3 pi mu d: the creeping-flow limit of one sphere.
#include "coupling/drag_law.hpp"

namespace demvof::coupling::drag {

extern const DragLaw stokes{.name = "stokes",
                            .reference = "Stokes (1851)",
                            .reynolds = DragReynolds::single_particle,
                            .stokes_ratio = [](double, double) { return 1.0; }};

}  // namespace demvof::coupling::drag
