// DEM-VOF coupling end to end: three-phase volume conservation (particles entering the
// liquid raise its level by exactly their volume), momentum exchange through the drag,
// and restarts that continue bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <numbers>

#include "common/error.hpp"
#include "dem/dem_module.hpp"
#include "fluid/fluid_diagnostics.hpp"
#include "io/hdf5_file.hpp"
#include "support.hpp"

using namespace demvof;

namespace {

/// 32 spheres of 1 mm (a 4 x 4 x 2 lattice) released 1 cm above a 15 mm water layer in a
/// 16 x 16 x 40 mm box with an open top, 2 mm cells (cell / diameter = 2).
std::string entry_case(const std::string& coupling, double end) {
  std::ostringstream s;
  s << "[case]\nname = \"entry\"\n[domain]\nsize = [0.016, 0.016, 0.04]\ncells = [8, 8, 20]\n"
    << "[boundary]\nz_high = \"open\"\n[time]\nend = " << end << "\n[flow]\nmodel = \"two_phase\"\n"
    << "[fluid]\npressure_tolerance = 1e-10\n[interface]\nshape = \"layer\"\nlevel = 0.015\n"
    << "[particles]\nmodel = \"dem\"\ndiameter = 0.001\ndensity = 2500.0\n"
    << "[insertion]\nmode = \"lattice\"\nlattice_count = [4, 4, 2]\nlattice_spacing = 0.003\n"
    << "lattice_origin = [0.0035, 0.0035, 0.025]\n"
    << "[coupling]\nmodel = \"" << coupling << "\"\n"
    << "[output]\ninterval = " << end / 2 << "\nprogress_interval = 1000.0\n";
  return s.str();
}

constexpr double kParticleVolume = 32 * std::numbers::pi / 6.0 * 1e-9;  // m^3
constexpr double kArea = 0.016 * 0.016;

}  // namespace

TEST(Coupling, ParticlesEnteringTheLiquidRaiseItsLevelByTheirVolume) {
  // The liquid volume (eps alpha) is conserved to round-off while the particles cross the
  // surface, so the column of alpha rises by their volume over the cross-section:
  // 32 x 0.524 mm^3 / 256 mm^2 = 65.4 um. The level before entry is the initial one.
  auto sim = make_simulation(test::parse(entry_case("two_way", 0.25), {}), test::scratch_dir("entry"));
  sim->start("");
  const double level0 = test::diag(test::diagnostics_of(*sim), "level");
  EXPECT_NEAR(level0, 0.015, 1e-12);
  const RunResult r = sim->run();
  ASSERT_EQ(r.status, RunStatus::completed) << r.message;
  const Diagnostics d = test::diagnostics_of(*sim);
  EXPECT_GT(test::diag(d, "submerged_particle_fraction"), 0.999);  // all in the water
  EXPECT_LT(std::abs(test::diag(d, "liquid_volume_drift")), 1e-10);
  const double rise = test::diag(d, "level") - level0, expected = kParticleVolume / kArea;
  std::printf("[ entry    ] level rise %.4e m, particle volume / area %.4e m (%+.2f %%)\n", rise, expected,
              100 * (rise / expected - 1.0));
  EXPECT_NEAR(rise / expected, 1.0, 0.01);
}

TEST(Coupling, TheDragMovesTheLiquidOnlyWhenTwoWay) {
  // The same entry, one-way: the particles displace liquid (the level rises the same) but
  // do not drag it, so the liquid's kinetic energy stays far below the two-way run's.
  double ke[2] = {0, 0}, rise[2] = {0, 0};
  int n = 0;
  for (const char* model : {"two_way", "one_way"}) {
    auto sim = make_simulation(test::parse(entry_case(model, 0.1), {}), test::scratch_dir(model));
    sim->start("");
    const double level0 = test::diag(test::diagnostics_of(*sim), "level");
    ASSERT_EQ(sim->run().status, RunStatus::completed);
    const Diagnostics d = test::diagnostics_of(*sim);
    ke[n] = test::diag(d, "kinetic_energy");
    rise[n++] = test::diag(d, "level") - level0;
  }
  std::printf("[ drag     ] fluid kinetic energy at 0.1 s: two-way %.3e J, one-way %.3e J\n", ke[0], ke[1]);
  EXPECT_GT(ke[0], 10.0 * ke[1]);
  EXPECT_NEAR(rise[0], rise[1], 0.02 * kParticleVolume / kArea);
}

TEST(Coupling, ACoupledRunRestartsBitForBit) {
  // with and without the virtual mass, whose du_f/dt needs the last step's velocity
  for (const std::string vm : {"false", "true"}) {
    const std::string a = test::scratch_dir("a" + vm), b = test::scratch_dir("b" + vm);
    const std::string text = entry_case("two_way", 0.2);
    auto run = [&](const std::string& dir, const std::vector<std::string>& ov, const std::string& restart) {
      std::vector<std::string> o = ov;
      o.push_back("coupling.virtual_mass=" + vm);
      auto sim = make_simulation(test::parse(text, o), dir);
      sim->start(restart);
      ASSERT_EQ(sim->run().status, RunStatus::completed);
    };
    run(a, {"time.max_steps=40"}, "");
    run(b, {"time.max_steps=20"}, "");
    run(b, {"time.max_steps=20"}, b + "/checkpoint.h5");
    for (const char* name : {"/fields/alpha", "/fields/porosity", "/fields/u_z"}) {
      const auto fa = h5::File::open_read(a + "/checkpoint.h5").read(name);
      const auto fb = h5::File::open_read(b + "/checkpoint.h5").read(name);
      ASSERT_EQ(fa.size(), fb.size());
      EXPECT_EQ(0, std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(double))) << name << ", virtual mass " << vm;
    }
    EXPECT_EQ(test::read_file(a + "/timeseries.csv"), test::read_file(b + "/timeseries.csv")) << "virtual mass " << vm;
  }
}

TEST(Coupling, RsdOfParticlesAllInOneRegionIsSqrt27) {
  // eq 19 with M = 27: every particle in one region gives sigma / N_av = sqrt(27); the
  // regions are 3 x 3 x 3 equal boxes of the domain up to the liquid level (no vessel).
  std::string text = entry_case("two_way", 0.1);
  auto sim = make_simulation(test::parse(text, {"insertion.lattice_count=[2,2,1]", "insertion.lattice_spacing=0.0012",
                                                "insertion.lattice_origin=[0.002,0.002,0.002]"}),
                             test::scratch_dir("rsd"));
  sim->start("");
  EXPECT_NEAR(test::diag(test::diagnostics_of(*sim), "rsd"), std::sqrt(27.0), 1e-12);
}

TEST(FluidDiagnostics, VortexDepthOfAParaboloidSurface) {
  // alpha of the liquid below z = 0.4 + 0.3 r^2 (r from the box axis), 8^3 sub-samples
  // per cell: the highest minus lowest column surface is the paraboloid's rise between
  // the nearest and the farthest column centre, to the column estimate's sub-cell error.
  const int n = 32;
  const Grid g({n, n, n}, 1.0 / n, Vec3::Zero(), {BoundaryKind::wall, BoundaryKind::wall, BoundaryKind::wall});
  std::vector<double> alpha = g.make_field(0.0);
  const auto surface = [](double x, double y) { return 0.4 + 0.3 * ((x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5)); };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        int inside = 0;
        for (int s = 0; s < 512; ++s) {
          const double x = (i + (s % 8 + 0.5) / 8) / n, y = (j + (s / 8 % 8 + 0.5) / 8) / n, z = (k + (s / 64 + 0.5) / 8) / n;
          inside += z < surface(x, y) ? 1 : 0;
        }
        alpha[static_cast<std::size_t>(g.index(i, j, k))] = inside / 512.0;
      }
  const double c_near = 0.5 / n, c_far = 0.5 - 0.5 / n;  // column centres nearest and farthest
  const double expected = 0.3 * (2 * c_far * c_far - 2 * c_near * c_near);
  const double depth = vortex_depth(g, alpha);
  std::printf("[ vortex   ] depth %.4f, paraboloid %.4f (h = %.4f)\n", depth, expected, 1.0 / n);
  EXPECT_NEAR(depth, expected, 0.25 / n);
}

TEST(Coupling, ALightSphereRisesAtTheSchillerNaumannSpeedWithEitherBuoyancyForm) {
  // A 0.1 mm sphere of 500 kg/m^3 released 2 mm under the surface of water (mu = 2e-3
  // Pa s) in the sedimentation box: buoyancy (rho_l - rho_p) V g against Schiller-Naumann
  // drag gives the rise speed, whether the buoyancy is -V grad p or Archimedes. One-way,
  // so that the force model is what is tested: two-way, the sphere drags the liquid along
  // and rises 12 % faster after 20 ms at cell / diameter 2.5 (docs/validation.md, 8).
  const double d = 1e-4, mu = 2e-3, drho = 500.0, vp = std::numbers::pi / 6 * d * d * d;
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 200; ++it) {
    const double v = 0.5 * (lo + hi), re = 1000.0 * v * d / mu;
    (3 * std::numbers::pi * mu * d * (1 + 0.15 * std::pow(re, 0.687)) * v > drho * vp * 9.81 ? hi : lo) = v;
  }
  for (const char* form : {"\"full\"", "\"hydrostatic\""}) {
    const std::string text = test::read_file(std::string(DEMVOF_SOURCE_DIR) + "/cases/validation/sedimentation-re0.2.toml");
    auto sim = make_simulation(test::parse(text, {"particles.density=500", "insertion.lattice_origin=[0.002,0.002,0.002]",
                                                  "time.end=0.01", "output.interval=0.005",
                                                  "coupling.model=\"one_way\"",
                                                  std::string("coupling.pressure_gradient=") + form}),
                               test::scratch_dir("rise"));
    sim->start("");
    ASSERT_EQ(sim->run().status, RunStatus::completed);
    const double w = test::diag(test::diagnostics_of(*sim), "particles_mean_vz");
    std::printf("[ rise     ] %s: %.4e m/s, Schiller-Naumann %.4e m/s (%+.2f %%)\n", form, w, lo, 100 * (w / lo - 1));
    EXPECT_NEAR(w / lo, 1.0, 0.03) << form;
  }
}

TEST(Coupling, VirtualMassSlowsTheStartOfSedimentationAsTheAnalyticSolution) {
  // A 0.1 mm glass sphere (2500 kg/m^3) released from rest in still water (mu = 2e-3 Pa
  // s), Stokes drag, one-way: (m + C rho_f V) dv/dt = (rho_p - rho_f) V g - 3 pi mu d v
  // gives v(t) = v_t (1 - exp(-t / tau)) with v_t = (rho_p - rho_f) g d^2 / (18 mu) and
  // tau = (rho_p + C rho_f) d^2 / (18 mu): 8.33e-4 s with the virtual mass (C = 0.5),
  // 6.94e-4 s without it. The run must follow its own curve to 1.5 % over 2 ms and miss
  // the other one by more than 4 %, so that the test tells the two apart. Cells of 1 mm
  // (10 d) keep the liquid still: the flow a sphere displaces through eps, which would
  // meet it as a self-induced velocity at 2.5 d, is V_p / h^3 = 5e-4 of its speed.
  const double d = 1e-4, mu = 2e-3, rp = 2500.0, rf = 1000.0, g = 9.81;
  const double vt = (rp - rf) * g * d * d / (18.0 * mu);
  for (bool vm : {true, false}) {
    const double tau_vm = (rp + 0.5 * rf) * d * d / (18.0 * mu), tau_plain = rp * d * d / (18.0 * mu);
    const double tau = vm ? tau_vm : tau_plain, tau_other = vm ? tau_plain : tau_vm;
    const std::string text = test::read_file(std::string(DEMVOF_SOURCE_DIR) + "/cases/validation/sedimentation-re0.2.toml");
    auto sim = make_simulation(test::parse(text, {"insertion.lattice_origin=[0.0025,0.0025,0.0025]", "time.end=0.002", "domain.cells=[4,4,8]",
                                                  "output.interval=0.002", "coupling.model=\"one_way\"",
                                                  "coupling.drag=\"stokes\"", "coupling.pressure_gradient=\"hydrostatic\"",
                                                  std::string("coupling.virtual_mass=") + (vm ? "true" : "false")}),
                               test::scratch_dir(vm ? "vm-on" : "vm-off"));
    sim->start("");
    double worst = 0.0, worst_other = 0.0;
    while (sim->state().time < 0.002 - 1e-12) {
      sim->advance_one_step();
      const double t = sim->state().time;
      const double w = -test::diag(test::diagnostics_of(*sim), "particles_mean_vz");
      if (t < 2e-4) continue;  // the first fluid steps (a few tenths of tau)
      worst = std::max(worst, std::abs(w / (vt * (1.0 - std::exp(-t / tau))) - 1.0));
      worst_other = std::max(worst_other, std::abs(w / (vt * (1.0 - std::exp(-t / tau_other))) - 1.0));
    }
    std::printf("[ vm       ] virtual mass %s: worst %.2f %% against its curve, %.2f %% against the other\n", vm ? "on" : "off",
                100 * worst, 100 * worst_other);
    EXPECT_LT(worst, 0.015) << (vm ? "with" : "without") << " virtual mass";
    EXPECT_GT(worst_other, 0.04) << (vm ? "with" : "without") << " virtual mass";
  }
}

TEST(Coupling, TheRotationalDragTorqueSpinsASphereDownAtTheStokesRate) {
  // A 0.1 mm glass sphere spinning at 100 rad/s about x and z in still water (mu = 2e-3
  // Pa s): I dw/dt = -pi mu d^3 w, so w = w0 exp(-t/tau_r), tau_r = I / (pi mu d^3) =
  // rho_p d^2 / (60 mu) = 2.08e-4 s. Without the torque the spin stays (no contact).
  const double d = 1e-4, mu = 2e-3, rp = 2500.0, tau = rp * d * d / (60.0 * mu);
  for (bool on : {true, false}) {
    const std::string text = test::read_file(std::string(DEMVOF_SOURCE_DIR) + "/cases/validation/sedimentation-re0.2.toml");
    auto sim = make_simulation(test::parse(text, {"insertion.lattice_origin=[0.0025,0.0025,0.0025]", "time.end=0.001",
                                                  "output.interval=0.001", "domain.cells=[4,4,8]", "coupling.model=\"one_way\"",
                                                  std::string("coupling.torque=") + (on ? "true" : "false")}),
                               test::scratch_dir(on ? "torque-on" : "torque-off"));
    sim->start("");
    DemModule* dem = nullptr;
    for (const auto& m : sim->modules())
      if (auto* q = dynamic_cast<DemModule*>(m.get())) dem = q;
    ASSERT_NE(dem, nullptr);
    auto& p = dem->engine().particles();
    p.w[0] = 100.0, p.w[1] = 0.0, p.w[2] = -100.0;
    double worst = 0.0;
    while (sim->state().time < 0.001 - 1e-12) {
      sim->advance_one_step();
      const double t = sim->state().time, expected = on ? 100.0 * std::exp(-t / tau) : 100.0;
      for (int c : {0, 2}) worst = std::max(worst, std::abs(std::abs(p.w[static_cast<std::size_t>(c)]) - expected) / 100.0);
      EXPECT_LT(std::abs(p.w[1]), 1e-9);
    }
    std::printf("[ torque   ] %s: worst |w - w_exact| / w0 = %.2e over 1 ms (%.1f tau)\n", on ? "on" : "off", worst, 0.001 / tau);
    EXPECT_LT(worst, 2e-3) << (on ? "with" : "without") << " the torque";
  }
}

TEST(Coupling, TheMagnusLiftTurnsASpinningSinkingSphereAsTheAnalyticSolution) {
  // The same 0.1 mm sphere, spinning at w = 5000 rad/s about x (torque off, so the spin
  // stays), sinking from rest in still water with Stokes drag b = 3 pi mu d and Archimedes
  // buoyancy. The lift c_M (u_f - v) x w, c_M = (pi/8) rho_f d^3, k = c_M w, gives
  //   m v_y' = -k v_z - b v_y,   m v_z' = -G + k v_y - b v_z,   G = (rho_p - rho_f) V g,
  // i.e. z = v_y + i v_z obeys z' = lambda z - i G / m, lambda = (-b + i k) / m, so
  // z(t) = (i G / (m lambda)) (1 - exp(lambda t)): the sphere drifts sideways (+y) as it
  // sinks. The run must follow it to 0.5 % of |z| at the end; without the lift v_y = 0.
  const double d = 1e-4, mu = 2e-3, rp = 2500.0, rf = 1000.0, g = 9.81, w = 5000.0;
  const double pi = std::numbers::pi, vol = pi / 6 * d * d * d, m = rp * vol;
  const double b = 3 * pi * mu * d, k = pi / 8 * rf * d * d * d * w, G = (rp - rf) * vol * g;
  const std::complex<double> lambda(-b / m, k / m), zp = std::complex<double>(0.0, G / m) / lambda;
  for (bool on : {true, false}) {
    const std::string text = test::read_file(std::string(DEMVOF_SOURCE_DIR) + "/cases/validation/sedimentation-re0.2.toml");
    auto sim = make_simulation(test::parse(text, {"insertion.lattice_origin=[0.0025,0.0025,0.0025]", "time.end=0.002",
                                                  "output.interval=0.002", "domain.cells=[4,4,8]", "coupling.model=\"one_way\"",
                                                  "coupling.drag=\"stokes\"", "coupling.pressure_gradient=\"hydrostatic\"",
                                                  std::string("coupling.magnus=") + (on ? "true" : "false")}),
                               test::scratch_dir(on ? "magnus-on" : "magnus-off"));
    sim->start("");
    DemModule* dem = nullptr;
    for (const auto& mod : sim->modules())
      if (auto* q = dynamic_cast<DemModule*>(mod.get())) dem = q;
    ASSERT_NE(dem, nullptr);
    auto& p = dem->engine().particles();
    p.w[0] = w;
    double worst = 0.0;
    std::complex<double> z_end;
    while (sim->state().time < 0.002 - 1e-12) {
      sim->advance_one_step();
      const double t = sim->state().time;
      const std::complex<double> z = zp * (1.0 - std::exp(lambda * t)), got(p.v[1], p.v[2]);
      worst = std::max(worst, std::abs(got - z));
      z_end = z;
    }
    std::printf("[ magnus   ] %s: v = (%.4e, %.4e) m/s, analytic (%.4e, %.4e), worst |v - v_exact| / |v_end| = %.2e\n",
                on ? "on" : "off", p.v[1], p.v[2], z_end.real(), z_end.imag(), worst / std::abs(z_end));
    if (on) EXPECT_LT(worst / std::abs(z_end), 5e-3);
    else EXPECT_GT(worst / std::abs(z_end), 0.2);  // the lift is not small here: the test can tell
  }
}

TEST(Schedule, ALiquidDensityChangeTakesEffectAtItsTimeAndOnRestart) {
  // Water at rest under air; at 0.05 s the liquid becomes twice as dense. The pressure
  // is then hydrostatic for the new density (rho g h to 0.1 %), also after a restart from
  // a checkpoint written after the change; a malformed entry is refused with its key.
  const std::string text = test::read_file(std::string(DEMVOF_SOURCE_DIR) + "/cases/validation/hydrostatic.toml");
  const std::vector<std::string> ov{"time.end=0.1", "output.interval=0.05",
                                    "schedule.changes=[\"0.05 fluid.liquid_density = 2000\"]"};
  const std::string a = test::scratch_dir("a");
  {
    auto sim = make_simulation(test::parse(text, ov), a);
    sim->start("");
    ASSERT_EQ(sim->run().status, RunStatus::completed);
    EXPECT_LT(test::diag(test::diagnostics_of(*sim), "hydrostatic_pressure_error"), 1e-3);
  }
  {
    auto ov2 = ov;
    ov2[0] = "time.end=0.15";
    auto sim = make_simulation(test::parse(text, ov2), test::scratch_dir("b"));
    sim->start(a + "/checkpoint.h5");  // t = 0.1 s, after the change: it applies again
    ASSERT_EQ(sim->run().status, RunStatus::completed);
    EXPECT_LT(test::diag(test::diagnostics_of(*sim), "hydrostatic_pressure_error"), 1e-3);
  }
  // without the schedule, the pressure of the 1000 kg/m^3 run is half of what it should be
  {
    auto sim = make_simulation(test::parse(text, {"time.end=0.1", "output.interval=0.05"}), test::scratch_dir("c"));
    sim->start(a + "/checkpoint.h5");
    EXPECT_GT(test::diag(test::diagnostics_of(*sim), "hydrostatic_pressure_error"), 0.1);
  }
  EXPECT_THROW(test::parse(text, {"schedule.changes=[\"0.05 fluid.surface_tension = 1\"]"}), InputError);
}
