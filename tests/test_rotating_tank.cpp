// The rotating tank (cases/validation/rotating-tank.toml): spin-up to solid-body
// rotation, the free surface against the paraboloid z0 + omega^2 r^2 / (2 g), laminar
// and with each turbulence model. Label validation (minutes each).
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/tank_geometry_module.hpp"
#include "support.hpp"
#include "turbulence/turbulence_module.hpp"

namespace demvof {
namespace {

struct SpinResult {
  double worst_error = 0.0, h = 0.0, vortex_depth = 0.0, analytic_depth = 0.0, omega_ratio_min = 1e9, omega_ratio_max = 0.0;
  double eddy_ratio_max = 0.0, k_max_end = 0.0, k_max_late = 0.0;  // k_max_late: at 3/4 of the run
};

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
    if (!late && sim->state().time >= 0.75 * end && model != "laminar" && model != "wale") {
      // the turbulence left from the spin-up, once the liquid turns as a solid body
      late = true;
      r.k_max_late = test::diag(test::diagnostics_of(*sim), "turbulent_kinetic_energy_max");
    }
  }
  const State& s = sim->state();
  const Grid& g = s.grid;
  const double omega = p.real("geometry.vessel_speed"), gz = 9.81;
  const Vec3 axis = p.vec3("geometry.bottom_center");
  const double R = 0.5 * p.real("geometry.diameter"), h = g.h();
  r.h = h;
  const auto& alpha = s.fields.get("alpha");
  const auto& open = s.fields.get("open_fraction_z");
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
      (void)open;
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
  const Diagnostics d = test::diagnostics_of(*sim);
  r.vortex_depth = test::diag(d, "vortex_depth");
  for (const auto& [k, v] : d) {
    if (k == "eddy_viscosity_ratio_max") r.eddy_ratio_max = v;
    if (k == "turbulent_kinetic_energy_max") r.k_max_end = v;
  }
  std::printf("%s: worst surface error %.3f mm (h %.2f mm), omega ratio %.3f..%.3f, vortex depth %.2f mm, nu_t/nu max %.3g, k max %.3g "
              "(%.3g at 3/4 of the run)\n",
              model.c_str(), 1e3 * r.worst_error, 1e3 * h, r.omega_ratio_min, r.omega_ratio_max, 1e3 * r.vortex_depth, r.eddy_ratio_max,
              r.k_max_end, r.k_max_late);
  return r;
}

}  // namespace

// The short form: 3.25 mm cells (the case's 2.5 mm in docs/validation.md).
const std::vector<std::string> kShort = {"domain.cells=[20,20,20]"};
// with a model the eddy viscosity speeds the spin-up, and stiffens the explicit viscous
// step at the interface (nu_t up to 15 nu): 6 s of the 8
const std::vector<std::string> kShortTurbulent = {"domain.cells=[20,20,20]", "time.end=6"};

void expect_paraboloid(const SpinResult& r) { EXPECT_LT(r.worst_error, r.h); }  // within one cell

TEST(RotatingTank, LaminarSpinUpGivesTheParaboloidWithinOneCell) {
  // measured at 3.25 mm: 0.23 mm worst, the liquid at 0.989-1.005 of the wall's rate
  const SpinResult r = run_rotating_tank("laminar", kShort);
  expect_paraboloid(r);
  EXPECT_GT(r.omega_ratio_min, 0.97);
  EXPECT_LT(r.omega_ratio_max, 1.03);
}

// The spin-up's shear layers do make turbulence (the models are high-Reynolds-number
// ones, at Re = omega R^2 / nu = 200); what is left of it when the liquid turns as a
// solid body must decay (TurbulenceRotation.NoModelProducesTurbulenceInSolidBodyRotation
// shows the exact decay law in that flow), and the surface must be the paraboloid.
void expect_decaying_turbulence(const SpinResult& r) {
  EXPECT_GT(r.k_max_late, 0.0);
  EXPECT_LT(r.k_max_end, r.k_max_late);
}

TEST(RotatingTank, KEpsilonSpinUpGivesTheParaboloidAndInventsNoTurbulence) {
  const SpinResult r = run_rotating_tank("k_epsilon", kShortTurbulent);
  expect_paraboloid(r);
  expect_decaying_turbulence(r);
}

// DISABLED, a known defect (issue 8): the surface is within 0.13 of a cell, but the liquid
// turns 3-5 % faster than the wall and k grows through the last quarter of the run
// (1.04e-4 to 1.63e-4 m^2/s^2 at 6 s), where it should decay. In homogeneous turbulence
// in exact solid-body rotation the RSM produces nothing
// (TurbulenceRotation.NoModelProducesTurbulenceInSolidBodyRotation), and with the wall
// reflection switched off the liquid turns just as fast (1.031-1.050) and k still grows,
// so the cause is elsewhere near the walls; the k-epsilon, with the same wall functions,
// does not do it, which leaves the explicit stress T of the RSM (its odd mirror at the
// turning wall, its eddy-viscosity part) as the suspect. Run it with
// --gtest_also_run_disabled_tests.
TEST(RotatingTank, DISABLED_RsmSpinUpGivesTheParaboloidAndInventsNoTurbulence) {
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
