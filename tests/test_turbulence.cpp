// Turbulence closures: realisability projection, wall layout, the plane channel at
// Re_tau = 395 against the DNS of Moser, Kim & Mansour (1999), and the rotating tank.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support.hpp"
#include "turbulence/realizability.hpp"
#include "turbulence/turbulence_module.hpp"
#include "geometry/rotating_impeller.hpp"
#include "geometry/tank_geometry_module.hpp"

namespace demvof {
namespace {

std::string channel_path() { return std::string(DEMVOF_SOURCE_DIR) + "/cases/validation/channel-re395.toml"; }

struct ChannelProfile {
  std::vector<double> y_plus, u_plus, uu, vv, ww, uv;  // first half of the channel, wall units
  double bulk_plus = 0.0, centre_plus = 0.0;
};

ChannelProfile run_channel(const std::string& model, double end, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> o = {"turbulence.model=\"" + model + "\"", "time.end=" + std::to_string(end),
                                "output.interval=" + std::to_string(end), "output.progress_interval=1000"};
  o.insert(o.end(), extra.begin(), extra.end());
  const CaseParameters p = load_case_file(case_schema(), channel_path(), o);
  auto sim = make_simulation(p, test::scratch_dir("channel"));
  sim->start();
  while (sim->state().time < end - 1e-12) sim->advance_one_step();
  const State& s = sim->state();
  const Grid& g = s.grid;
  const double nu = p.real("fluid.liquid_viscosity") / p.real("fluid.liquid_density");
  const double delta = 0.5 * g.extent()[2];
  const double utau = std::sqrt(p.vec3("physics.gravity")[0] * delta);
  const auto& u = s.fields.get("u_x");
  ChannelProfile r;
  double sum = 0.0;
  for (int k = 0; k < g.nz(); ++k) {
    const double uk = u[static_cast<std::size_t>(g.index(0, 0, k))];
    sum += uk;
    if (k >= g.nz() / 2) continue;
    const double y = (k + 0.5) * g.h();
    r.y_plus.push_back(y * utau / nu);
    r.u_plus.push_back(uk / utau);
    if (model == "rsm") {
      const auto at = [&](int c) { return s.fields.get(TurbulenceModule::stress_name(c))[static_cast<std::size_t>(g.index(0, 0, k))] / (utau * utau); };
      // the flow is along x, the walls normal to z: DNS u, v (wall-normal), w are our x, z, y
      r.uu.push_back(at(0));
      r.vv.push_back(at(2));
      r.ww.push_back(at(1));
      r.uv.push_back(at(4));
    }
  }
  r.bulk_plus = sum / g.nz() / utau;
  r.centre_plus = r.u_plus.back();
  return r;
}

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

// Moser, Kim & Mansour (1999), Re_tau = 392.24, rows of chan395.means / chan395.reystress
// (y+, U+, <uu>+, <vv>+, <ww>+, <uv>+); U_b+ = 17.545 integrates the mean profile.
struct DnsRow {
  double y_plus, u_plus, uu, vv, ww, uv;
};
constexpr DnsRow kMkm395[] = {{29.858, 13.479, 5.6767, 0.69554, 1.6344, -0.82184},  {50.958, 14.902, 3.9106, 0.95626, 1.6439, -0.83044},
                              {101.61, 16.576, 2.6883, 0.94459, 1.4035, -0.72012},  {150.92, 17.664, 2.1682, 0.81285, 1.1202, -0.60551},
                              {198.91, 18.535, 1.7591, 0.67417, 0.87042, -0.47269}, {301.61, 19.758, 0.95377, 0.47268, 0.51971, -0.22605},
                              {392.24, 20.133, 0.62024, 0.41160, 0.40179, 0.0}};
constexpr double kMkmBulk = 17.545;

DnsRow dns_at(double y_plus) {
  const std::size_t n = sizeof(kMkm395) / sizeof(kMkm395[0]);
  for (std::size_t m = 0; m + 1 < n; ++m) {
    const DnsRow& a = kMkm395[m];
    const DnsRow& b = kMkm395[m + 1];
    if (y_plus < a.y_plus || y_plus > b.y_plus) continue;
    const double f = (y_plus - a.y_plus) / (b.y_plus - a.y_plus);
    const auto mix = [f](double p, double q) { return p + f * (q - p); };
    return {y_plus, mix(a.u_plus, b.u_plus), mix(a.uu, b.uu), mix(a.vv, b.vv), mix(a.ww, b.ww), mix(a.uv, b.uv)};
  }
  ADD_FAILURE() << "y+ " << y_plus << " outside the DNS rows";
  return {};
}

TEST(TurbulenceChannel, KEpsilonWallFunctionsGiveTheDnsProfileAndSkinFriction) {
  // Standard k-epsilon with log-law wall functions on ten cells across the channel
  // (first cell centre at y+ = 39.5). Measured: U+ within 0.8 of the DNS at every cell
  // (5 %), U_b+ 18.5 (+5.5 %), so C_f = 2 / U_b+^2 is 10 % low - the known behaviour of
  // the standard model with wall functions. Without wall functions the walls see the
  // molecular viscosity only and U_b+ lands far off.
  const ChannelProfile r = run_channel("k_epsilon", 60.0);
  for (std::size_t m = 0; m < r.y_plus.size(); ++m) {
    const DnsRow d = dns_at(r.y_plus[m]);
    std::printf("y+ %7.2f  U+ %7.3f  DNS %7.3f\n", r.y_plus[m], r.u_plus[m], d.u_plus);
    EXPECT_NEAR(r.u_plus[m], d.u_plus, 1.2) << "y+ " << r.y_plus[m];
  }
  const double cf = 2.0 / (r.bulk_plus * r.bulk_plus), cf_dns = 2.0 / (kMkmBulk * kMkmBulk);
  std::printf("U_b+ %.3f (DNS %.3f), C_f %.4g (DNS %.4g, %+.1f %%)\n", r.bulk_plus, kMkmBulk, cf, cf_dns, 100.0 * (cf / cf_dns - 1.0));
  EXPECT_NEAR(r.bulk_plus / kMkmBulk, 1.0, 0.08);
  EXPECT_NEAR(cf / cf_dns, 1.0, 0.15);
  const ChannelProfile bare = run_channel("k_epsilon", 60.0, {"turbulence.wall_functions=false"});
  std::printf("without wall functions: U_b+ %.3f\n", bare.bulk_plus);
  EXPECT_GT(std::abs(bare.bulk_plus / kMkmBulk - 1.0), 0.25);
}

TEST(TurbulenceChannel, RsmGivesTheNormalStressAnisotropyOfTheDns) {
  // LRR-IP with Gibson-Launder wall reflection: u'u' > w'w' > v'v' as in the DNS, with
  // the anisotropies b_ii = <u_i u_i> / 2k - 1/3 within 0.07 of it in the log layer and
  // the outer layer (measured at y+ 118 and 198: 0.018 / 0.055 / 0.037 and 0.005 / 0.046 /
  // 0.044 for uu / vv / ww; the LRR model is known to hold v'v' too low near walls). An
  // eddy-viscosity model has b_ii = 0 and misses b_uu by 0.2. Every cell stays realisable.
  const ChannelProfile r = run_channel("rsm", 60.0);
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

}  // namespace demvof
