#pragma once
// Cells the pressure projection cannot reach: every one of their six faces is closed, by a
// wall (open fraction at most 1/2) or by a turning blade's forcing, which sets the face's
// velocity to the blade's. Their fluid moves only as those faces make it.
#include <vector>

#include "grid/grid.hpp"

namespace demvof {

/// The face fields that close a face: open fractions per direction and, when an impeller
/// turns, its forcing marks (null otherwise).
struct ClosedFaces {
  const double* open[3] = {nullptr, nullptr, nullptr};
  const double* blade[3] = {nullptr, nullptr, nullptr};
};

/// Whether every face of cell c is closed; `by_blade`: at least one by a blade.
inline bool cell_sealed(const Grid& g, const ClosedFaces& f, long c, bool& by_blade) {
  by_blade = false;
  for (int d = 0; d < 3; ++d) {
    const long sd = g.stride(d);
    for (const long face : {c, c + sd}) {
      const bool blade = f.blade[d] && f.blade[d][face] > 0.5;
      if (!blade && f.open[d][face] > 0.5) return false;
      by_blade = by_blade || blade;
    }
  }
  return true;
}

/// A cell sealed by a turning blade keeps the porosity it had at the step's start: its
/// faces carry the blade's rigid motion, whose divergence is zero, so a change of eps
/// there (particles moving through the cell, beside the thin real blade) would squeeze
/// its liquid (alpha > 1) or open a void (alpha < 1), and the blade would release both
/// into the flow as heavy liquid and bubbles. Returns the cells held; ghosts untouched.
long hold_porosity_in_blade_cells(const Grid& g, const ClosedFaces& f, const std::vector<double>& eps_old,
                                  std::vector<double>& eps);

struct State;
/// The open fractions of the two-phase flow's faces and, with a turning impeller, its
/// forcing marks, as the state holds them.
ClosedFaces closed_faces_of(const State& state);

}  // namespace demvof
