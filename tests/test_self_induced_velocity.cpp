// The self-induced-velocity model's kernel against its closed form: the unsteady Stokes
// response at the centre of a Gaussian-spread force switched on at t = 0,
// u(s) / u_steady = 1 - 1 / sqrt(1 + s), s = nu t / sigma^2 (docs/theory.md); its steady
// value F / (6 pi^{3/2} mu sigma); and the Oseen loss that a slipping particle adds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "coupling/self_induced_velocity.hpp"

using namespace demvof;
using namespace demvof::coupling;

TEST(SelfInducedVelocity, TheExponentialSumFollowsTheGaussianStokesletsStepResponse) {
  const SelfInducedKernel k = SelfInducedKernel::fit();
  double worst = 0.0;
  for (int j = 0; j <= 280; ++j) {
    const double s = std::pow(10.0, -3.0 + 7.0 * j / 280.0);  // 1e-3 .. 1e4 diffusion times
    const double exact = 1.0 - 1.0 / std::sqrt(1.0 + s);
    // relative at early times, where the response is small; of the steady value later
    worst = std::max(worst, std::abs(k.step_response(s) - exact) / std::min(1.0, exact / 0.1));
  }
  std::printf("[ kernel   ] %zu modes, worst error %.2e of the response, steady share %.4f\n", k.modes(), worst,
              k.step_response(1e12));
  EXPECT_LT(worst, 1e-3);
  EXPECT_NEAR(k.step_response(1e12), 1.0, 0.01);  // the tail beyond 2e4 diffusion times is cut
}

namespace {
// One particle's state, stepped under a constant force with advance_self_induced.
std::vector<double> state_for(const SelfInducedKernel& k, double mu, double nu, double sigma) {
  std::vector<double> v(self_induced_stride(k), 0.0);
  set_self_induced_fluid(k, v.data(), mu / nu, nu, sigma);
  return v;
}
}  // namespace

TEST(SelfInducedVelocity, AConstantForceBuildsTheUnsteadyResponseAndItsSteadyValue) {
  // F = 1e-8 N along z, water (mu = 1e-3 Pa s), sigma = 0.1 mm: steady u = F / (6
  // pi^{3/2} mu sigma) = 2.994e-3 m/s, reached as 1 - 1 / sqrt(1 + nu t / sigma^2), the
  // diffusion time sigma^2 / nu = 0.01 s. Exact per step, so the step size does not matter.
  const SelfInducedKernel k = SelfInducedKernel::fit();
  const double mu = 1e-3, nu = 1e-6, sigma = 1e-4, F = 1e-8, tau = sigma * sigma / nu;
  const double steady = F / (6.0 * std::pow(std::numbers::pi, 1.5) * mu * sigma);
  for (double dt : {1e-4, 3e-3}) {
    auto v = state_for(k, mu, nu, sigma);
    double t = 0.0, worst = 0.0;
    while (t < 100.0 * tau - 1e-12) {
      advance_self_induced(k, sigma, v.data(), Vec3(0, 0, F), 0.0, dt);
      t += dt;
      const double u = self_induced_velocity(k, v.data())[2], exact = steady * (1.0 - 1.0 / std::sqrt(1.0 + t / tau));
      worst = std::max(worst, std::abs(u - exact) / steady);
      EXPECT_EQ(self_induced_velocity(k, v.data())[0], 0.0);
    }
    std::printf("[ step     ] dt = %.0e s: worst %.2e of the steady %.4e m/s over 100 diffusion times\n", dt, worst, steady);
    EXPECT_LT(worst, 1e-3);
  }
}

TEST(SelfInducedVelocity, SlipThroughTheFluidLeavesTheOlderDisturbanceBehind) {
  // A particle slipping at W sees less of its disturbance: each mode is lost at c_O W / l
  // on top of its diffusion, so the steady value falls as the Reynolds number of the
  // kernel, W sigma / nu, grows; at W = 0 it is the Stokes one. Monotone, and bounded by
  // the mode-by-mode steady sum share g / (g + c_O W / l).
  const SelfInducedKernel k = SelfInducedKernel::fit();
  const double mu = 1e-3, nu = 1e-6, sigma = 1e-4, F = 1e-8;
  const double steady = F / (6.0 * std::pow(std::numbers::pi, 1.5) * mu * sigma);
  double last = 2.0;
  for (double re : {0.0, 0.3, 3.0, 30.0}) {
    const double w = re * nu / sigma;
    auto v = state_for(k, mu, nu, sigma);
    for (int s = 0; s < 4000; ++s) advance_self_induced(k, sigma, v.data(), Vec3(0, 0, F), w, 1.0);  // long: steady
    const double u = self_induced_velocity(k, v.data())[2] / steady;
    double expected = 0.0;
    for (std::size_t j = 0; j < k.modes(); ++j) {
      const double g = k.lambda[j] * nu / (sigma * sigma);
      expected += k.share[j] * g / (g + SelfInducedCalibration::oseen * w / (sigma * k.width[j]));
    }
    std::printf("[ oseen    ] W sigma / nu = %4.1f: steady %.4f of the Stokes value\n", re, u);
    EXPECT_NEAR(u, expected, 1e-9);
    EXPECT_LT(u, last);
    last = u;
  }
}

TEST(SelfInducedVelocity, ADisturbanceIsKeptAsMomentumIntoDenserFluidAndAsVelocityIntoLighter) {
  // Built up in air (rho 1), the disturbance read in water (rho 1000) is its momentum over
  // the water's mass: 1/1000 of the air's velocity (a sphere falling into water does not
  // carry the air's fast disturbance into it). Built up in water, it does not grow as the
  // sphere leaves into the air: the velocity is kept.
  const SelfInducedKernel k = SelfInducedKernel::fit();
  const double sigma = 1e-4;
  auto air = state_for(k, 1e-5, 1e-5, sigma);
  for (int s = 0; s < 100; ++s) advance_self_induced(k, sigma, air.data(), Vec3(0, 0, -1e-9), 0.0, 1e-3);
  const double u_air = self_induced_velocity(k, air.data())[2];
  set_self_induced_fluid(k, air.data(), 1000.0, 1e-6, sigma);
  const double into_water = self_induced_velocity(k, air.data())[2] / u_air;
  EXPECT_NEAR(into_water, 1e-3, 1e-12);
  auto water = state_for(k, 1e-3, 1e-6, sigma);
  for (int s = 0; s < 100; ++s) advance_self_induced(k, sigma, water.data(), Vec3(0, 0, -1e-8), 0.0, 1e-3);
  const double u_water = self_induced_velocity(k, water.data())[2];
  set_self_induced_fluid(k, water.data(), 1.0, 1e-5, sigma);
  const double into_air = self_induced_velocity(k, water.data())[2] / u_water;
  EXPECT_NEAR(into_air, 1.0, 1e-12);
  std::printf("[ phases   ] the disturbance read: air -> water x%.3e, water -> air x%.6f\n", into_water, into_air);
}
