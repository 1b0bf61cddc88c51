#pragma once
// Self-induced velocity of an unresolved particle (two-way coupling). The drag a particle
// returns to the fluid is spread over a few cells, and the fluid there moves with it; the
// particle then reads its own disturbance as part of "the fluid velocity" and its slip,
// hence its drag, comes out too small. A sphere settling at cell / diameter 2.5 reads a
// disturbance of 16 % of its slip and settles 16 % too fast (docs/validation.md).
//
// The correction estimates that disturbance from the particle's own force history and
// removes it from the interpolated velocity (u_undisturbed = u_seen - u_self), in the
// spirit of Balachandar, Liu & Lakhote (2019) and Horwitz & Mani (2016):
//
//   * the force F the particle exerts on the fluid is taken as spread over a Gaussian of
//     width sigma; at its centre the unsteady Stokes response to a force switched on at
//     t = 0 is u(t) = F / (6 pi^{3/2} mu sigma) (1 - 1 / sqrt(1 + nu t / sigma^2));
//   * for a force that varies, u_self is the convolution of F with the rate of that
//     response, (nu / (2 sigma^2)) (1 + s)^{-3/2} in s = nu t / sigma^2, written as a sum
//     of decaying exponentials (the trapezoidal rule in ln(lambda) of
//     (1 + s)^{-3/2} = Gamma(3/2)^{-1} int lambda^{1/2} exp(-lambda (1 + s)) dlambda), so
//     each particle carries 3 running values per mode, held as the momentum the mode
//     put into the fluid, so that it is read over the mass of the fluid the particle is
//     in now (a sphere entering water from air leaves the air's disturbance behind);
//   * Oseen: a particle that slips through the fluid at W leaves its older disturbance
//     behind; a mode whose disturbance has diffused to the width l_k = sigma
//     sqrt(1 + 1 / lambda_k) loses it at the extra rate c_O W / l_k.
//
// sigma stands for the whole discrete chain (the porosity kernel's spreading, the face
// averaging, the MAC solver and the trilinear read-back). It is calibrated against the
// solver's own response: sigma^2 = c_h h^2 + c_k (a R)^2 (c_k for the dual-grid ball of
// radius a R), with c_h, c_k and c_O measured from settling spheres (docs/theory.md).
#include <cstddef>
#include <vector>

#include "common/vec3.hpp"
#include "coupling/porosity_kernel.hpp"

namespace demvof::coupling {

/// (1/2)(1 + s)^{-3/2}, the rate of the Gaussian Stokeslet's step response, as
/// sum_k share_k lambda_k exp(-lambda_k s): share_k is mode k's part of the steady value.
struct SelfInducedKernel {
  std::vector<double> lambda;  ///< decay rates in s = nu t / sigma^2
  std::vector<double> share;   ///< parts of the steady response (sum just below 1: the slowest tail is cut)
  std::vector<double> width;   ///< sqrt(1 + 1 / lambda_k): the mode's diffused width over sigma
  static SelfInducedKernel fit();
  std::size_t modes() const { return lambda.size(); }
  /// Step response over its steady value at s: sum share_k (1 - exp(-lambda_k s)).
  double step_response(double s) const;
};

/// The calibration (docs/theory.md, section "Self-induced velocity").
struct SelfInducedCalibration {
  static constexpr double grid = 0.24;   ///< c_h: sigma^2 = c_h h^2 + ...
  static constexpr double ball = 0.07;   ///< c_k: ... + c_k (a R)^2 (dual grid ball of radius a R; divided: R)
  static constexpr double oseen = 0.5;   ///< c_O of the Oseen loss rate c_O W / l_k
};

/// Effective Gaussian width sigma of the deposit-and-read-back chain of a porosity kernel.
double self_induced_width(const KernelOptions& kernel, double radius, double h);

/// Values kept per particle: 1 / (6 pi^{3/2} rho sigma^3) and nu of the fluid at its
/// last read, then the 3 components of every mode's momentum P_j (N s).
constexpr std::size_t kSelfInducedHead = 2;
inline std::size_t self_induced_stride(const SelfInducedKernel& k) { return kSelfInducedHead + 3 * k.modes(); }

/// The fluid the particle is in now (density, kinematic viscosity) and the kernel width.
/// Into a denser fluid the momentum is kept, so the disturbance read falls as rho_old /
/// rho_new; into a lighter one (a sphere leaving the water) it is the velocity that is
/// kept: the disturbance stayed in the denser fluid, and must not grow as it leaves.
void set_self_induced_fluid(const SelfInducedKernel& k, double* values, double rho, double nu, double sigma);

/// The particle's current estimate of its own disturbance at its centre, m/s.
Vec3 self_induced_velocity(const SelfInducedKernel& k, const double* values);

/// Advance one particle's modes over dt under the force `force_on_fluid` (N, held over the
/// step), slipping at `slip` (m/s) through the fluid of viscosity nu (values[1]).
void advance_self_induced(const SelfInducedKernel& k, double sigma, double* values, const Vec3& force_on_fluid,
                          double slip, double dt);

}  // namespace demvof::coupling
