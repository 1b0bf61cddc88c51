// A Gaussian spread of the particle over the cells around it, the filter of
// Capecelatro & Desjardins (2013, J. Comput. Phys. 238, 1-31) and of the diffusion-based
// averaging of Sun & Xiao (2015): weight exp(-d^2 / (2 sigma^2)) of the distance d of the
// cell centre, sigma = a R / 3, over the cells within the truncation radius a R. The
// Gaussian is shifted down by its value there, exp(-9/2), so that a cell's share goes
// to zero as its centre leaves the support: the porosity is continuous in the particle
// positions (a plain truncation would jump by 1.1 % of the peak). The filter width is
// tied to the particle, as in the dual grid (coupling.kernel_radius, a = 4: sigma = 4/3 R);
// a support of less than one cell is widened to one cell, as for the smooth ball.
#include <algorithm>
#include <cmath>

#include "coupling/porosity/kernel_domain.hpp"
#include "coupling/porosity_kernel.hpp"

namespace demvof::coupling::porosity {

namespace {

/// The support radius in sigmas.
constexpr double kTruncation = 3.0;

int visit_gaussian(const Domain& D, const CellPoint& p, double rc, const KernelOptions& o, const void*,
                   ShareSink& emit) {
  const double reach = std::max(o.a * rc, 1.0);
  const double exponent = -0.5 * kTruncation * kTruncation / (reach * reach);  // -1 / (2 sigma^2)
  const double edge = std::exp(-0.5 * kTruncation * kTruncation);
  return visit_ball(D, p, reach,
                    [exponent, edge](double d2) {
                      const double w = std::exp(exponent * d2) - edge;
                      return w > 0.0 ? w : -1.0;
                    },
                    emit);
}

}  // namespace

extern const PorosityKernel gaussian{
    .name = "gaussian",
    .summary = "a Gaussian of sigma = a R / 3 over the cells within a R, shifted to zero there (Capecelatro & "
               "Desjardins 2013)",
    .check = [](const KernelOptions& o) { check_positive_reach("gaussian", o); },
    .prepare = nullptr,
    .visit = visit_gaussian,
    .spread_squared = nullptr};  // the self-induced correction is calibrated for uniform kernels

}  // namespace demvof::coupling::porosity
