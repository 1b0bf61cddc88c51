// The paper's stirred tanks as shipped (cases/stirred-tank/*.toml): 50,000 spheres
// from the poured bed, the RSM, two-way coupling with the paper's force set, 4 mm cells.
// A few steps of each tank (of 0.2 ms: ten DEM steps each) must keep the coupled run's invariants: every sphere inside
// the vessel, the liquid volume to round-off, and the suspension's measures (RSD, the
// bottom fraction) in the time series.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "fluid/sealed_cells.hpp"
#include "support.hpp"
#include "tank_support.hpp"

using namespace demvof;

namespace {

class FullTank : public ::testing::TestWithParam<const char*> {};

std::string header_of(const std::string& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  return "," + line + ",";
}

}  // namespace

TEST_P(FullTank, AFewStepsKeepEverySphereInsideAndTheLiquidVolume) {
  const std::string name = GetParam();
  const std::string src = std::string(DEMVOF_SOURCE_DIR) + "/cases/stirred-tank/" + name + ".toml";
  const CaseParameters p = load_case_file(case_schema(), src);
  const std::string dir = test::scratch_dir(name);
  RunResult r;
  const auto sim = test::run_tank_case(src, {"time.max_steps=3", "time.dt_max=2e-4"}, dir, r);
  ASSERT_NE(r.status, RunStatus::numerical_failure) << r.message;

  const Diagnostics d = test::diagnostics_of(*sim);
  EXPECT_EQ(test::diag(d, "particle_count"), 50000.0);
  EXPECT_LT(std::abs(test::diag(d, "liquid_volume_drift")), 1e-9);
  EXPECT_EQ(test::diag(d, "porosity_clipped_cells"), 0.0);
  EXPECT_LT(test::diag(d, "max_overlap"), 0.05);
  const double rsd = test::diag(d, "rsd"), bottom = test::diag(d, "bottom_particle_fraction");
  EXPECT_GT(rsd, 1.0);  // a bed on the bottom: most of the 27 regions are empty
  // the poured bed at rest: all of it counts as resting on the bottom
  EXPECT_GT(bottom, 0.95);
  EXPECT_LE(bottom, 1.0);

  // every centre inside the vessel: within its radius, above its bottom, below the level
  const double R = 0.5 * p.real("geometry.diameter"), E = name.rfind("elliptical", 0) == 0 ? p.real("geometry.head_height") : 0.0;
  const ParticleView v = sim->state().particles();
  long outside = 0;
  for (std::size_t i = 0; i < v.count; ++i) {
    const double x = v.position[3 * i], y = v.position[3 * i + 1], z = v.position[3 * i + 2];
    const double r2 = (x * x + y * y) / (R * R);
    const double bottom_z = E > 0.0 ? E * (1.0 - std::sqrt(std::max(0.0, 1.0 - r2))) : 0.0;
    outside += r2 > 1.0 || z < bottom_z || z > p.real("geometry.level") ? 1 : 0;
  }
  EXPECT_EQ(outside, 0);

  // the spheres' volume lies in the cells the fluid reaches, none in a cell whose six
  // faces the walls close (a cut cell at the wall, the solid beyond)
  const Grid& g = sim->state().grid;
  const auto& eps = sim->state().fields.get("porosity");
  ClosedFaces walls = closed_faces_of(sim->state());
  for (auto& b : walls.blade) b = nullptr;  // the vessel's walls only
  double in_fluid = 0.0, in_closed = 0.0, spheres = 0.0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        bool by_blade = false;
        (cell_sealed(g, walls, c, by_blade) ? in_closed : in_fluid) += (1.0 - eps[static_cast<std::size_t>(c)]) * g.cell_volume();
      }
  for (double dia : v.scalars.at("diameter")) spheres += 3.14159265358979323846 / 6.0 * dia * dia * dia;
  EXPECT_EQ(in_closed, 0.0);
  EXPECT_NEAR(in_fluid / spheres, 1.0, 1e-12);

  const std::string h = header_of(dir + "/timeseries.csv");
  for (const char* column : {",rsd,", ",bottom_particle_fraction,", ",particle_count,", ",liquid_volume_drift,",
                             ",vortex_depth,", ",power_number,"})
    EXPECT_NE(h.find(column), std::string::npos) << column << " missing from timeseries.csv";
}

INSTANTIATE_TEST_SUITE_P(PaperTanks, FullTank,
                         // both bottoms, with and without baffles (each tank's set-up, the
                         // voxelisation and the distance fields of its walls, takes most of
                         // its 30 s)
                         ::testing::Values("flat-baffled", "elliptical-unbaffled"),
                         [](const ::testing::TestParamInfo<const char*>& param) {
                           std::string n = param.param;
                           for (auto& c : n) c = c == '-' ? '_' : c;
                           return n;
                         });
