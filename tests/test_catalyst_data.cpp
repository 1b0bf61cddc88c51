// The state as VTK data: the grid geometry, the cell order and the arrays ParaView's
// pipelines will see are those of the solver.
#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>

#include <cmath>
#include <fstream>

#include "catalyst/catalyst_adaptor.hpp"
#include "catalyst/state_to_vtk.hpp"
#include "geometry/rotating_impeller.hpp"
#include "geometry/tank_geometry_module.hpp"
#include "support.hpp"

using namespace demvof;

TEST(CatalystData, FluidGridCarriesEveryOutputInVtkCellOrder) {
  auto sim = make_simulation(test::parse(test::sphere_case(12, 0.5)), test::scratch_dir("vtk"));
  sim->start();
  sim->advance_one_step();
  const auto img = catalyst::fluid_grid(sim->state());
  const Grid& g = sim->state().grid;
  EXPECT_EQ(img->GetNumberOfCells(), g.cell_count());
  double b[6];
  img->GetBounds(b);
  EXPECT_NEAR(b[1], 1.0, 1e-14);
  vtkDataArray* alpha = img->GetCellData()->GetArray("alpha");
  vtkDataArray* vel = img->GetCellData()->GetArray("velocity");
  ASSERT_NE(alpha, nullptr);
  ASSERT_NE(vel, nullptr);
  EXPECT_EQ(vel->GetNumberOfComponents(), 3);
  const auto& a = sim->state().fields.get("alpha");
  for (auto [i, j, k] : {std::array<int, 3>{0, 0, 0}, {4, 3, 5}, {11, 2, 7}}) {
    const vtkIdType id = i + g.nx() * (j + static_cast<vtkIdType>(g.ny()) * k);
    EXPECT_EQ(alpha->GetTuple1(id), a[g.index(i, j, k)]);
  }
}

TEST(CatalystData, ParticlesBecomeVerticesWithAttributes) {
  ParticleView p;
  p.count = 3;
  p.position = {0, 0, 0, 1, 2, 3, 4, 5, 6};
  p.scalars["diameter"] = {0.002, 0.002, 0.003};
  p.vectors["velocity"] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const auto poly = catalyst::particle_points(p);
  EXPECT_EQ(poly->GetNumberOfPoints(), 3);
  EXPECT_EQ(poly->GetNumberOfVerts(), 3);
  EXPECT_EQ(poly->GetPoint(1)[2], 3.0);
  EXPECT_EQ(poly->GetPointData()->GetArray("diameter")->GetTuple1(2), 0.003);
  EXPECT_EQ(poly->GetPointData()->GetArray("velocity")->GetComponent(2, 2), 1.0);
}

TEST(CatalystData, TankPublishesItsVesselAndTheImpellerAtItsCurrentAngle) {
  // The flat baffled tank at 10 mm cells: "vessel" (wall and four baffles) is fixed; the
  // "impeller" surface at time t is the one at rest turned by omega t about the axis, so
  // at a quarter turn each vertex (x, y) sits at (-y, x).
  std::vector<std::string> o{"domain.cells=[20,20,26]", "output.progress_interval=1000", "particles.model=\"none\"",
                             "coupling.model=\"none\"", "turbulence.model=\"laminar\""};
  const CaseParameters p = load_case_file(case_schema(), std::string(DEMVOF_SOURCE_DIR) + "/cases/stirred-tank/flat-baffled.toml", o);
  auto sim = make_simulation(p, test::scratch_dir("vtk-tank"));
  sim->add_module(std::make_unique<geometry::TankGeometry>(p));
  sim->add_module(std::make_unique<geometry::RotatingImpeller>(p));
  sim->start();
  const auto& surfaces = sim->state().surfaces;
  const SurfaceSource *vessel = nullptr, *impeller = nullptr;
  for (const auto& s : surfaces) (s.name == "vessel" ? vessel : impeller) = &s;
  ASSERT_NE(vessel, nullptr);
  ASSERT_NE(impeller, nullptr);
  const SurfaceView v = vessel->at(0.0);
  const auto poly = catalyst::surface_polydata(v);
  EXPECT_EQ(poly->GetNumberOfPolys(), static_cast<vtkIdType>(v.triangles.size() / 3));
  EXPECT_GT(poly->GetNumberOfPolys(), 500);
  double b[6];
  poly->GetBounds(b);
  EXPECT_NEAR(b[1] - b[0], 0.19, 1e-9);  // the vessel diameter
  const double omega = p.real("geometry.speed");
  const double quarter = 0.5 * 3.14159265358979323846 / omega;
  const SurfaceView rest = impeller->at(0.0), turned = impeller->at(quarter);
  ASSERT_EQ(rest.points.size(), turned.points.size());
  ASSERT_GT(rest.points.size(), 30u);
  double worst = 0.0;
  for (std::size_t i = 0; i < rest.points.size(); i += 3) {
    worst = std::max(worst, std::abs(turned.points[i] + rest.points[i + 1]));
    worst = std::max(worst, std::abs(turned.points[i + 1] - rest.points[i]));
    worst = std::max(worst, std::abs(turned.points[i + 2] - rest.points[i + 2]));
  }
  EXPECT_LT(worst, 1e-12);  // the axis is at the origin in this case
  // the grid carries the cells' open share: 0 in the solid, 1 in the open liquid
  const auto img = catalyst::fluid_grid(sim->state());
  vtkDataArray* open = img->GetCellData()->GetArray("open_fraction");
  ASSERT_NE(open, nullptr);
  double r[2];
  open->GetRange(r);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(r[1], 1.0);
  ASSERT_NE(img->GetPointData()->GetArray("alpha"), nullptr);
}

TEST(CatalystData, PointAlphaIsTheMeanOfTheCellsSharingThePoint) {
  // 2 x 2 x 1 cells 0, 1, 2, 3: the centre point line (1, 1, k) sees all four (mean 1.5),
  // a corner one cell, an edge midpoint two
  Grid g({2, 2, 1}, 1.0, Vec3::Zero(), {BoundaryKind::wall, BoundaryKind::wall, BoundaryKind::wall}, 2);
  const auto p = catalyst::cell_to_point(g, {0.0, 1.0, 2.0, 3.0});
  ASSERT_EQ(p.size(), 18u);
  auto at = [&](int i, int j, int k) { return p[static_cast<std::size_t>(i + 3 * (j + 3 * k))]; };
  EXPECT_EQ(at(1, 1, 0), 1.5);
  EXPECT_EQ(at(1, 1, 1), 1.5);
  EXPECT_EQ(at(0, 0, 0), 0.0);
  EXPECT_EQ(at(2, 2, 1), 3.0);
  EXPECT_EQ(at(1, 0, 0), 0.5);
  EXPECT_EQ(at(2, 1, 0), 2.0);
}

TEST(CatalystData, HistoryHasOnePointPerExecutionAndEverySeries) {
  const std::vector<double> t{0.0, 0.1, 0.2};
  const std::map<std::string, std::vector<double>> series{{"rsd", {NAN, 1.2, 0.9}}, {"vortex_depth", {0.0, 0.001, 0.002}}};
  const auto h = catalyst::history_polydata(t, series);
  EXPECT_EQ(h->GetNumberOfPoints(), 3);
  EXPECT_EQ(h->GetNumberOfLines(), 1);
  EXPECT_EQ(h->GetPoint(2)[0], 0.2);
  EXPECT_TRUE(std::isnan(h->GetPointData()->GetArray("rsd")->GetTuple1(0)));
  EXPECT_EQ(h->GetPointData()->GetArray("vortex_depth")->GetTuple1(2), 0.002);
  EXPECT_EQ(h->GetPointData()->GetArray("time")->GetTuple1(1), 0.1);
}

TEST(CatalystData, ARestartedChartReadsItsHistoryFromTheTimeSeries) {
  // rows every 0.04 s to 0.36 s; a restart at 0.3 s with a 0.1 s interval takes the first
  // row of each interval before 0.3 s: t = 0, 0.12, 0.2 (0.28 is in the third interval)
  const std::string dir = test::scratch_dir("history");
  std::ofstream f(dir + "/timeseries.csv");
  f << "time,step,rsd,vortex_depth\n";
  for (int n = 0; n <= 9; ++n) f << 0.04 * n << "," << n << "," << 1.0 + n << "," << 0.001 * n << "\n";
  f.close();
  std::vector<double> t;
  std::map<std::string, std::vector<double>> s;
  catalyst::read_history(dir + "/timeseries.csv", 0.3, 0.1, t, s);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t[0], 0.0, 1e-15);
  EXPECT_NEAR(t[1], 0.12, 1e-15);
  EXPECT_NEAR(t[2], 0.2, 1e-15);
  ASSERT_EQ(s["rsd"].size(), 3u);
  EXPECT_EQ(s["rsd"][2], 6.0);
  EXPECT_EQ(s["vortex_depth"][1], 0.003);
  EXPECT_EQ(s.count("step"), 0u);
}
