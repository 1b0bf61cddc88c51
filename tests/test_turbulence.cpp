// Turbulence closures: realisability projection, wall layout, the plane channel at
// Re_tau = 395 against the DNS of Moser, Kim & Mansour (1999), and the rotating tank.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "channel_profile.hpp"
#include "support.hpp"
#include "turbulence/cell_transport.hpp"
#include "turbulence/realizability.hpp"
#include "turbulence/turbulence_module.hpp"
#include "turbulence/wall_layout.hpp"
#include "geometry/rotating_impeller.hpp"
#include "geometry/tank_geometry_module.hpp"

namespace demvof {
namespace {

TEST(Realizability, ProjectsEveryTensorOntoThePositiveSemiDefiniteSetAndKeepsTheTrace) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  int acted = 0;
  for (int n = 0; n < 2000; ++n) {
    SymmetricTensor R = {d(rng) + 0.5, d(rng) + 0.5, d(rng) + 0.5, d(rng), d(rng), d(rng)};
    const double trace = R[0] + R[1] + R[2];
    const SymmetricTensor before = R;
    const bool was = is_realizable(R);
    const bool act = make_realizable(R, 1e-12);
    EXPECT_EQ(act, !was);
    acted += act;
    EXPECT_TRUE(is_realizable(R));
    if (trace > 1e-6) {
      EXPECT_NEAR(R[0] + R[1] + R[2], trace, 1e-12 * std::max(1.0, trace));
    }
    if (was) {
      for (int c = 0; c < 6; ++c) EXPECT_EQ(R[static_cast<std::size_t>(c)], before[static_cast<std::size_t>(c)]);
    }
  }
  EXPECT_GT(acted, 500);  // the sample does test the projection
  // the Schwarz inequality alone can fail with positive normal stresses
  SymmetricTensor R = {1.0, 1.0, 1.0, 1.5, 0.0, 0.0};
  EXPECT_FALSE(is_realizable(R));
  EXPECT_TRUE(make_realizable(R, 0.0));
  EXPECT_LE(R[3] * R[3], R[0] * R[1] * (1.0 + 1e-12));
}

TEST(TurbulenceChannel, KEpsilonWallFunctionsGiveTheDnsProfileAndSkinFriction) {
  // Standard k-epsilon with log-law wall functions on ten cells across the channel
  // (first cell centre at y+ = 39.5). Measured: U+ within 0.8 of the DNS at every cell
  // (5 %), U_b+ 18.5 (+5.5 %), so C_f = 2 / U_b+^2 is 10 % low - the known behaviour of
  // the standard model with wall functions. Without wall functions the walls see the
  // molecular viscosity only and U_b+ lands far off.
  const ChannelProfile r = run_channel(test::scratch_dir("channel"), "k_epsilon", 60.0);
  for (std::size_t m = 0; m < r.y_plus.size(); ++m) {
    const DnsRow d = dns_at(r.y_plus[m]);
    std::printf("y+ %7.2f  U+ %7.3f  DNS %7.3f\n", r.y_plus[m], r.u_plus[m], d.u_plus);
    EXPECT_NEAR(r.u_plus[m], d.u_plus, 1.2) << "y+ " << r.y_plus[m];
  }
  const double cf = 2.0 / (r.bulk_plus * r.bulk_plus), cf_dns = 2.0 / (kMkmBulk * kMkmBulk);
  std::printf("U_b+ %.3f (DNS %.3f), C_f %.4g (DNS %.4g, %+.1f %%)\n", r.bulk_plus, kMkmBulk, cf, cf_dns, 100.0 * (cf / cf_dns - 1.0));
  EXPECT_NEAR(r.bulk_plus / kMkmBulk, 1.0, 0.08);
  EXPECT_NEAR(cf / cf_dns, 1.0, 0.15);
  const ChannelProfile bare = run_channel(test::scratch_dir("bare"), "k_epsilon", 60.0, {"turbulence.wall_functions=false"});
  std::printf("without wall functions: U_b+ %.3f\n", bare.bulk_plus);
  EXPECT_GT(std::abs(bare.bulk_plus / kMkmBulk - 1.0), 0.25);
}

TEST(TurbulenceChannel, RsmGivesTheNormalStressAnisotropyOfTheDns) {
  // LRR-IP with Gibson-Launder wall reflection: u'u' > w'w' > v'v' as in the DNS, with
  // the anisotropies b_ii = <u_i u_i> / 2k - 1/3 within 0.07 of it in the log layer and
  // the outer layer (measured at y+ 118 and 198: 0.018 / 0.055 / 0.037 and 0.005 / 0.046 /
  // 0.044 for uu / vv / ww; the LRR model is known to hold v'v' too low near walls). An
  // eddy-viscosity model has b_ii = 0 and misses b_uu by 0.2. Every cell stays realisable.
  const ChannelProfile r = run_channel(test::scratch_dir("channel"), "rsm", 150.0, {"coupling.stress_force=true"});
  // the stress acceleration the particles' stress force reads (viscous plus Reynolds
  // stresses) balances the driving force in every cell once the flow is steady: 4.3e-6
  // at 150 s (at 60 s the RSM channel is still settling, 1.5e-2)
  std::printf("stress divergence against the driving force: largest deviation %.2e\n", r.stress_balance);
  EXPECT_LT(r.stress_balance, 1e-4);
  for (std::size_t m = 0; m < r.y_plus.size(); ++m) {
    const DnsRow d = dns_at(r.y_plus[m]);
    const double k = 0.5 * (r.uu[m] + r.vv[m] + r.ww[m]), kd = 0.5 * (d.uu + d.vv + d.ww);
    const double b[3] = {r.uu[m] / (2 * k) - 1.0 / 3, r.vv[m] / (2 * k) - 1.0 / 3, r.ww[m] / (2 * k) - 1.0 / 3};
    const double bd[3] = {d.uu / (2 * kd) - 1.0 / 3, d.vv / (2 * kd) - 1.0 / 3, d.ww / (2 * kd) - 1.0 / 3};
    std::printf("y+ %7.2f  U+ %7.3f (DNS %7.3f)  b_uu %6.3f (%6.3f)  b_vv %6.3f (%6.3f)  b_ww %6.3f (%6.3f)  uv %6.3f (%6.3f)\n", r.y_plus[m],
                r.u_plus[m], d.u_plus, b[0], bd[0], b[1], bd[1], b[2], bd[2], r.uv[m], d.uv);
    EXPECT_TRUE(is_realizable({r.uu[m], r.ww[m], r.vv[m], 0.0, r.uv[m], 0.0}));
    if (r.y_plus[m] < 100.0 || r.y_plus[m] > 250.0) continue;  // the log and outer layers, away from the wall cell and the centre
    EXPECT_GT(r.uu[m], r.ww[m]);
    EXPECT_GT(r.ww[m], r.vv[m]);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(b[c], bd[c], 0.07) << "component " << c << " at y+ " << r.y_plus[m];
  }
  std::printf("U_b+ %.3f (DNS %.3f, %+.1f %%)\n", r.bulk_plus, kMkmBulk, 100.0 * (r.bulk_plus / kMkmBulk - 1.0));
  EXPECT_NEAR(r.bulk_plus / kMkmBulk, 1.0, 0.15);
}

}  // namespace
}  // namespace demvof
namespace demvof {
namespace {
// Every fluid cell's stresses are realisable (and epsilon positive) after every step of
// a stirred-tank start-up with the RSM; returns the limiter totals.
TurbulenceModule::LimiterCounts start_up_realisability(const std::vector<std::string>& overrides, double end, long& cells_checked) {
  std::vector<std::string> o = overrides;
  o.push_back("output.progress_interval=1000");
  o.push_back("turbulence.model=\"rsm\"");
  o.insert(o.end(), {"particles.model=\"none\"", "coupling.model=\"none\""});
  o.push_back("time.end=" + std::to_string(end));
  o.push_back("output.interval=" + std::to_string(end));
  const CaseParameters p = load_case_file(case_schema(), std::string(DEMVOF_SOURCE_DIR) + "/cases/stirred-tank/flat-unbaffled.toml", o);
  auto sim = make_simulation(p, test::scratch_dir("startup"));
  sim->add_module(std::make_unique<geometry::TankGeometry>(p));
  sim->add_module(std::make_unique<geometry::RotatingImpeller>(p));
  sim->start();
  const TurbulenceModule* turb = nullptr;
  for (const auto& m : sim->modules())
    if (auto* t = dynamic_cast<const TurbulenceModule*>(m.get())) turb = t;
  EXPECT_NE(turb, nullptr);
  cells_checked = 0;
  long bad = 0;
  while (sim->state().time < end - 1e-12) {
    sim->advance_one_step();
    const State& s = sim->state();
    const Grid& g = s.grid;
    const auto& eps = s.fields.get("turbulent_dissipation");
    std::array<const std::vector<double>*, 6> R;
    for (int c = 0; c < 6; ++c) R[static_cast<std::size_t>(c)] = &s.fields.get(TurbulenceModule::stress_name(c));
    for (int k = 0; k < g.nz(); ++k)
      for (int j = 0; j < g.ny(); ++j)
        for (int i = 0; i < g.nx(); ++i) {
          const std::size_t c = static_cast<std::size_t>(g.index(i, j, k));
          if (!turb->walls().fluid[c]) continue;
          SymmetricTensor t;
          for (int m = 0; m < 6; ++m) t[static_cast<std::size_t>(m)] = (*R[static_cast<std::size_t>(m)])[c];
          ++cells_checked;
          if (!is_realizable(t) || !(eps[c] > 0.0)) ++bad;
        }
  }
  EXPECT_EQ(bad, 0);
  const auto& n = turb->limiter_totals();
  std::printf("start-up to %.2f s: %ld cell-steps checked; limiter totals: k floor %ld, epsilon bound %ld, realisability %ld, viscosity cap %ld\n",
              end, cells_checked, n.k_floor, n.epsilon_bound, n.realizability, n.viscosity_cap);
  const Diagnostics d = test::diagnostics_of(*sim);
  EXPECT_GT(test::diag(d, "turbulent_kinetic_energy_max"), 1e-4);  // the impeller does make turbulence
  return n;
}
}  // namespace

TEST(TurbulenceStirredTank, RsmStressesStayRealisableThroughAFlatUnbaffledStartUpAt400Rpm) {
  // 10 mm cells, 0.3 s from rest (the impeller's first two turns): the projection acts
  // where an explicit step leaves the realisable set, and every cell is checked after
  // every step. The counts are printed for docs/validation.md.
  long checked = 0;
  start_up_realisability({"domain.cells=[20,20,26]"}, 0.3, checked);
  EXPECT_GT(checked, 100000);
}


namespace {
// Homogeneous turbulence carried by an exact solid-body rotation: the mean flow's strain
// is zero, so no model may produce anything. k must follow the decay of homogeneous
// turbulence, dk/dt = -eps, deps/dt = -C_e2 eps^2 / k, i.e.
// k = k0 (1 + (C_e2 - 1) t eps0 / k0)^(-1 / (C_e2 - 1)), in the cells away from the walls.
double rotating_decay_error(const std::string& model) {
  const std::string text =
      "[case]\nname = \"decay\"\n[domain]\nsize = [0.1, 0.1, 0.1]\ncells = [20, 20, 20]\n[time]\nend = 1.0\n"
      "[flow]\nmodel = \"two_phase\"\n[interface]\nshape = \"layer\"\nlevel = 0.1\n"
      "[turbulence]\nmodel = \"" + model + "\"\nwall_functions = false\ninitial_velocity_scale = 0.01\ninitial_length_scale = 0.01\n"
      "[output]\nprogress_interval = 1000\n";
  const CaseParameters p = test::parse(text);
  auto sim = make_simulation(p, test::scratch_dir("decay"));
  sim->start();
  State& s = sim->state();
  const Grid& g = s.grid;
  const double omega = 20.0;  // rad/s about the vertical axis through the centre
  for (int d = 0; d < 2; ++d) {
    auto& u = s.fields.get(face_velocity_name(d));
    for (int k = -2; k < g.nz() + 2; ++k)
      for (int j = -2; j < g.ny() + 2; ++j)
        for (int i = -2; i < g.nx() + 2; ++i) {
          Vec3 x = g.cell_centre(i, j, k) - Vec3(0.05, 0.05, 0.0);
          x[d] -= 0.5 * g.h();
          u[static_cast<std::size_t>(g.index(i, j, k))] = d == 0 ? -omega * x[1] : omega * x[0];
        }
  }
  Module* turb = nullptr;
  for (const auto& m : sim->modules())
    if (m->name() == "turbulence") turb = m.get();
  const double k0 = 1.5e-4, e0 = std::pow(0.09, 0.75) * std::pow(k0, 1.5) / 0.01;
  const double tau = k0 / e0, dt = 0.002 * tau;
  const int steps = 1000;  // two eddy turnover times
  for (int n = 0; n < steps; ++n) turb->advance(s, dt);
  const double t = steps * dt, c2 = 1.92;
  const double k_exact = k0 * std::pow(1.0 + (c2 - 1.0) * t * e0 / k0, -1.0 / (c2 - 1.0));
  double worst = 0.0;
  for (int k = 3; k < g.nz() - 3; ++k)
    for (int j = 3; j < g.ny() - 3; ++j)
      for (int i = 3; i < g.nx() - 3; ++i) {
        const std::size_t c = static_cast<std::size_t>(g.index(i, j, k));
        double kc;
        if (model == "rsm") {
          SymmetricTensor R;
          for (int m = 0; m < 6; ++m) R[static_cast<std::size_t>(m)] = s.fields.get(TurbulenceModule::stress_name(m))[c];
          EXPECT_TRUE(is_realizable(R));
          kc = 0.5 * (R[0] + R[1] + R[2]);
        } else {
          kc = s.fields.get("turbulent_kinetic_energy")[c];
        }
        worst = std::max(worst, std::abs(kc / k_exact - 1.0));
      }
  std::printf("%s: k/k0 %.4f after %.2f s (2 eddy times) in solid-body rotation; worst deviation from the decay law %.2e\n",
              model.c_str(), k_exact / k0, t, worst);
  return worst;
}
}  // namespace

// The edges on which the turbulent stress must vanish: those around a solid cell, on a
// no-slip or free-slip side of the box; those across a periodic side stay in the fluid.
TEST(WallFunctions, EpsilonIsTheLogLayersInItAndTheViscousSublayersBelowIt) {
  // docs/theory.md T-6a. In the log layer (y* = u* y_p / nu >= 11.06) the wall cell's
  // epsilon is u*^3 / (kappa y_p); deep in the sublayer it is the wall limit of the
  // dissipation, 2 nu k / y_p^2, whose time scale y_p^2 / (2 nu) does not grow as k falls
  // (the scalable value alone gave k / epsilon = 11.06 kappa nu / (C_mu k)); the two meet
  // at y* = (2 x 11.06 kappa / C_mu^(1/2))^(1/2) = 5.5.
  const TurbulenceConstants C;
  const double nu = 5e-5, yp = 1.625e-3, cmu4 = std::pow(C.c_mu, 0.25);
  auto k_at = [&](double ystar) { return std::pow(ystar * nu / (yp * cmu4), 2); };
  const double k_log = k_at(30.0), us = cmu4 * std::sqrt(k_log);
  EXPECT_NEAR(C.wall_epsilon(k_log, nu, yp) / (us * us * us / (C.kappa * yp)), 1.0, 1e-12);
  for (const double ystar : {0.05, 0.5, 2.0}) {
    const double k = k_at(ystar);
    EXPECT_NEAR(C.wall_epsilon(k, nu, yp) / (2.0 * nu * k / (yp * yp)), 1.0, 1e-12) << "y* " << ystar;
    EXPECT_NEAR(k / C.wall_epsilon(k, nu, yp), yp * yp / (2.0 * nu), 1e-12);
  }
  const double meet = std::sqrt(2.0 * C.y_star_min * C.kappa / std::sqrt(C.c_mu)), km = k_at(meet), um = cmu4 * std::sqrt(km);
  const double yeff = C.y_star_min * nu / um;
  EXPECT_NEAR(std::pow(C.c_mu, 0.75) * std::pow(km, 1.5) / (C.kappa * yeff), 2.0 * nu * km / (yp * yp), 1e-12 * km);
  // at k = 8e-6 m^2/s^2 (the rotating tank's wall cells, y* = 0.05) the log-layer value
  // alone lives ~300 s; the sublayer's 0.026 s
  EXPECT_LT(8e-6 / C.wall_epsilon(8e-6, nu, yp), 0.03);
}

TEST(CellTransport, CrossDiffusionSpreadsAGaussianAlongTheTensorsAxes) {
  // Daly & Harlow's diffusion with a uniform tensor D (off-diagonal D_xy, D_yz included):
  // a Gaussian's second moments grow as 2 D t exactly, the mixed ones too, since the
  // scheme differences a quadratic exactly and the moments grow linearly in time (so the
  // explicit step is exact for them); the total is conserved to round-off. A cross term
  // of the wrong sign would give -2 D_xy t; without it, 0.
  const int n = 48;
  const double h = 0.01;
  const Grid g({n, n, n}, h, Vec3::Zero(), {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic});
  FluidBoundaries bc;
  for (auto& s : bc.side) s = FluidSide::periodic;
  std::array<std::vector<double>, 3> open = {g.make_field(1.0), g.make_field(1.0), g.make_field(1.0)};
  const WallLayout w = WallLayout::build(g, bc, {&open[0], &open[1], &open[2]});
  const double Dd[3] = {2e-3, 1e-3, 1.5e-3}, Dx[3] = {6e-4, 0.0, -4e-4};  // xx yy zz; xy xz yz
  std::array<std::vector<double>, 3> gd, gx;
  for (int d = 0; d < 3; ++d) gd[static_cast<std::size_t>(d)] = g.make_field(Dd[d]), gx[static_cast<std::size_t>(d)] = g.make_field(Dx[d]);
  const std::vector<double> zero = g.make_field(0.0);
  TransportInputs in;
  in.grid = &g;
  in.walls = &w;
  in.u = {zero.data(), zero.data(), zero.data()};
  in.gamma = {gd[0].data(), gd[1].data(), gd[2].data()};
  in.gamma_cross = {gx[0].data(), gx[1].data(), gx[2].data()};
  std::array<std::vector<double>, 3> work;
  in.cross_work = &work;
  const double s0 = 3.0 * h, x0 = 0.5 * n * h;
  std::vector<double> phi = g.make_field(0.0), next = phi;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 x = g.cell_centre(i, j, k) - Vec3(x0, x0, x0);
        phi[static_cast<std::size_t>(g.index(i, j, k))] = std::exp(-x.squaredNorm() / (2.0 * s0 * s0));
      }
  const auto moments = [&](const std::vector<double>& f, double& total, double M[3][3]) {
    total = 0.0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) M[a][b] = 0.0;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const double v = f[static_cast<std::size_t>(g.index(i, j, k))];
          const Vec3 x = g.cell_centre(i, j, k) - Vec3(x0, x0, x0);
          total += v;
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) M[a][b] += v * x[a] * x[b];
        }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) M[a][b] /= total;
  };
  double total0, M0[3][3];
  moments(phi, total0, M0);
  const double dt = 0.5 / stable_rate(in);
  const int steps = 40;  // sigma 3 h -> 4 h: the tails at the box's sides stay below 1e-7
  for (int s = 0; s < steps; ++s) {
    g.fill_ghosts(phi);
    transport_cells(in, phi, dt, next);
    std::swap(phi, next);
  }
  double total1, M1[3][3];
  moments(phi, total1, M1);
  const double t = steps * dt;
  const double D[3][3] = {{Dd[0], Dx[0], Dx[1]}, {Dx[0], Dd[1], Dx[2]}, {Dx[1], Dx[2], Dd[2]}};
  std::printf("sigma grew from %.1f h to %.1f h along x; M_xy %.6e (2 D_xy t %.6e), M_yz %.6e (%.6e)\n", s0 / h, std::sqrt(M1[0][0]) / h,
              M1[0][1] - M0[0][1], 2 * D[0][1] * t, M1[1][2] - M0[1][2], 2 * D[1][2] * t);
  EXPECT_NEAR(total1 / total0, 1.0, 1e-12);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(M1[a][b] - M0[a][b], 2.0 * D[a][b] * t, 1e-6 * 2.0 * Dd[0] * t) << a << b;
}

TEST(WallLayout, EdgesOnWallsAreOutOfTheFluid) {
  const Grid g({6, 6, 6}, 0.01, Vec3::Zero(), {BoundaryKind::periodic, BoundaryKind::wall, BoundaryKind::wall});
  FluidBoundaries bc;
  bc.side[0] = bc.side[1] = FluidSide::periodic;
  bc.side[5] = FluidSide::free_slip;
  std::array<std::vector<double>, 3> open = {g.make_field(1.0), g.make_field(1.0), g.make_field(1.0)};
  const long solid = g.index(3, 3, 3);
  for (int d = 0; d < 3; ++d) {
    open[static_cast<std::size_t>(d)][static_cast<std::size_t>(solid)] = 0.0;
    open[static_cast<std::size_t>(d)][static_cast<std::size_t>(solid + g.stride(d))] = 0.0;
  }
  const WallLayout w = WallLayout::build(g, bc, {&open[0], &open[1], &open[2]});
  const auto edge = [&](int a, int i, int j, int k) { return static_cast<int>(w.edge_in_fluid[static_cast<std::size_t>(a)][static_cast<std::size_t>(g.index(i, j, k))]); };
  // z-edges at the four vertical corners of the solid cell, and just beside them
  EXPECT_EQ(edge(2, 3, 3, 3), 0);
  EXPECT_EQ(edge(2, 4, 4, 3), 0);
  EXPECT_EQ(edge(2, 4, 3, 3), 0);
  EXPECT_EQ(edge(2, 3, 3, 2), 1);  // the cell below is fluid
  EXPECT_EQ(edge(2, 5, 5, 3), 1);
  // x-edges on the no-slip side y = 0 and one cell in; y-edges on the free-slip lid
  EXPECT_EQ(edge(0, 1, 0, 2), 0);
  EXPECT_EQ(edge(0, 1, 1, 2), 1);
  EXPECT_EQ(edge(1, 1, 2, 6), 0);
  EXPECT_EQ(edge(1, 1, 2, 5), 1);
  // z-edges on the periodic side x = 0 wrap into the fluid
  EXPECT_EQ(edge(2, 0, 2, 1), 1);
}

// Liquid turning rigidly with its turning vessel has no strain at the wall either: the
// wall function must see no slip there, though the velocity differs from the wall's by
// omega times the distance (k-epsilon, whose production 2 nu_t S:S would show any).
TEST(TurbulenceRotation, WallFunctionsSeeNoSlipWhereTheLiquidTurnsWithItsVessel) {
  const CaseParameters p = load_case_file(case_schema(), std::string(DEMVOF_SOURCE_DIR) + "/cases/validation/rotating-tank.toml",
                                          {"turbulence.model=\"k_epsilon\"", "domain.cells=[20,20,20]", "output.progress_interval=1000"});
  auto sim = make_simulation(p, test::scratch_dir("rigid-wall"));
  sim->add_module(std::make_unique<geometry::TankGeometry>(p));
  sim->start();
  State& s = sim->state();
  const Grid& g = s.grid;
  const double omega = p.real("geometry.vessel_speed");
  const Vec3 axis = p.vec3("geometry.bottom_center");
  for (int d = 0; d < 2; ++d) {  // every face, the solid's included, in rigid rotation
    auto& u = s.fields.get(face_velocity_name(d));
    for (int k = -2; k < g.nz() + 2; ++k)
      for (int j = -2; j < g.ny() + 2; ++j)
        for (int i = -2; i < g.nx() + 2; ++i) {
          Vec3 x = g.cell_centre(i, j, k) - axis;
          x[d] -= 0.5 * g.h();
          u[static_cast<std::size_t>(g.index(i, j, k))] = d == 0 ? -omega * x[1] : omega * x[0];
        }
  }
  Module* turb = nullptr;
  for (const auto& m : sim->modules())
    if (m->name() == "turbulence") turb = m.get();
  turb->prepare(s);  // the eddy viscosity and wall gradients of this velocity
  const auto& k = s.fields.get("turbulent_kinetic_energy");
  const std::vector<double>* open[3] = {&s.fields.get(TwoPhaseFlow::open_fraction_name(0)), &s.fields.get(TwoPhaseFlow::open_fraction_name(1)),
                                        &s.fields.get(TwoPhaseFlow::open_fraction_name(2))};
  const double k0 = k[static_cast<std::size_t>(g.index(g.nx() / 2, g.ny() / 2, g.nz() / 2))];
  for (int n = 0; n < 200; ++n) turb->advance(s, 1e-3);
  // no production anywhere: no cell's k rises above the uniform start (diffusion cannot
  // raise a maximum). Measured: 0.966 k0 (0.9993 before the wall cells' sublayer epsilon);
  // with the wall's omega x distance taken for slip (the defect this guards against) the
  // wall cells' k rose to 1.33 k0.
  double k_max = 0.0;
  for (int kk = 0; kk < g.nz(); ++kk)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, kk);
        bool fluid = false;  // a cell with an open face
        for (int d = 0; d < 3; ++d)
          fluid = fluid || (*open[d])[static_cast<std::size_t>(c)] > 0.5 || (*open[d])[static_cast<std::size_t>(c + g.stride(d))] > 0.5;
        if (fluid) k_max = std::max(k_max, k[static_cast<std::size_t>(c)]);
      }
  std::printf("k max / k0 after 0.2 s of rigid rotation with the vessel: %.6f\n", k_max / k0);
  EXPECT_LE(k_max, k0 * (1.0 + 1e-9));
}

// The rotating impeller's blades are walls that move: the cells beside its forced faces
// are wall cells each step (epsilon the wall function's), and their slip is taken against
// the blade's omega x r. Flat unbaffled tank, k-epsilon, 10 mm cells, 20 steps of 1 ms
// of the turbulence alone on a frozen velocity.
double blade_cells_k_ratio(bool liquid_turns_with_the_impeller, double& epsilon_error, long& blade_cells) {
  const CaseParameters p = load_case_file(case_schema(), std::string(DEMVOF_SOURCE_DIR) + "/cases/stirred-tank/flat-unbaffled.toml",
                                          {"turbulence.model=\"k_epsilon\"", "domain.cells=[20,20,26]", "output.progress_interval=1000",
                                           "particles.model=\"none\"", "coupling.model=\"none\""});
  auto sim = make_simulation(p, test::scratch_dir("blade-walls"));
  sim->add_module(std::make_unique<geometry::TankGeometry>(p));
  sim->add_module(std::make_unique<geometry::RotatingImpeller>(p));
  sim->start();
  State& s = sim->state();
  const Grid& g = s.grid;
  const double omega = 400.0 * 2.0 * 3.14159265358979323846 / 60.0;  // anticlockwise
  for (int d = 0; d < 2; ++d) {
    auto& u = s.fields.get(face_velocity_name(d));
    for (int k = -2; k < g.nz() + 2; ++k)
      for (int j = -2; j < g.ny() + 2; ++j)
        for (int i = -2; i < g.nx() + 2; ++i) {
          Vec3 x = g.cell_centre(i, j, k);
          x[d] -= 0.5 * g.h();
          u[static_cast<std::size_t>(g.index(i, j, k))] = liquid_turns_with_the_impeller ? (d == 0 ? -omega * x[1] : omega * x[0]) : 0.0;
        }
  }
  TurbulenceModule* turb = nullptr;
  for (const auto& m : sim->modules())
    if (auto* t = dynamic_cast<TurbulenceModule*>(m.get())) turb = t;
  const double dt = 1e-3;
  for (auto& f : s.velocity_forcing) f(s, dt);  // the blades' faces and their velocity
  turb->prepare(s);
  const auto& k = s.fields.get("turbulent_kinetic_energy");
  const auto& e = s.fields.get("turbulent_dissipation");
  const double k0 = k[static_cast<std::size_t>(g.index(g.nx() / 2, g.ny() / 2, g.nz() - 2))];
  for (int n = 0; n < 20; ++n) turb->advance(s, dt);
  double k_max = 0.0;
  epsilon_error = 0.0;
  blade_cells = 0;
  const TurbulenceConstants C;
  for (int kk = 0; kk < g.nz(); ++kk)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, kk);
        bool beside = false;
        for (int d = 0; d < 3; ++d)
          for (int hi = 0; hi < 2; ++hi)
            beside = beside || s.fields.get(impeller_face_name(d))[static_cast<std::size_t>(c + hi * g.stride(d))] > 0.5;
        if (!beside || !turb->walls().fluid[static_cast<std::size_t>(c)]) continue;
        ++blade_cells;
        k_max = std::max(k_max, k[static_cast<std::size_t>(c)]);
        if (s.fields.get("alpha")[static_cast<std::size_t>(c)] < 1.0) continue;  // the shaft in the air: another nu
        const double ew = C.wall_epsilon(k[static_cast<std::size_t>(c)], 1e-3 / 1000.0, 0.5 * g.h());
        epsilon_error = std::max(epsilon_error, std::abs(e[static_cast<std::size_t>(c)] / ew - 1.0));
      }
  std::printf("%s: %ld cells beside the blades, their k max / k0 %.4f, epsilon against the wall function's %.2e\n",
              liquid_turns_with_the_impeller ? "liquid turning with the impeller" : "liquid at rest", blade_cells, k_max / k0, epsilon_error);
  return k_max / k0;
}

TEST(TurbulenceRotation, ImpellerBladesAreWallsThatMoveWithIt) {
  double eps_error = 0.0;
  long cells = 0;
  // the liquid at rest: the turning blades shear it, and their wall cells make turbulence
  EXPECT_GT(blade_cells_k_ratio(false, eps_error, cells), 2.0);
  EXPECT_GT(cells, 50);
  EXPECT_LT(eps_error, 1e-12);  // every one of them a wall cell
  // turning with them (the vessel's own wall sees slip, far away): no production beside them
  EXPECT_LE(blade_cells_k_ratio(true, eps_error, cells), 1.0 + 1e-9);
  EXPECT_LT(eps_error, 1e-12);
}

TEST(TurbulenceRotation, NoModelProducesTurbulenceInSolidBodyRotation) {
  // the implicit destruction is first order in dt / tau = 0.002: 1e-3 is its error, far
  // below what any production (it would be 4/3 nu_t omega^2 per unit k otherwise) adds
  EXPECT_LT(rotating_decay_error("k_epsilon"), 2e-3);
  EXPECT_LT(rotating_decay_error("rsm"), 2e-3);
}

}  // namespace demvof
