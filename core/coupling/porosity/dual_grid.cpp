// Paper eq 16: every cell whose centre lies within a R of the particle centre, weight 1
// each (the "porous sphere" of Jing et al. 2016, a = 4), so that a particle crossing a
// face changes each cell by a small step only.
//
// Smooth shape (coupling.kernel_shape = "smooth"): weight (1 - d^2 / (a R)^2)^2 instead of
// 1, so that a cell's share goes to zero as its centre leaves the ball. The uniform
// weights jump when the set of cells changes (a particle of 2 mm on 4 mm cells moves a
// quarter of its volume at once), and that jump divided by the fluid step is a divergence
// source that does not shrink with the step: a step of a thousandth of the usual one drove
// the fluid beside a moving bed to ten times the impeller tip speed.
#include <algorithm>
#include <cmath>

#include "coupling/porosity/kernel_domain.hpp"
#include "coupling/porosity_kernel.hpp"

namespace demvof::coupling::porosity {

namespace {

int visit_dual_grid(const Domain& D, const CellPoint& p, double rc, const KernelOptions& o, const void*,
                    ShareSink& emit) {
  if (!o.smooth) return visit_ball(D, p, o.a * rc, [](double) { return 1.0; }, emit);
  // a ball of at least one cell, so that every position has cell centres well inside it
  // (a position with none would put the whole sphere into the nearest cell at once)
  const double reach = std::max(o.a * rc, 1.0), r2 = reach * reach;
  return visit_ball(D, p, reach,
                    [r2](double d2) {
                      const double q = 1.0 - d2 / r2;
                      return q > 0.0 ? q * q : -1.0;  // on the ball's edge: no share
                    },
                    emit);
}

}  // namespace

extern const PorosityKernel dual_grid{
    .name = "dual_grid",
    .summary = "spread over the cells whose centres lie within a R (paper eq 16), equal or smooth shares",
    .check = [](const KernelOptions& o) { check_positive_reach("dual_grid", o); },
    .prepare = nullptr,
    .visit = visit_dual_grid,
    .spread_squared = [](const KernelOptions& o, double radius) { return o.a * o.a * radius * radius; }};

}  // namespace demvof::coupling::porosity
