#include "coupling/self_induced_velocity.hpp"

#include <cmath>
#include <numbers>

namespace demvof::coupling {

SelfInducedKernel SelfInducedKernel::fit() {
  // (1 + s)^{-3/2} = Gamma(3/2)^{-1} int exp(3y/2) exp(-e^y (1 + s)) dy, trapezoid in y
  // with step 3/4 from -10 to 3: the step response holds to 5e-4 of its steady value for
  // s from 0 to 1e4 (test), and the modes slower than e^-10 (a disturbance older than
  // 2e4 diffusion times sigma^2 / nu, 0.6 % of the steady value) are left out.
  constexpr double y_min = -10.0, y_max = 3.0, step = 0.75;
  const double gamma = std::tgamma(1.5);
  SelfInducedKernel k;
  const int n = static_cast<int>(std::lround((y_max - y_min) / step));
  for (int i = 0; i <= n; ++i) {
    const double y = y_min + i * step, lambda = std::exp(y);
    const double c = step * std::exp(1.5 * y - lambda) / gamma;  // (1 + s)^{-3/2} ~ sum c exp(-lambda s)
    k.lambda.push_back(lambda);
    k.share.push_back(0.5 * c / lambda);  // int_0^inf (1/2) c exp(-lambda s) ds
    k.width.push_back(std::sqrt(1.0 + 1.0 / lambda));
  }
  return k;
}

double SelfInducedKernel::step_response(double s) const {
  double r = 0.0;
  for (std::size_t j = 0; j < modes(); ++j) r += share[j] * -std::expm1(-lambda[j] * s);
  return r;
}

double self_induced_width(const KernelOptions& kernel, double radius, double h) {
  // the kernel's own spreading beyond the cell it lands in (the coupling admits the
  // correction only with kernels that state it)
  const double spread2 = kernel.model->spread_squared ? kernel.model->spread_squared(kernel, radius) : 0.0;
  return std::sqrt(SelfInducedCalibration::grid * h * h + SelfInducedCalibration::ball * spread2);
}

void set_self_induced_fluid(const SelfInducedKernel& k, double* values, double rho, double nu, double sigma) {
  const double scale = 1.0 / (6.0 * std::pow(std::numbers::pi, 1.5) * rho * sigma * sigma * sigma);
  const double before = values[0];
  if (before > 0.0 && scale > before) {  // lighter fluid: keep the velocity, not the momentum
    const double keep = before / scale;
    double* m = values + kSelfInducedHead;
    for (std::size_t j = 0; j < 3 * k.modes(); ++j) m[j] *= keep;
  }
  values[0] = scale;
  values[1] = nu;
}

Vec3 self_induced_velocity(const SelfInducedKernel& k, const double* values) {
  // u = sum_j lambda_j P_j / (6 pi^{3/2} rho sigma^3): the momentum each mode holds over
  // the mass of the fluid it sits in, now (values[0])
  Vec3 u = Vec3::Zero();
  const double* m = values + kSelfInducedHead;
  for (std::size_t j = 0; j < k.modes(); ++j)
    for (int c = 0; c < 3; ++c) u[c] += k.lambda[j] * m[3 * j + static_cast<std::size_t>(c)];
  return values[0] * u;
}

void advance_self_induced(const SelfInducedKernel& k, double sigma, double* values, const Vec3& force_on_fluid,
                          double slip, double dt) {
  // Mode j holds momentum: dP_j/dt = share_j F - r_j P_j, with r_j = g_j + c_O W /
  // (sigma width_j) and g_j = lambda_j nu / sigma^2 its diffusive rate; its velocity is
  // g_j P_j / (6 pi^{3/2} mu sigma), so in one fluid the steady sum is the Stokeslet's
  // F / (6 pi^{3/2} mu sigma). Held as momentum, what a particle left in the air is read
  // in the water over the water's mass: a sphere falling into water no longer carried
  // the air's fast disturbance (then 40 % of its slip) into the liquid. F is held over
  // the step, so each mode is advanced exactly.
  const double nu = values[1];
  const Vec3& f = force_on_fluid;
  const double diffusive = nu / (sigma * sigma), oseen = SelfInducedCalibration::oseen * slip / sigma;
  double* m = values + kSelfInducedHead;
  for (std::size_t j = 0; j < k.modes(); ++j) {
    const double g = k.lambda[j] * diffusive, r = g + oseen / k.width[j];
    const double decay = std::exp(-r * dt), gain = k.share[j] / r * -std::expm1(-r * dt);
    for (int c = 0; c < 3; ++c) {
      double& pj = m[3 * j + static_cast<std::size_t>(c)];
      pj = pj * decay + gain * f[c];
    }
  }
}

}  // namespace demvof::coupling
