#pragma once
// Realisability of a Reynolds-stress tensor (Schumann 1977; Lumley 1978): the normal
// stresses are non-negative, every off-diagonal stress obeys the Schwarz inequality
// R_ij^2 <= R_ii R_jj, and det R >= 0 - together: R is positive semi-definite. Where a
// tensor leaves that set (an explicit step can take it out), it is projected back: its
// eigenvalues are clipped at a small positive floor and rescaled so that the trace
// (2k) is kept, in its own principal axes.
#include <array>

namespace demvof {

/// Components in the order xx, yy, zz, xy, xz, yz.
using SymmetricTensor = std::array<double, 6>;

/// Whether R satisfies all three conditions (floor: the smallest normal stress allowed).
bool is_realizable(const SymmetricTensor& R, double floor = 0.0);
/// Project R onto the realisable set if needed; returns true when it acted. The trace
/// is kept when it is positive; otherwise R becomes isotropic at `floor`.
bool make_realizable(SymmetricTensor& R, double floor);

}  // namespace demvof
