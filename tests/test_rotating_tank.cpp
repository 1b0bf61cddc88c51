// The rotating tank (cases/validation/rotating-tank.toml): spin-up to solid-body
// rotation, the free surface against the paraboloid z0 + omega^2 r^2 / (2 g), laminar
// and with each turbulence model. Label validation (minutes each).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "geometry/tank_geometry_module.hpp"
#include "support.hpp"
#include "turbulence/turbulence_module.hpp"

namespace demvof {
namespace {

struct SpinResult {
  double worst_error = 0.0, h = 0.0, vortex_depth = 0.0, analytic_depth = 0.0, omega_ratio_min = 1e9, omega_ratio_max = 0.0;
  double eddy_ratio_max = 0.0;
  // largest k in the liquid (alpha >= 1/2) and in the air, at 3/4 of the run and at its end
  double k_liquid_late = 0.0, k_liquid_end = 0.0, k_air_late = 0.0, k_air_end = 0.0;
  double air_omega_ratio = 0.0;  // the air's rotation rate 10 mm above the rim of the liquid, half way to the wall
};

// The largest turbulent kinetic energy in the liquid and in the air (0, 0 when laminar),
// over the fluid cells (the solid's cells keep their initial values).
std::pair<double, double> k_max_by_phase(const Simulation& sim) {
  const State& s = sim.state();
  const TurbulenceModule* turb = nullptr;
  for (const auto& m : sim.modules())
    if (auto* t = dynamic_cast<const TurbulenceModule*>(m.get())) turb = t;
  if (!turb) return {0.0, 0.0};
  const Grid& g = s.grid;
  const auto& alpha = s.fields.get("alpha");
  const bool rsm = s.fields.has("reynolds_stress_xx");
  if (!rsm && !s.fields.has("turbulent_kinetic_energy")) return {0.0, 0.0};
  const double* k = rsm ? nullptr : s.fields.get("turbulent_kinetic_energy").data();
  const double* R[3] = {};
  if (rsm)
    for (int m = 0; m < 3; ++m) R[m] = s.fields.get(TurbulenceModule::stress_name(m)).data();
  double liquid = 0.0, air = 0.0;
  for (int kk = 0; kk < g.nz(); ++kk)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, kk);
        if (!turb->walls().fluid[static_cast<std::size_t>(c)]) continue;
        const double kc = rsm ? 0.5 * (R[0][c] + R[1][c] + R[2][c]) : k[c];
        (alpha[static_cast<std::size_t>(c)] >= 0.5 ? liquid : air) = std::max(alpha[static_cast<std::size_t>(c)] >= 0.5 ? liquid : air, kc);
      }
  return {liquid, air};
}

// The liquid surface of every column inside the vessel against z0 + omega^2 r^2 / (2 g),
// with z0 such that both hold the same liquid over the columns compared.
SpinResult run_rotating_tank(const std::string& model, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> o = {"turbulence.model=\"" + model + "\"", "output.progress_interval=1000"};
  o.insert(o.end(), extra.begin(), extra.end());
  const CaseParameters p = load_case_file(case_schema(), std::string(DEMVOF_SOURCE_DIR) + "/cases/validation/rotating-tank.toml", o);
  auto sim = make_simulation(p, test::scratch_dir("spin"));
  sim->add_module(std::make_unique<geometry::TankGeometry>(p));
  sim->start();
  SpinResult r;
  const double end = p.real("time.end");
  bool late = false;
  while (sim->state().time < end - 1e-12) {
    sim->advance_one_step();
    if (!late && sim->state().time >= 0.75 * end) {
      // the turbulence left from the spin-up, once the liquid turns as a solid body
      late = true;
      std::tie(r.k_liquid_late, r.k_air_late) = k_max_by_phase(*sim);
    }
  }
  const State& s = sim->state();
  const Grid& g = s.grid;
  const double omega = p.real("geometry.vessel_speed"), gz = 9.81;
  const Vec3 axis = p.vec3("geometry.bottom_center");
  const double R = 0.5 * p.real("geometry.diameter"), h = g.h();
  r.h = h;
  const auto& alpha = s.fields.get("alpha");
  std::vector<double> rr, zs;
  for (int j = 0; j < g.ny(); ++j)
    for (int i = 0; i < g.nx(); ++i) {
      const Vec3 x = g.cell_centre(i, j, 0);
      const double rad = std::hypot(x[0] - axis[0], x[1] - axis[1]);
      if (rad > R - h) continue;  // columns whose every cell is inside the wall
      double z = axis[2];
      for (int k = 0; k < g.nz(); ++k) {
        const long c = g.index(i, j, k);
        if (g.cell_centre(i, j, k)[2] < axis[2]) continue;
        z += std::clamp(alpha[static_cast<std::size_t>(c)], 0.0, 1.0) * h;
      }
      rr.push_back(rad);
      zs.push_back(z);
    }
  double mean_z = 0.0, mean_r2 = 0.0;
  for (std::size_t m = 0; m < rr.size(); ++m) mean_z += zs[m], mean_r2 += rr[m] * rr[m];
  mean_z /= static_cast<double>(rr.size());
  mean_r2 /= static_cast<double>(rr.size());
  const double z0 = mean_z - omega * omega * mean_r2 / (2.0 * gz);
  for (std::size_t m = 0; m < rr.size(); ++m) {
    r.worst_error = std::max(r.worst_error, std::abs(zs[m] - (z0 + omega * omega * rr[m] * rr[m] / (2.0 * gz))));
    if (std::getenv("SPIN_DEBUG")) std::printf("r %6.2f mm  z %7.3f mm  analytic %7.3f\n", 1e3 * rr[m], 1e3 * zs[m], 1e3 * (z0 + omega * omega * rr[m] * rr[m] / (2.0 * gz)));
  }
  // the liquid's rotation rate at mid-depth, against the wall's
  const auto& u = s.fields.get("u_y");
  const int km = static_cast<int>((axis[2] + 0.02 - g.origin()[2]) / h);
  for (int i = 0; i < g.nx(); ++i) {
    const Vec3 x = g.cell_centre(i, 0, 0);
    const double rad = x[0] - axis[0];
    if (std::abs(rad) < 3 * h || std::abs(rad) > R - h) continue;
    const int j = static_cast<int>((axis[1] - g.origin()[1]) / h);
    const double ratio = u[static_cast<std::size_t>(g.index(i, j, km))] / (omega * rad);
    r.omega_ratio_min = std::min(r.omega_ratio_min, ratio);
    r.omega_ratio_max = std::max(r.omega_ratio_max, ratio);
  }
  {
    // the air above the rim of the liquid (z0 + the paraboloid at the wall), half way out
    const double z_air = z0 + omega * omega * R * R / (2.0 * gz) + 0.010;
    const int ka = static_cast<int>((z_air - g.origin()[2]) / h);
    const int j = static_cast<int>((axis[1] - g.origin()[1]) / h);
    const int i = static_cast<int>((axis[0] + 0.5 * R - g.origin()[0]) / h);
    const double rad = g.cell_centre(i, j, ka)[0] - axis[0];
    if (ka < g.nz()) r.air_omega_ratio = u[static_cast<std::size_t>(g.index(i, j, ka))] / (omega * rad);
  }
  std::tie(r.k_liquid_end, r.k_air_end) = k_max_by_phase(*sim);
  const Diagnostics d = test::diagnostics_of(*sim);
  r.vortex_depth = test::diag(d, "vortex_depth");
  for (const auto& [k, v] : d)
    if (k == "eddy_viscosity_ratio_max") r.eddy_ratio_max = v;
  std::printf("%s: worst surface error %.3f mm (h %.2f mm), omega ratio %.3f..%.3f, vortex depth %.2f mm, nu_t/nu max %.3g, "
              "k max in the liquid %.3g (%.3g at 3/4 of the run), in the air %.3g (%.3g), air rotation ratio %.3f\n",
              model.c_str(), 1e3 * r.worst_error, 1e3 * h, r.omega_ratio_min, r.omega_ratio_max, 1e3 * r.vortex_depth, r.eddy_ratio_max,
              r.k_liquid_end, r.k_liquid_late, r.k_air_end, r.k_air_late, r.air_omega_ratio);
  return r;
}

}  // namespace

// The short form: 3.25 mm cells (the case's 2.5 mm in docs/validation.md).
const std::vector<std::string> kShort = {"domain.cells=[20,20,20]"};
// with a model, 6 s of the 8 (over four spin-up times) keeps the validation label short
const std::vector<std::string> kShortTurbulent = {"domain.cells=[20,20,20]", "time.end=6"};

void expect_paraboloid(const SpinResult& r) { EXPECT_LT(r.worst_error, r.h); }  // within one cell

TEST(RotatingTank, LaminarSpinUpGivesTheParaboloidWithinOneCell) {
  // measured at 3.25 mm: 0.23 mm worst, the liquid at 0.989-1.005 of the wall's rate
  const SpinResult r = run_rotating_tank("laminar", kShort);
  expect_paraboloid(r);
  EXPECT_GT(r.omega_ratio_min, 0.97);
  EXPECT_LT(r.omega_ratio_max, 1.03);
}

// No model may invent turbulence in solid-body rotation
// (TurbulenceRotation.NoModelProducesTurbulenceInSolidBodyRotation shows the exact decay
// law in that flow): what the spin-up left in the liquid must decay, and the surface must
// be the paraboloid. At Re = omega R^2 / nu = 200 the real flow is laminar; both models
// measured their turbulence dying (k-epsilon 9.2e-7 -> 5.5e-7, RSM 3.9e-10 -> 3.0e-11
// m^2/s^2 over the last quarter, from k0 = 1.5e-6) and the liquid at 0.989-1.005 of the
// wall's rate, as laminar. The liquid is judged: the air above it, spun up through its
// surface under a free-slip lid, turns at 0.38 of the wall's rate at 6 s.
void expect_decaying_turbulence(const SpinResult& r) {
  EXPECT_GT(r.k_liquid_late, 0.0);
  EXPECT_LT(r.k_liquid_end, r.k_liquid_late);
  EXPECT_GT(r.omega_ratio_min, 0.97);
  EXPECT_LT(r.omega_ratio_max, 1.03);
}

TEST(RotatingTank, KEpsilonSpinUpGivesTheParaboloidAndInventsNoTurbulence) {
  const SpinResult r = run_rotating_tank("k_epsilon", kShortTurbulent);
  expect_paraboloid(r);
  expect_decaying_turbulence(r);
}

// The RSM's own defect here was the wall cells' epsilon (docs/validation.md, section 9):
// with only the scalable log-layer value, weak turbulence in a wall cell had a time scale
// of ~300 s, the wall shear kept it growing, and the liquid turned 1.2-2.8 % faster than
// its wall; with the viscous sublayer's 2 nu k / y_p^2 it dies and the liquid turns as
// laminar.
TEST(RotatingTank, RsmSpinUpGivesTheParaboloidAndInventsNoTurbulence) {
  const SpinResult r = run_rotating_tank("rsm", kShortTurbulent);
  expect_paraboloid(r);
  expect_decaying_turbulence(r);
}

TEST(RotatingTank, WaleSpinUpGivesTheParaboloid) {
  // WALE's sub-grid viscosity is not zero in solid-body rotation (its S^d is not), but
  // the strain it multiplies is: the stress it adds is what is checked, through the shape
  const SpinResult r = run_rotating_tank("wale", kShortTurbulent);
  expect_paraboloid(r);
  EXPECT_GT(r.omega_ratio_min, 0.97);
  EXPECT_LT(r.omega_ratio_max, 1.03);
}


}  // namespace demvof
