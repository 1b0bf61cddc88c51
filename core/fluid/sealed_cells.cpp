#include "fluid/sealed_cells.hpp"

#include "fluid/two_phase_flow.hpp"
#include "solver/state.hpp"

namespace demvof {

long hold_porosity_in_blade_cells(const Grid& g, const ClosedFaces& f, const std::vector<double>& eps_old,
                                  std::vector<double>& eps) {
  long held = 0;
#pragma omp parallel for collapse(2) reduction(+ : held)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        bool by_blade = false;
        if (!cell_sealed(g, f, c, by_blade) || !by_blade) continue;
        eps[static_cast<std::size_t>(c)] = eps_old[static_cast<std::size_t>(c)];
        ++held;
      }
  return held;
}

ClosedFaces closed_faces_of(const State& state) {
  ClosedFaces f;
  const bool blades = state.fields.has(impeller_face_name(0));
  for (int d = 0; d < 3; ++d) {
    f.open[d] = state.fields.get(TwoPhaseFlow::open_fraction_name(d)).data();
    if (blades) f.blade[d] = state.fields.get(impeller_face_name(d)).data();
  }
  return f;
}

}  // namespace demvof
