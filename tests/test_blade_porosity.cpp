// A porous body passing through the turning impeller (fluid only, the porosity
// prescribed). The cells whose six faces a blade forces carry its rigid motion, which
// cannot make room for a change of eps: they keep theirs until the blade leaves them, and
// the blade's faces count whole (eps_f = 1) so that its fluxes close over them. Otherwise
// the particles in them squeezed the liquid (alpha up to 1.13 in the paper's tank) and
// opened voids the blades released as bubbles, the air that flew at up to three times
// the tip speed beside the blades.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "tank_support.hpp"

namespace demvof {
namespace {

TEST(BladePorosity, AParticleCloudCrossingTheTurningBladesLeavesTheLiquidFullAndBubbleFree) {
  // The flat unbaffled tank at 8 mm, laminar water to H = T; a sphere of porosity 0.6
  // inside, R = 20 mm, sinks at 0.5 m/s through the blades' sweep at r = 35 mm.
  const CaseParameters p = load_case_file(
      case_schema(), std::string(DEMVOF_SOURCE_DIR) + "/cases/stirred-tank/flat-unbaffled.toml",
      {"particles.model=\"none\"", "coupling.model=\"none\"", "turbulence.model=\"laminar\"", "domain.cells=[25,25,33]",
       "domain.size=[0.2,0.2,0.264]", "porosity.model=\"sphere\"", "porosity.value=0.6", "porosity.radius=0.02",
       "porosity.center=[0.035,0.0,0.11]", "porosity.velocity=[0.0,0.0,-0.5]", "time.end=0.12",
       "output.interval=0.12", "output.checkpoint_interval=0.12", "catalyst.interval=100",
       "output.progress_interval=1000"});
  auto sim = make_simulation(p, test::scratch_dir("blade-porosity"));
  geometry::add_geometry_modules(*sim, p);
  sim->start();
  double alpha_max = 0.0, alpha_min = 1.0, drift = 0.0, held = 0.0, divergence = 0.0;
  while (sim->state().time < 0.12 - 1e-12) {
    sim->advance_one_step();
    const auto d = test::diagnostics_of(*sim);
    alpha_max = std::max(alpha_max, test::diag(d, "alpha_max"));
    drift = std::max(drift, std::abs(test::diag(d, "liquid_volume_drift")));
    held = std::max(held, test::diag(d, "blade_held_porosity_cells"));
    divergence = std::max(divergence, test::diag(d, "max_divergence"));
    // below the free surface (z < 0.17 m) no cell empties
    const auto& a = sim->state().fields.get("alpha");
    const auto& open = sim->state().fields.get("open_fraction_x");
    const Grid& g = sim->state().grid;
    for (int k = 0; k < 21; ++k)
      for (int j = 0; j < g.ny(); ++j)
        for (int i = 0; i < g.nx(); ++i) {
          const long c = g.index(i, j, k);
          if (open[static_cast<std::size_t>(c)] > 0.5) alpha_min = std::min(alpha_min, a[static_cast<std::size_t>(c)]);
        }
  }
  std::printf("porous sphere through the blades: alpha in [%.3e, 1 + %.3e], liquid volume drift %.2e, up to %.0f "
              "cells held, largest divergence %.2e 1/s\n", alpha_min, alpha_max - 1.0, drift, held, divergence);
  // A squeezed or thinned cell is off by the porosity change it could not pass on: 0.1 to
  // 0.45 here (alpha 1.20 and 0.55 with sealed cells' eps following the body and their
  // fluxes weighted by the neighbours' eps; 1.08 with the first step turning the blades
  // 2.4 cells). What remains is the projection's: while the body's volume enters or
  // leaves sealed cells the liquid's volume must change through the open top, a mode the
  // solver leaves at a uniform divergence up to 5e-3 1/s, whose seeds the geometric
  // fluxes gather to a few 1e-3 in single cells.
  EXPECT_GT(held, 0.0);  // the sphere did reach the blades' cells
  EXPECT_LT(alpha_max - 1.0, 1e-3);
  EXPECT_GT(alpha_min, 0.99);
  EXPECT_LT(drift, 1e-12);
}

}  // namespace
}  // namespace demvof
